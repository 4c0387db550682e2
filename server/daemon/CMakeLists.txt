# boomsim_daemon: boomsimd. It runs jobs through `boomsim run` in child processes, so of the run
# room it links only the progress protocol.
add_library(boomsim_daemon
  daemon.cc
  owner_access.cc
)
target_link_libraries(boomsim_daemon
  PUBLIC boomsim_spool boomsim_progress boomsim_job boomsim_base boomsim_sim
  PRIVATE PkgConfig::SYSTEMD)
