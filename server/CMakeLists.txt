# boomsim_server: job files and their validation, output files, the CLI.
add_library(boomsim_server
  job.cc
  job_writer.cc
  atomic_file.cc
  trajectory_csv.cc
  metrics.cc
  manifest.cc
  report.cc
  check.cc
  command_line.cc
  spool.cc
  client.cc
  daemon.cc
  cli.cc
)
target_include_directories(boomsim_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(boomsim_server
  PUBLIC boomsim_sim boomsim_render tomlplusplus::tomlplusplus tl::expected nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto PkgConfig::SYSTEMD)
target_include_directories(boomsim_server SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_compile_definitions(boomsim_server PRIVATE
  BOOMSIM_VERSION="${PROJECT_VERSION}" BOOMSIM_GIT_COMMIT="${BOOMSIM_GIT_COMMIT}")

add_executable(boomsim main.cc)
target_link_libraries(boomsim PRIVATE boomsim_server)
add_executable(boomsimd boomsimd.cc)
target_link_libraries(boomsimd PRIVATE boomsim_server)
set_target_properties(boomsim boomsimd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# `cmake --build --preset paper-figures` (or the workflow of that name): the embedded paper job's
# six figures, regenerated into build/paper/ (what CI uploads).
add_custom_target(paper-figures
  COMMAND boomsim run --out ${PROJECT_SOURCE_DIR}/build/paper --only figures,report
  DEPENDS boomsim
  COMMENT "Drawing the paper's Figs. 1-6 into build/paper/"
  VERBATIM)
