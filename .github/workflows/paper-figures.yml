# Regenerates the paper's Figs. 1-6 from the embedded Section IV job and uploads them.
name: paper-figures
on:
  push:
  pull_request:
  workflow_dispatch:
jobs:
  paper-figures:
    runs-on: ubuntu-latest
    container: debian:12
    steps:
      - run: apt-get update && apt-get install -y git
      - uses: actions/checkout@v4
      - name: Install the Debian packages
        run: bash .ci/install-deps
      - name: Build and draw the figures
        run: cmake --workflow --preset paper-figures
      - uses: actions/upload-artifact@v4
        with:
          name: paper-figures
          path: build/paper/fig*
          if-no-files-found: error
