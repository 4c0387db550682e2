// The hydraulic example the sim tests share: the example job's two cylinders, a vehicle of
// either mode family, and a PD loop holding the example's pose through them.
#pragma once

#include "sim/hydraulics.h"
#include "sim/simulate.h"

namespace boomsim::sim::testing {

inline constexpr double kPoseTheta1 = 2.0936372497166453, kPoseTheta2 = 0.42464397030290923;

inline HydraulicSettings example_cylinders() {
  HydraulicSettings h;
  h.cylinders[0] = {{0.8, -0.6}, {2.5, -0.35}, 0.16, 0.09, {2.4, 4.0}};
  h.cylinders[1] = {{-1.2, 0.4}, {1.0, 0.35}, 0.125, 0.07, {1.4, 2.6}};
  return h;
}

inline VehicleParameters vehicle(ModeFamily modes, double EI) {
  VehicleParameters p;
  p.model = ModelVariant::full;
  p.modes = modes;
  p.EI1 = p.EI2 = EI;
  p.load = 200;
  p.damping = {0.05, 0.05};  // the modes settle rather than ring for the integrator to follow
  return p;
}

// A scenario of cylinders holding the example's pose with PD (gravity compensated), stiff booms.
inline Scenario held_pose(double EI) {
  Scenario s;
  s.vehicle = vehicle(ModeFamily::pinned_pinned, EI);
  s.initial.x1 << kPoseTheta1, kPoseTheta2, 0, 0, 0, 0;
  Quintic hold;
  hold.theta1_start = hold.theta1_end = kPoseTheta1;
  hold.theta2_start = hold.theta2_end = kPoseTheta2;
  s.reference.form = hold;
  s.controller.kind = ControllerKind::pd;
  s.controller.actuation = Actuation::joints;
  s.controller.torque_map = TorqueMap::pins;
  s.controller.model = s.vehicle;
  s.controller.kp = {4.9e5, 2.5e5};
  s.controller.kd = {3.3e5, 1.7e5};
  s.actuators.kind = ActuatorKind::hydraulic;
  s.actuators.hydraulic = example_cylinders();
  const auto modes = hydraulic_modes(s.vehicle, s.actuators.hydraulic, kPoseTheta1, kPoseTheta2);
  for (int j = 0; j < 2; ++j) s.actuators.hydraulic.force_gain[j] = modes[j].force_gain;
  s.solver.method = IntegrationMethod::bdf;
  s.solver.duration = 4;
  s.solver.sample_interval = 0.01;
  return s;
}

}  // namespace boomsim::sim::testing
