# boomsim_server: job files and their validation, output files, the CLI.
add_library(boomsim_server
  job.cc
  job_writer.cc
  atomic_file.cc
  trajectory_csv.cc
  cli.cc
)
target_include_directories(boomsim_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(boomsim_server PUBLIC boomsim_sim boomsim_render tomlplusplus::tomlplusplus tl::expected)
target_compile_definitions(boomsim_server PRIVATE
  BOOMSIM_VERSION="${PROJECT_VERSION}" BOOMSIM_GIT_COMMIT="${BOOMSIM_GIT_COMMIT}")

add_executable(boomsim main.cc)
target_link_libraries(boomsim PRIVATE boomsim_server)
set_target_properties(boomsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
