// Parameter checks and modal properties of the two pinned-pinned assumed-mode beams.
#include "sim/parameters.h"

#include <cmath>

namespace boomsim::sim {

std::string check_parameters(const VehicleParameters& p) {
  const std::pair<const char*, double> positive[] = {{"l1", p.l1}, {"l2", p.l2},   {"m1", p.m1},
                                                     {"m2", p.m2}, {"EI1", p.EI1}, {"EI2", p.EI2}};
  for (const auto& [name, value] : positive) {
    if (!std::isfinite(value) || value <= 0) return std::string(name) + " must be finite and > 0";
  }
  if (!std::isfinite(p.load) || p.load < 0) return "load must be finite and >= 0";
  if (!std::isfinite(p.g) || p.g < 0) return "g must be finite and >= 0";
  for (double zeta : p.damping) {
    if (!std::isfinite(zeta) || zeta < 0) return "damping must be finite and >= 0";
  }
  if (p.modes == ModeFamily::clamped_free && p.model != ModelVariant::full) {
    return std::string("modes = \"clamped-free\" needs model = \"full\", not \"") +
           to_string(p.model) +
           "\": the paper's and the consistent model's printed matrices belong to the "
           "pinned-pinned sine modes";
  }
  return {};
}

Eigen::Vector4d modal_stiffness(const VehicleParameters& p) {
  const double pi4 = std::pow(std::numbers::pi, 4);
  const double k1 = p.EI1 * pi4 / (2 * p.l1 * p.l1 * p.l1);
  const double k2 = p.EI2 * pi4 / (2 * p.l2 * p.l2 * p.l2);
  return {k1, 16 * k1, k2, 16 * k2};
}

Eigen::Vector4d modal_mass(const VehicleParameters& p) {
  return {p.m1 / 2, p.m1 / 2, p.m2 / 2, p.m2 / 2};
}

Eigen::Vector4d modal_frequencies(const VehicleParameters& p) {
  return (modal_stiffness(p).array() / modal_mass(p).array()).sqrt();
}

}  // namespace boomsim::sim
