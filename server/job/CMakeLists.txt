# boomsim_job: the job language (and the one TOML validator of every file a user writes).
add_library(boomsim_job
  validator.cc
  job.cc
  job_sections.cc
  job_plugin.cc
  job_writer.cc
  job_keys.cc
  job_keys_markdown.cc
  key_rows.cc
  job_file.cc
  warnings.cc
)
target_link_libraries(boomsim_job
  PUBLIC boomsim_base boomsim_sim boomsim_render_spec tomlplusplus::tomlplusplus tl::expected)
