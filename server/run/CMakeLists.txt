# boomsim_progress: the progress protocol, both ends (the run writes it, boomsimd reads it).
add_library(boomsim_progress progress.cc)
target_link_libraries(boomsim_progress PUBLIC boomsim_base)

# boomsim_run: the pipeline of one run, and the folder that holds exactly one run.
add_library(boomsim_run
  run.cc
  run_folder.cc
)
target_link_libraries(boomsim_run
  PUBLIC boomsim_progress boomsim_outputs boomsim_job boomsim_base boomsim_sim
         boomsim_render_spec nlohmann_json::nlohmann_json)
