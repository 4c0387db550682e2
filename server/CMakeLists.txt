# boomsim_server: everything a user touches, in rooms by concern:
#   job/      the job language: parsing, validation with positions, the resolved job
#   outputs/  atomic files, trajectory CSV, metrics, checks, report, manifest
#   run/      the pipeline of one run and its progress protocol
#   study/    study files: variants of a job (grid and random axes)
#   spool/    the spool, its client commands and boomsimd
#   cli/      argument parsing, exit codes, the `boomsim` commands
# It links no drawing library: what draws goes through the render module (render/module.h).
add_library(boomsim_server
  job/validator.cc
  job/job.cc
  job/job_writer.cc
  job/job_file.cc
  outputs/atomic_file.cc
  outputs/trajectory_csv.cc
  outputs/metrics.cc
  outputs/manifest.cc
  outputs/report.cc
  outputs/check.cc
  run/progress.cc
  run/run.cc
  run/run_folder.cc
  study/study.cc
  study/study_run.cc
  study/slurm.cc
  study/study_check.cc
  study/study_report.cc
  spool/spool.cc
  spool/client.cc
  spool/daemon.cc
  spool/owner_access.cc
  cli/command_line.cc
  cli/cli.cc
  cli/study_cli.cc
)
target_include_directories(boomsim_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(boomsim_server
  PUBLIC boomsim_sim boomsim_render_spec tomlplusplus::tomlplusplus tl::expected
         nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto PkgConfig::SYSTEMD)
# The manifest records the drawing libraries' versions from their headers (no linking).
target_include_directories(boomsim_server SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_compile_definitions(boomsim_server PRIVATE
  BOOMSIM_VERSION="${PROJECT_VERSION}" BOOMSIM_GIT_COMMIT="${BOOMSIM_GIT_COMMIT}")

add_executable(boomsim cli/main.cc)
target_link_libraries(boomsim PRIVATE boomsim_server)
add_executable(boomsimd spool/boomsimd.cc)
target_link_libraries(boomsimd PRIVATE boomsim_server)
set_target_properties(boomsim boomsimd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# boomsim draws through the module: building boomsim builds it.
add_dependencies(boomsim boomsim_render_module)
install(TARGETS boomsim boomsimd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# `cmake --build --preset paper-figures` (or the workflow of that name): the embedded paper job's
# six figures, regenerated into build/paper/ (what CI uploads).
add_custom_target(paper-figures
  COMMAND boomsim run --out ${PROJECT_SOURCE_DIR}/build/paper --only figures,report
  DEPENDS boomsim
  COMMENT "Drawing the paper's Figs. 1-6 into build/paper/"
  VERBATIM)
