// A Scenario (plant, initial state, reference, controller, its drives and sensors, the
// environment, solver settings) and the integration that turns it into a Trajectory.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <variant>

#include <tl/expected.hpp>

#include "sim/actuators.h"
#include "sim/chassis.h"
#include "sim/controller.h"
#include "sim/disturbance.h"
#include "sim/envelope.h"
#include "sim/methods.h"
#include "sim/parameters.h"
#include "sim/reference.h"
#include "sim/sensors.h"
#include "sim/trajectory.h"

namespace boomsim::sim {

using boomsim::to_string;

struct SolverSettings {
  double duration = 20.0;         // [s]
  double sample_interval = 0.01;  // [s]
  IntegrationMethod method = IntegrationMethod::automatic;
  int max_order = 0;  // bdf (1-5) and adams (1-12); 0: the method's highest
  ErkTable erk_table = ErkTable::fehlberg_13_7_8;
  double rtol = 1e-8;
  double atol = 1e-10;
  double max_step = 0.0;       // 0: no limit
  long max_steps = 2'000'000;  // internal steps over the whole run (a row of steps.csv each)
  // A boom deflecting more than this fraction of its length ends the run as diverged: far beyond
  // the small deflections the assumed modes describe (0: never).
  double divergence_deflection = 0.1;

  bool operator==(const SolverSettings&) const = default;
};

struct InitialState {
  Vector6 x1 = (Vector6() << 2 * std::numbers::pi / 3, 0.52, 0, 0, 0, 0).finished();
  Vector6 x2 = Vector6::Zero();

  bool operator==(const InitialState&) const = default;
};

struct Scenario {
  VehicleParameters vehicle;
  InitialState initial;
  Reference reference;
  ControllerSettings controller;
  ActuatorSettings actuators;
  SensorSettings sensors;
  DisturbanceSettings disturbance;
  JointRanges joint_ranges;  // [vehicle] theta1_range, theta2_range, joint2_range
  EnvelopeSettings envelope;
  ChassisParameters chassis;  // [vehicle.chassis]
  SolverSettings solver;

  // The sampled controller's period and delay; null when the law acts continuously.
  const SampledTiming* sampled() const { return std::get_if<SampledTiming>(&controller.timing); }

  bool operator==(const Scenario&) const = default;
};

// Number of fixed-rate samples a run produces (t = 0, Δ, 2Δ, …, and the end time).
std::size_t sample_count(const SolverSettings& solver);

struct SimulationError {
  std::string message;  // CVODE's own message where it gave one
  double time_reached = 0;
};

// Called with the fraction of simulated time done, in [0, 1], a few hundred times at most.
using ProgressFn = std::function<void(double fraction)>;

tl::expected<Trajectory, SimulationError> simulate(const Scenario& scenario,
                                                   const ProgressFn& progress = {});

}  // namespace boomsim::sim
