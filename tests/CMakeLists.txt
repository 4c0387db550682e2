# Unit tests mirror the source folders; integration tests run the real binaries.
if(BOOMSIM_FUZZ)
  add_subdirectory(fuzz)  # the fuzz build (clang, sanitizers) runs only the fuzz targets
  return()
endif()

find_package(GTest REQUIRED)
include(GoogleTest)

function(boomsim_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE boomsim_server GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    BOOMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BOOMSIM_BINARY="$<TARGET_FILE:boomsim>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

boomsim_test(model_test sim/model_test.cc)
boomsim_test(reference_test sim/reference_test.cc)
boomsim_test(controller_test sim/controller_test.cc)
boomsim_test(simulate_test sim/simulate_test.cc)
boomsim_test(png_test render/png_test.cc)
boomsim_test(figures_test render/figures_test.cc)
find_library(TINYXML2_LIBRARY tinyxml2 REQUIRED)
foreach(t png_test figures_test)
  target_link_libraries(${t} PRIVATE ${OPENCV_LIBRARIES} ${TINYXML2_LIBRARY})
  target_include_directories(${t} SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
endforeach()
boomsim_test(job_test server/job_test.cc)
boomsim_test(atomic_file_test server/atomic_file_test.cc)
boomsim_test(trajectory_csv_test server/trajectory_csv_test.cc)
boomsim_test(cli_test integration/cli_test.cc)
add_dependencies(cli_test boomsim)

if(BOOMSIM_BENCH)
  add_subdirectory(bench)
endif()
