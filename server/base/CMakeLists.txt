# boomsim_base: what every server room stands on; it knows no job, no run, no spool.
add_library(boomsim_base
  atomic_file.cc
  command_line.cc
  drawing_memory.cc
  self_exec.cc
  text.cc
)
target_include_directories(boomsim_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(boomsim_base PUBLIC boomsim_sim tl::expected)
