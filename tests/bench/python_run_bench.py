#!/usr/bin/env python3
"""Python's boomsim.run against the CLI for the paper job (a benchmark: prints numbers, asserts
nothing). Each figure is the median wall time of N runs on this machine:

  the CLI          `boomsim run --out DIR --only csv` (a process: start, parse, simulate, the
                   CSV files, metrics, manifest, each file synced)
  run(out=DIR)     the same outputs into the same kind of folder, in this process
  run()            in memory: simulate, metrics, the manifest's header; nothing written
  import boomsim   once, in a fresh interpreter
  threads          4·CPUs runs of run() one after another, then on a thread per CPU (the GIL is
                   released while a run computes): the wall times of both

  PYTHONPATH=build/release/python python3 tests/bench/python_run_bench.py [N] [BOOMSIM]
"""
import os
import concurrent.futures
import statistics
import subprocess
import sys
import tempfile
import time

import boomsim

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def median_ms(action, n):
    times = []
    for i in range(n):
        start = time.perf_counter()
        action(i)
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    binary = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "build", "release", "boomsim")
    with tempfile.TemporaryDirectory() as tmp:
        def cli(i):
            subprocess.run([binary, "run", "--out", os.path.join(tmp, f"cli{i}"), "--only", "csv"],
                           check=True, capture_output=True)

        def to_folder(i):
            boomsim.run(None, out=os.path.join(tmp, f"py{i}"))

        boomsim.run()  # warm: the first call loads nothing more, but pays the page faults
        figures = {
            "boomsim run --only csv (CLI)": median_ms(cli, n),
            "boomsim.run(out=DIR) (csv)": median_ms(to_folder, n),
            "boomsim.run() (in memory)": median_ms(lambda i: boomsim.run(), n),
        }
    code = "import time; t = time.perf_counter(); import boomsim; print(time.perf_counter() - t)"
    imports = [float(subprocess.run([sys.executable, "-c", code], check=True, text=True,
                                    capture_output=True, env=os.environ).stdout) for _ in range(5)]
    figures["import boomsim (once)"] = 1e3 * statistics.median(imports)
    print(f"paper job (20 s simulated, 2001 samples), median of {n} runs:")
    for name, ms in figures.items():
        print(f"  {name:32s} {ms:8.1f} ms")
    cpus = len(os.sched_getaffinity(0))
    runs = 4 * cpus
    start = time.perf_counter()
    for _ in range(runs):
        boomsim.run()
    serial = time.perf_counter() - start
    start = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(cpus) as pool:
        list(pool.map(lambda _: boomsim.run(), range(runs)))
    threaded = time.perf_counter() - start
    print(f"{runs} runs of run(): {1e3 * serial:.0f} ms one after another, "
          f"{1e3 * threaded:.0f} ms on {cpus} threads ({serial / threaded:.2f}x)")


if __name__ == "__main__":
    main()
