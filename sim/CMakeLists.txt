# boomsim_sim: physics and control only; no files, no drawing.
add_library(boomsim_sim
  parameters.cc
  model.cc
  reference.cc
  path.cc
  controller.cc
  actuators.cc
  sensors.cc
  disturbance.cc
  second_order_solver.cc
  integrators.cc
  method_choice.cc
  simulate.cc
  compile.cc
)
target_include_directories(boomsim_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(boomsim_sim
  PUBLIC Eigen3::Eigen tl::expected
  PRIVATE SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense)
