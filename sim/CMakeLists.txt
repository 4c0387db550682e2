# boomsim_sim: physics and control only; no files, no drawing.
add_library(boomsim_sim
  parameters.cc
  model.cc
  cantilever_modes.cc
  cantilever_model.cc
  reference.cc
  path.cc
  controller.cc
  plugin_law.cc
  actuators.cc
  hydraulics.cc
  hydraulic_checks.cc
  sensors.cc
  disturbance.cc
  envelope.cc
  chassis.cc
  stability_cases.cc
  second_order_solver.cc
  integrators.cc
  method_choice.cc
  linearize.cc
  simulate.cc
  compile.cc
  ${CMAKE_CURRENT_BINARY_DIR}/version.cc
)
# The version, commit and tree state, written at every build (only a change recompiles it).
add_custom_target(boomsim_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/version.cc -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cc
  COMMENT "" VERBATIM)
add_dependencies(boomsim_sim boomsim_version)
# include/: boomsim/controller_plugin.h, the C interface of controller plug-ins.
target_include_directories(boomsim_sim PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(boomsim_sim
  PUBLIC Eigen3::Eigen tl::expected
  PRIVATE SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
          SUNDIALS::sunlinsoldense OpenSSL::Crypto ${CMAKE_DL_LIBS})
