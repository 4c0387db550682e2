# boomsim: simulation (sim/), rendering (render/), job files, CLI and daemon (server/).
cmake_minimum_required(VERSION 3.25)
project(boomsim VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BOOMSIM_TESTS "Build the test suite" ON)
option(BOOMSIM_BENCH "Build the benchmarks in tests/bench" ON)
option(BOOMSIM_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
# The Python package (python/): not under sanitizers (Python would need their runtime preloaded).
option(BOOMSIM_PYTHON "Build the Python package boomsim (pybind11)" ON)
option(BOOMSIM_PCH "Precompile the third-party headers (g++ only: clang refuses a shared one)" ON)
set(BOOMSIM_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")

add_compile_options(-Wall -Wextra -Wpedantic)
if(BOOMSIM_SANITIZE)
  # The C++ targets only: the C plug-ins (examples/, tests' laws) are built by the C compiler,
  # g++'s cc, whose ASan runtime cannot share a process with clang's; uninstrumented, they load
  # into the sanitized binaries as a user's plug-in would.
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fsanitize=${BOOMSIM_SANITIZE}>
                      $<$<COMPILE_LANGUAGE:CXX>:-fno-omit-frame-pointer>
                      $<$<COMPILE_LANGUAGE:CXX>:-fno-sanitize-recover=all>)
  add_link_options($<$<LINK_LANGUAGE:CXX>:-fsanitize=${BOOMSIM_SANITIZE}>)
endif()
# The fuzz targets build in the sanitizer tree (clang): the rooms with parsers get libFuzzer's
# coverage instrumentation (below), the numerical code does not, so the tests stay fast.
if(BOOMSIM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "BOOMSIM_FUZZ needs clang++ (libFuzzer); this is ${CMAKE_CXX_COMPILER_ID}")
endif()
if(BOOMSIM_FUZZ AND NOT BOOMSIM_SANITIZE MATCHES "address")
  message(FATAL_ERROR "BOOMSIM_FUZZ needs BOOMSIM_SANITIZE with address (the fuzz targets' checks)")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(tomlplusplus 3.3 REQUIRED)
find_package(tl-expected REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# MathGL draws the figures; its CMake package drags in every GUI back-end, so the library alone.
find_library(MATHGL_LIBRARY mgl REQUIRED)
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs videoio)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  list(APPEND OPENCV_LIBRARIES ${OPENCV_${module}_LIBRARY})
endforeach()
# The figures need no videoio: its closure (libavformat and the codecs) is the video's alone.
set(OPENCV_FIGURE_LIBRARIES ${OPENCV_core_LIBRARY} ${OPENCV_imgproc_LIBRARY}
    ${OPENCV_imgcodecs_LIBRARY})

# Off-screen GL: link libOSMesa alone (it exports the gl* functions; see docs/DEPENDENCIES.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_package(assimp 5.2 REQUIRED)
find_package(Threads REQUIRED)

# Every library is also linked into the render module (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Binaries name only the shared libraries they use: a light command must not load what a library
# it links would need for code it never pulls in (libsystemd for the daemon, say).
add_link_options(LINKER:--as-needed)

# The installed layout: binaries in bin/, the render module in lib/boomsim/, the assets in
# share/boomsim/assets/; each finds the next by a path relative to itself.
include(GNUInstallDirs)
set(BOOMSIM_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/boomsim)
set(BOOMSIM_ASSET_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/boomsim/assets)
file(RELATIVE_PATH BOOMSIM_MODULE_RELATIVE /${CMAKE_INSTALL_BINDIR} /${BOOMSIM_MODULE_DIR})
file(RELATIVE_PATH BOOMSIM_ASSETS_RELATIVE /${BOOMSIM_MODULE_DIR} /${BOOMSIM_ASSET_INSTALL_DIR})

add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(server)
add_subdirectory(examples/controllers)
if(BOOMSIM_PYTHON AND NOT BOOMSIM_SANITIZE)
  add_subdirectory(python)
endif()
# Half of a typical translation unit's time is Eigen, toml++, nlohmann/json and the standard
# library's headers: each room parses them once. g++ only: clang's check of a precompiled header
# against each command line is stricter than the tests' shared one allows (tests/CMakeLists.txt).
if(BOOMSIM_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(BOOMSIM_PCH_STD <algorithm> <array> <cmath> <filesystem> <fstream> <functional> <map>
      <memory> <optional> <sstream> <string> <string_view> <vector> <Eigen/Dense>
      <tl/expected.hpp>)
  foreach(target boomsim_sim boomsim_render_spec boomsim_figures boomsim_video boomsim_base)
    target_precompile_headers(${target} PRIVATE ${BOOMSIM_PCH_STD})
  endforeach()
  target_precompile_headers(boomsim_job PRIVATE ${BOOMSIM_PCH_STD} <toml++/toml.h>)
  foreach(room outputs run study spool daemon cli)
    target_precompile_headers(boomsim_${room} PRIVATE ${BOOMSIM_PCH_STD} <toml++/toml.h>
                              <nlohmann/json.hpp>)
  endforeach()
endif()
if(BOOMSIM_FUZZ)
  foreach(room base job study daemon spool)
    target_compile_options(boomsim_${room} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()

install(DIRECTORY assets/meshes assets/jobs DESTINATION ${BOOMSIM_ASSET_INSTALL_DIR}
        PATTERN "*.py" EXCLUDE)
# What a controller plug-in compiles against (docs/PLUGINS.md).
install(FILES include/boomsim/controller_plugin.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/boomsim)

if(BOOMSIM_TESTS OR BOOMSIM_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()

# The Debian package (CPack DEB): `cmake --workflow --preset package`; see packaging/README.md.
add_subdirectory(packaging)
