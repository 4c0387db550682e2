// Vehicle parameters of the folding-boom model: Section IV of the paper are the defaults.
#pragma once

#include <array>
#include <numbers>
#include <string>

#include <Eigen/Dense>
#include "sim/enum_names.h"

namespace boomsim::sim {

using boomsim::to_string;

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

// Coordinates in x1 = [θ1 θ2 q11 q12 q21 q22]; x2 = ẋ1.
enum Coordinate { kTheta1 = 0, kTheta2, kQ11, kQ12, kQ21, kQ22 };
inline constexpr std::array<const char*, 6> kCoordinateNames = {"theta1", "theta2", "q11",
                                                                "q12",    "q21",    "q22"};

// Which equations of motion: the paper's as printed, the paper's with the two errata corrections
// (energy-consistent), or the complete assumed-mode Lagrangian (modal gravity, q-dependent
// inertia).
enum class ModelVariant { paper, consistent, full };

// Which assumed modes the booms bend in: the paper's pinned-pinned sin(iπs/l) (bending never moves
// the platform), or each boom's first two clamped-free modes with what it carries at its tip
// (sim/cantilever_modes.h; only with ModelVariant::full).
enum class ModeFamily { pinned_pinned, clamped_free };

struct VehicleParameters {
  ModelVariant model = ModelVariant::paper;
  ModeFamily modes = ModeFamily::pinned_pinned;
  double l1 = 7.5;                             // length of boom 1 [m]
  double l2 = 8.5;                             // length of boom 2 [m]
  double m1 = 650.0;                           // mass of boom 1 [kg]
  double m2 = 550.0;                           // mass of boom 2 [kg]
  double load = 150.0;                         // platform and load at the tip of boom 2 [kg]
  double g = 9.8;                              // gravity [m/s²]
  double EI1 = 6e8;                            // bending stiffness of boom 1 [N·m²]
  double EI2 = 5e8;                            // bending stiffness of boom 2 [N·m²]
  std::array<double, 2> damping = {0.0, 0.0};  // modal damping ratio ζ of boom 1, boom 2 [-]

  bool operator==(const VehicleParameters&) const = default;
};

// Returns an empty string when the parameters are physical, else which field is wrong and why.
std::string check_parameters(const VehicleParameters& p);

// Modal stiffness N (diagonal) and modal mass M (diagonal) of the four pinned-pinned modes
// φ_i(s) = sin(iπs/l), in the order q11 q12 q21 q22.
Eigen::Vector4d modal_stiffness(const VehicleParameters& p);
Eigen::Vector4d modal_mass(const VehicleParameters& p);
// Undamped natural frequencies of the modes with the joints locked [rad/s].
Eigen::Vector4d modal_frequencies(const VehicleParameters& p);

}  // namespace boomsim::sim

namespace boomsim {

template <>
struct EnumNames<sim::ModelVariant> {
  static constexpr std::array<std::pair<sim::ModelVariant, const char*>, 3> names = {{
      {sim::ModelVariant::paper, "paper"},
      {sim::ModelVariant::consistent, "consistent"},
      {sim::ModelVariant::full, "full"},
  }};
};

template <>
struct EnumNames<sim::ModeFamily> {
  static constexpr std::array<std::pair<sim::ModeFamily, const char*>, 2> names = {{
      {sim::ModeFamily::pinned_pinned, "pinned-pinned"},
      {sim::ModeFamily::clamped_free, "clamped-free"},
  }};
};

}  // namespace boomsim
