# Benchmarks: programs that print figures; never run as tests.
add_executable(simulate_bench simulate_bench.cc)
target_link_libraries(simulate_bench PRIVATE boomsim_sim boomsim_render)

# Through the module, as boomsim draws (not linked with the drawing libraries: it measures their
# load).
add_executable(figures_bench figures_bench.cc)
target_include_directories(figures_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(figures_bench PRIVATE boomsim_render_spec boomsim_sim)
add_dependencies(figures_bench boomsim boomsim_render_module)
target_compile_definitions(figures_bench PRIVATE BOOMSIM_BINARY="$<TARGET_FILE:boomsim>"
                           BOOMSIM_MODULE_DIR="$<TARGET_FILE_DIR:boomsim_render_module>"
                           BOOMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(video_bench video_bench.cc)
target_link_libraries(video_bench PRIVATE boomsim_video)

add_executable(null_worker null_worker.cc)
add_executable(daemon_bench daemon_bench.cc)
target_link_libraries(daemon_bench PRIVATE boomsim_spool)
add_dependencies(daemon_bench boomsimd null_worker)
target_compile_definitions(daemon_bench PRIVATE BOOMSIMD_BINARY="$<TARGET_FILE:boomsimd>"
                                                NULL_WORKER="$<TARGET_FILE:null_worker>")

add_executable(startup_bench startup_bench.cc)
target_link_libraries(startup_bench PRIVATE boomsim_spool)
add_dependencies(startup_bench boomsim boomsimd)
target_compile_definitions(startup_bench PRIVATE BOOMSIM_BINARY="$<TARGET_FILE:boomsim>"
  BOOMSIMD_BINARY="$<TARGET_FILE:boomsimd>" BOOMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(run_bench run_bench.cc)
target_include_directories(run_bench PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(run_bench boomsim)
target_compile_definitions(run_bench PRIVATE BOOMSIM_BINARY="$<TARGET_FILE:boomsim>")

add_executable(features_bench features_bench.cc)
target_link_libraries(features_bench PRIVATE boomsim_sim)

add_executable(study_bench study_bench.cc)
target_link_libraries(study_bench PRIVATE boomsim_study)
target_include_directories(study_bench PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(study_bench boomsim)
target_compile_definitions(study_bench PRIVATE BOOMSIM_BINARY="$<TARGET_FILE:boomsim>")

add_executable(exponential_trial exponential_trial.cc)
target_link_libraries(exponential_trial PRIVATE boomsim_sim)

add_executable(plugin_bench plugin_bench.cc)
target_link_libraries(plugin_bench PRIVATE boomsim_sim)
add_dependencies(plugin_bench paper_pd)
target_compile_definitions(plugin_bench PRIVATE BOOMSIM_PAPER_PD="$<TARGET_FILE:paper_pd>")
