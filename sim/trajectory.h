// Trajectory: the one contract between simulation and everything downstream (figures, video,
// report). Fixed-rate samples of the closed loop plus the integrator's statistics.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "sim/methods.h"
#include "sim/parameters.h"

namespace boomsim::sim {

struct Sample {
  double t = 0;
  Vector6 x1 = Vector6::Zero();                            // θ1 θ2 q11 q12 q21 q22
  Vector6 x2 = Vector6::Zero();                            // their rates
  Vector6 Q = Vector6::Zero();                             // generalized forces actually applied
  Vector6 r = Vector6::Zero();                             // reference
  Eigen::Vector2d platform = Eigen::Vector2d::Zero();      // work platform (x, y) [m]
  Eigen::Vector2d platform_ref = Eigen::Vector2d::Zero();  // platform position of the reference
  double energy = 0;                                       // plant's kinetic + potential energy [J]
  double lyapunov = 0;                                     // V2 = ½ z1ᵀz1 + ½ z2ᵀz2
};

struct SolverStatistics {
  long steps = 0;
  long rhs_evals = 0;  // by the integrator itself
  long jacobian_evals = 0;
  long jacobian_rhs_evals = 0;  // spent on difference-quotient Jacobians
  long linear_setups = 0;
  long error_test_fails = 0;
  long nonlinear_iters = 0;
  long nonlinear_conv_fails = 0;
  double last_step = 0;
  long restarts = 0;  // at the reference's breakpoints
  double wall_seconds = 0;
};

// One internal integrator step: where it ended, its size and the method order used.
struct StepRecord {
  double t;
  double h;
  int order;
};

// The method a run was integrated with: the job's, or what `auto` chose for it, and why.
struct MethodUsed {
  IntegrationMethod method = IntegrationMethod::bdf;
  ErkTable erk_table = ErkTable::fehlberg_13_7_8;  // erk only
  int max_order = 5;                               // bdf and adams: the highest order allowed
  std::string reason;  // auto: the rule's figures and its verdict; otherwise "named by the job"

  bool operator==(const MethodUsed&) const = default;
};

struct Trajectory {
  VehicleParameters vehicle;  // the plant the samples belong to
  std::vector<Sample> samples;
  std::vector<StepRecord> steps;
  SolverStatistics stats;
  MethodUsed method;
};

}  // namespace boomsim::sim
