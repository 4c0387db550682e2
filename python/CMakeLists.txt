# The Python package `boomsim` (pybind11): the extension boomsim._boomsim, linked with the rooms
# a run, a linearisation and a study use, and the pure-Python modules beside it. The build puts
# the package in build/<preset>/python/boomsim/ (PYTHONPATH=build/<preset>/python); `cmake
# --install` puts it in Debian's Python path (BOOMSIM_PYTHON_INSTALL_DIR).
# Debian's python3 (where python3-numpy and python3-pandas are), before any other on the PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 REQUIRED CONFIG)

# Debian's Python path: /usr/lib/python3/dist-packages for its own packages (prefix /usr),
# /usr/local/lib/python3.X/dist-packages for what is installed locally (any other prefix).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(default_dir lib/python3/dist-packages)
else()
  set(default_dir lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(BOOMSIM_PYTHON_INSTALL_DIR ${default_dir} CACHE STRING
    "Where cmake --install puts the Python package boomsim (relative to the prefix)")

pybind11_add_module(boomsim_python MODULE NO_EXTRAS
  module.cc
  run_binding.cc
  controller_binding.cc
  linear_binding.cc
  study_binding.cc
)
target_link_libraries(boomsim_python PRIVATE boomsim_study boomsim_run boomsim_outputs
                      boomsim_job boomsim_base boomsim_sim boomsim_render_spec)
target_include_directories(boomsim_python PRIVATE ${PROJECT_SOURCE_DIR})
set(package_dir ${PROJECT_BINARY_DIR}/python/boomsim)
# The render module's folder relative to the extension's: build tree and installed.
file(RELATIVE_PATH module_from_install /${BOOMSIM_PYTHON_INSTALL_DIR}/boomsim /${BOOMSIM_MODULE_DIR})
target_compile_definitions(boomsim_python PRIVATE
  BOOMSIM_PYTHON_MODULE_BUILD="../.." BOOMSIM_PYTHON_MODULE_INSTALL="${module_from_install}")
set_target_properties(boomsim_python PROPERTIES
  OUTPUT_NAME _boomsim LIBRARY_OUTPUT_DIRECTORY ${package_dir})
# Figures and reports from Python draw through the render module.
add_dependencies(boomsim_python boomsim_render_module)

set(python_sources __init__.py _job.py _run.py _linear.py _study.py)
set(copied)
foreach(source ${python_sources})
  add_custom_command(OUTPUT ${package_dir}/${source}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/boomsim/${source}
            ${package_dir}/${source}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/boomsim/${source} VERBATIM)
  list(APPEND copied ${package_dir}/${source})
endforeach()
add_custom_target(boomsim_python_sources ALL DEPENDS ${copied})
add_dependencies(boomsim_python boomsim_python_sources)

# Component python: `cmake --install` puts it in; the Debian package (packaging/, components
# Unspecified and deb) leaves it out, since it is not built for Debian's python3 policy.
install(TARGETS boomsim_python LIBRARY DESTINATION ${BOOMSIM_PYTHON_INSTALL_DIR}/boomsim
        COMPONENT python)
install(FILES ${copied} DESTINATION ${BOOMSIM_PYTHON_INSTALL_DIR}/boomsim COMPONENT python)
