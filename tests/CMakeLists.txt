# Unit tests mirror the source folders; integration tests run the real binaries.
# The main command installs only what boomsim needs; the tests come with `.ci/install-deps --tests`.
find_package(GTest)
if(NOT GTest_FOUND)
  message(STATUS "boomsim: no GoogleTest, so no tests in this tree (bash .ci/install-deps --tests)")
  return()
endif()
if(BOOMSIM_FUZZ)
  add_subdirectory(fuzz)  # in the sanitizer tree (clang): ctest's fuzz.* tests
endif()

# The house's walls, from the source text: includes against ARCHITECTURE.md's room table, file
# and function lengths, a test (or a named cover) for every source.
# Debian's python3 (where python3-pytest is), before any other on the PATH.
find_program(BOOMSIM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(BOOMSIM_PYTHON3 python3 REQUIRED)
foreach(check rooms lengths tests)
  add_test(NAME structure.${check}
           COMMAND ${BOOMSIM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/structure/check_structure.py
                   ${check} ${PROJECT_SOURCE_DIR})
endforeach()
add_test(NAME structure.checker
         COMMAND ${BOOMSIM_PYTHON3} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/structure/check_structure_test.py)
set_tests_properties(structure.checker PROPERTIES ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

# The Python package (python/): pytest against the boomsim binary, and the notebook example.
if(TARGET boomsim_python)
  set(python_environment PYTHONPATH=${PROJECT_BINARY_DIR}/python
      BOOMSIM_BINARY=$<TARGET_FILE:boomsim> BOOMSIM_BUILD_DIR=${PROJECT_BINARY_DIR}
      PYTHONDONTWRITEBYTECODE=1 MPLBACKEND=Agg)
  foreach(part run controller linear study install)
    add_test(NAME python.${part}
             COMMAND ${BOOMSIM_PYTHON3} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${part}.py)
    set_tests_properties(python.${part} PROPERTIES ENVIRONMENT "${python_environment}")
  endforeach()
  add_test(NAME python.notebook
           COMMAND ${BOOMSIM_PYTHON3} ${PROJECT_SOURCE_DIR}/examples/notebook.py
                   ${CMAKE_CURRENT_BINARY_DIR}/notebook-out)
  set_tests_properties(python.notebook PROPERTIES ENVIRONMENT "${python_environment}")
endif()

include(GoogleTest)

# The tests' precompiled headers, one for the tests of sim/ and render/ and one for those of
# server/ (toml++ and nlohmann/json besides): a test is one translation unit, too small for one of
# its own, so each reuses the PCH of a small executable built with the same flags.
if(BOOMSIM_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_executable(boomsim_test_pch_sim pch_main.cc)
  target_link_libraries(boomsim_test_pch_sim PRIVATE boomsim_sim GTest::gtest)
  target_precompile_headers(boomsim_test_pch_sim PRIVATE ${BOOMSIM_PCH_STD} <gtest/gtest.h>)
  add_executable(boomsim_test_pch_server pch_main.cc)
  target_link_libraries(boomsim_test_pch_server PRIVATE boomsim_job GTest::gtest
                                                        nlohmann_json::nlohmann_json)
  target_precompile_headers(boomsim_test_pch_server PRIVATE ${BOOMSIM_PCH_STD} <gtest/gtest.h>
                            <toml++/toml.h> <nlohmann/json.hpp>)
endif()

# boomsim_test(NAME SOURCES... LINK ROOMS... [RESOURCE_LOCK LOCK] [TIMEOUT S]): a test links only
# the rooms it tests (their libraries); LOCK keeps its tests from running at once; each test may
# take S seconds (300 unless told).
function(boomsim_test name)
  cmake_parse_arguments(PARSE_ARGV 1 TEST "" "RESOURCE_LOCK;TIMEOUT" "LINK")
  if(NOT TEST_LINK)
    message(FATAL_ERROR "boomsim_test(${name}): name the rooms it links (LINK ...)")
  endif()
  add_executable(${name} ${TEST_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${TEST_LINK} GTest::gtest_main)
  if(TARGET boomsim_test_pch_sim)
    # A test of a room with job files (toml++ among its headers) takes the server tests' PCH.
    set(pch boomsim_test_pch_sim)
    foreach(lib ${TEST_LINK})
      if(NOT lib MATCHES "^boomsim_(sim|render|render_spec|base|progress)$")
        set(pch boomsim_test_pch_server)
      endif()
    endforeach()
    target_precompile_headers(${name} REUSE_FROM ${pch})
  endif()
  target_compile_definitions(${name} PRIVATE
    BOOMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BOOMSIM_BINARY="$<TARGET_FILE:boomsim>")
  if(NOT TEST_TIMEOUT)
    set(TEST_TIMEOUT 300)
  endif()
  set(properties TIMEOUT ${TEST_TIMEOUT})
  if(TEST_RESOURCE_LOCK)
    list(APPEND properties RESOURCE_LOCK ${TEST_RESOURCE_LOCK})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

boomsim_test(model_test sim/model_test.cc LINK boomsim_sim)
boomsim_test(cantilever_modes_test sim/cantilever_modes_test.cc LINK boomsim_sim)
boomsim_test(cantilever_model_test sim/cantilever_model_test.cc LINK boomsim_sim)
boomsim_test(disturbance_test sim/disturbance_test.cc LINK boomsim_sim)
boomsim_test(reference_test sim/reference_test.cc LINK boomsim_sim)
boomsim_test(controller_test sim/controller_test.cc LINK boomsim_sim)
boomsim_test(simulate_test sim/simulate_test.cc LINK boomsim_sim)
boomsim_test(envelope_test sim/envelope_test.cc LINK boomsim_sim)
boomsim_test(chassis_test sim/chassis_test.cc LINK boomsim_sim)
boomsim_test(hydraulics_test sim/hydraulics_test.cc LINK boomsim_sim)
boomsim_test(hydraulic_checks_test sim/hydraulic_checks_test.cc LINK boomsim_sim)
boomsim_test(stability_cases_test sim/stability_cases_test.cc LINK boomsim_sim)
boomsim_test(realism_test sim/realism_test.cc LINK boomsim_sim)
boomsim_test(path_test sim/path_test.cc LINK boomsim_sim)
boomsim_test(guarded_test sim/guarded_test.cc LINK boomsim_sim)
boomsim_test(compile_test sim/compile_test.cc LINK boomsim_sim)
boomsim_test(linearize_test sim/linearize_test.cc LINK boomsim_sim)
boomsim_test(linearize_hydraulic_test sim/linearize_hydraulic_test.cc LINK boomsim_sim)
boomsim_test(png_test render/png_test.cc LINK boomsim_render)
boomsim_test(figures_test render/figures_test.cc LINK boomsim_render)
boomsim_test(hydraulic_figures_test render/hydraulic_figures_test.cc LINK boomsim_render)
boomsim_test(scene_cylinders_test render/scene_cylinders_test.cc LINK boomsim_video)
boomsim_test(meshes_test render/meshes_test.cc LINK boomsim_video)
boomsim_test(scene_test render/scene_test.cc LINK boomsim_video)
boomsim_test(scene_geometry_test render/scene_geometry_test.cc LINK boomsim_video)
boomsim_test(scene_frame_test render/scene_frame_test.cc LINK boomsim_video)
boomsim_test(video_test render/video_test.cc LINK boomsim_video)
find_library(TINYXML2_LIBRARY tinyxml2 REQUIRED)
foreach(t png_test figures_test meshes_test scene_test scene_geometry_test scene_frame_test
    video_test hydraulic_figures_test scene_cylinders_test)
  target_link_libraries(${t} PRIVATE ${OPENCV_LIBRARIES} ${TINYXML2_LIBRARY})
  target_include_directories(${t} SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
endforeach()
boomsim_test(job_test server/job/job_test.cc LINK boomsim_job)
boomsim_test(job_keys_test server/job/job_keys_test.cc LINK boomsim_job)
boomsim_test(warnings_test server/job/warnings_test.cc LINK boomsim_job)
boomsim_test(key_rows_test server/job/key_rows_test.cc LINK boomsim_job)
boomsim_test(study_test server/study/study_test.cc LINK boomsim_study)
boomsim_test(study_run_test server/study/study_run_test.cc LINK boomsim_study)
boomsim_test(study_warnings_test server/study/study_warnings_test.cc LINK boomsim_study)
boomsim_test(study_regions_test server/study/study_regions_test.cc LINK boomsim_study)
boomsim_test(study_labels_test server/study/study_labels_test.cc LINK boomsim_study)
boomsim_test(summary_columns_test server/study/summary_columns_test.cc LINK boomsim_study)
boomsim_test(study_heatmaps_test server/study/study_heatmaps_test.cc LINK boomsim_study)
boomsim_test(validator_test server/job/validator_test.cc LINK boomsim_daemon boomsim_outputs)
boomsim_test(progress_test server/run/progress_test.cc LINK boomsim_progress)
boomsim_test(command_line_test server/base/command_line_test.cc LINK boomsim_base)
boomsim_test(spool_test server/spool/spool_test.cc LINK boomsim_spool)
boomsim_test(intake_test server/daemon/intake_test.cc LINK boomsim_daemon)
boomsim_test(queue_test server/daemon/queue_test.cc LINK boomsim_daemon)
boomsim_test(validation_test server/daemon/validation_test.cc LINK boomsim_daemon)
boomsim_test(workers_test server/daemon/workers_test.cc LINK boomsim_daemon)
boomsim_test(recovery_test server/daemon/recovery_test.cc LINK boomsim_daemon)
boomsim_test(loop_test server/daemon/loop_test.cc LINK boomsim_daemon)
boomsim_test(config_test server/daemon/config_test.cc LINK boomsim_daemon)
boomsim_test(daemon_unit_test server/daemon/daemon_test.cc LINK boomsim_daemon)
boomsim_test(metrics_test server/outputs/metrics_test.cc LINK boomsim_outputs)
boomsim_test(hydraulic_metrics_test server/outputs/hydraulic_metrics_test.cc LINK boomsim_outputs)
boomsim_test(report_hydraulics_test server/outputs/report_hydraulics_test.cc LINK boomsim_outputs)
boomsim_test(check_test server/outputs/check_test.cc LINK boomsim_outputs)
boomsim_test(report_unit_test server/outputs/report_test.cc LINK boomsim_outputs boomsim_render)
boomsim_test(manifest_test server/outputs/manifest_test.cc LINK boomsim_outputs)
boomsim_test(warnings_report_test server/outputs/warnings_report_test.cc LINK boomsim_outputs)
boomsim_test(frequencies_test server/outputs/frequencies_test.cc LINK boomsim_outputs)
boomsim_test(report_test integration/report_test.cc LINK boomsim_outputs)
add_dependencies(report_test boomsim boomsim_render_module)
target_link_libraries(report_test PRIVATE ${OPENCV_LIBRARIES})
target_include_directories(report_test SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
boomsim_test(atomic_file_test server/base/atomic_file_test.cc LINK boomsim_base)
boomsim_test(trajectory_csv_test server/outputs/trajectory_csv_test.cc LINK boomsim_outputs)
boomsim_test(trajectory_csv_derived_test server/outputs/trajectory_csv_derived_test.cc LINK boomsim_outputs)
boomsim_test(csv_metadata_test server/outputs/csv_metadata_test.cc LINK boomsim_outputs)
boomsim_test(cli_test integration/cli_test.cc LINK boomsim_base)
boomsim_test(drawing_memory_test server/base/drawing_memory_test.cc LINK boomsim_base)
add_dependencies(drawing_memory_test boomsim boomsim_render_module)
add_dependencies(cli_test boomsim boomsim_render_module)
target_compile_definitions(cli_test PRIVATE BOOMSIM_PROJECT_VERSION="${PROJECT_VERSION}")
boomsim_test(study_cli_test integration/study_cli_test.cc LINK boomsim_base)
add_dependencies(study_cli_test boomsim boomsim_render_module)
boomsim_test(warnings_cli_test integration/warnings_cli_test.cc LINK boomsim_base)
add_dependencies(warnings_cli_test boomsim)
boomsim_test(stability_cli_test integration/stability_cli_test.cc LINK boomsim_base)
add_dependencies(stability_cli_test boomsim boomsim_render_module)
boomsim_test(hydraulic_cli_test integration/hydraulic_cli_test.cc LINK boomsim_base)
add_dependencies(hydraulic_cli_test boomsim boomsim_render_module)
# Each test process starts its own one-node Slurm on fixed ports: never two at once.
boomsim_test(slurm_test integration/slurm_test.cc LINK boomsim_study RESOURCE_LOCK local_slurm)
add_dependencies(slurm_test boomsim)
boomsim_test(daemon_test integration/daemon_test.cc LINK boomsim_spool)
add_dependencies(daemon_test boomsim boomsimd boomsim_render_module)
target_compile_definitions(daemon_test PRIVATE BOOMSIMD_BINARY="$<TARGET_FILE:boomsimd>")
boomsim_test(module_test integration/module_test.cc LINK boomsim_base)
add_dependencies(module_test boomsim boomsimd boomsim_render_module)
target_compile_definitions(module_test PRIVATE BOOMSIMD_BINARY="$<TARGET_FILE:boomsimd>"
  CMAKE_COMMAND="${CMAKE_COMMAND}" BOOMSIM_BUILD_DIR="${PROJECT_BINARY_DIR}")
# Builds the Debian package from this tree, installs it, serves a job and purges it (root only):
# one test at a time on a machine, and never beside another that installs packages. Not in the
# sanitizer tree: what users install is the release build.
if(NOT BOOMSIM_SANITIZE)
  boomsim_test(package_test integration/package_test.cc LINK boomsim_base
               RESOURCE_LOCK system_package TIMEOUT 900)
  add_dependencies(package_test boomsim boomsimd boomsim_render_module)
  target_compile_definitions(package_test PRIVATE CPACK_COMMAND="${CMAKE_CPACK_COMMAND}"
    BOOMSIM_BUILD_DIR="${PROJECT_BINARY_DIR}" BOOMSIM_PACKAGE_VERSION="${PROJECT_VERSION}")
endif()

# The controller plug-ins of the tests: sim/plugins/test_law.c built once per fault
# (BOOMSIM_TEST_FAULT, its numbers as the file defines them), and the examples' paper PD.
set(BOOMSIM_TEST_FAULTS error nan slow abi no_destroy impure crash refuse overflow)
set(fault_number 1)
foreach(fault ${BOOMSIM_TEST_FAULTS})
  add_library(test_law_${fault} MODULE sim/plugins/test_law.c)
  target_include_directories(test_law_${fault} PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_compile_definitions(test_law_${fault} PRIVATE BOOMSIM_TEST_FAULT=${fault_number})
  set_target_properties(test_law_${fault} PROPERTIES PREFIX "" C_STANDARD 11
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugins)
  math(EXPR fault_number "${fault_number} + 1")
  list(APPEND test_laws test_law_${fault})
endforeach()
boomsim_test(plugin_law_test sim/plugin_law_test.cc LINK boomsim_sim)
boomsim_test(job_plugin_test server/job/job_plugin_test.cc LINK boomsim_job)
boomsim_test(plugin_cli_test integration/plugin_cli_test.cc LINK boomsim_base)
add_dependencies(plugin_cli_test boomsim)
boomsim_test(daemon_plugin_test integration/daemon_plugin_test.cc LINK boomsim_spool)
add_dependencies(daemon_plugin_test boomsim boomsimd)
target_compile_definitions(daemon_plugin_test PRIVATE BOOMSIMD_BINARY="$<TARGET_FILE:boomsimd>")
foreach(t plugin_law_test job_plugin_test plugin_cli_test daemon_plugin_test job_keys_test
        slurm_test)
  add_dependencies(${t} ${test_laws} paper_pd scheduled_pd)
  target_compile_definitions(${t} PRIVATE
    BOOMSIM_TEST_PLUGINS="${CMAKE_CURRENT_BINARY_DIR}/plugins"
    BOOMSIM_PAPER_PD="$<TARGET_FILE:paper_pd>" BOOMSIM_SCHEDULED_PD="$<TARGET_FILE:scheduled_pd>")
endforeach()

if(BOOMSIM_BENCH)
  add_subdirectory(bench)
endif()
