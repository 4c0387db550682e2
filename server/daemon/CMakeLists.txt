# boomsim_daemon: boomsimd. It runs jobs through `boomsim run` in child processes, so of the run
# room it links only the progress protocol. One file per part (see ARCHITECTURE.md).
add_library(boomsim_daemon
  config.cc
  daemon.cc
  intake.cc
  loop.cc
  owner_access.cc
  queue.cc
  recovery.cc
  validation.cc
  workers.cc
)
target_link_libraries(boomsim_daemon
  PUBLIC boomsim_spool boomsim_progress boomsim_job boomsim_base boomsim_sim
  PRIVATE PkgConfig::SYSTEMD)
