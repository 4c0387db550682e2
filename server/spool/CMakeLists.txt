# boomsim_spool: the spool protocol: folders, ids, status.json, who may read what.
add_library(boomsim_spool
  spool.cc
)
target_link_libraries(boomsim_spool
  PUBLIC boomsim_job boomsim_base boomsim_sim nlohmann_json::nlohmann_json)
