# boomsim_cli: the `boomsim` commands (main.cc is the binary's): argument handling, printing and
# the exit codes; it may use every room, and nothing links it but the binary and its tests.
add_library(boomsim_cli
  cli.cc
  study_cli.cc
  job_argument.cc
  linear_cli.cc
  stability_cli.cc
  spool_commands.cc
)
target_link_libraries(boomsim_cli
  PUBLIC boomsim_study boomsim_run boomsim_outputs boomsim_spool boomsim_job boomsim_base
         boomsim_sim boomsim_render_spec)
