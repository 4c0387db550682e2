// The derived columns of trajectory.csv, from the model's values at each sample.
#include "server/outputs/trajectory_csv_derived.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "sim/path.h"

namespace boomsim::server {
namespace {

using sim::Sample;

// The path's projection of a sample's platform, where the reference is at the sample's time.
sim::PathProjection projection(const sim::PlatformPath& path, const Sample& s, double& arc) {
  arc = sim::reference_arc(path.plan, s.t);
  return sim::project_on_path(path, s.platform, arc);
}

}  // namespace

CsvColumn derived_column(DerivedColumn which, const sim::Scenario& scenario) {
  const std::string name = to_string(which);
  switch (which) {
    case DerivedColumn::cross_track:
    case DerivedColumn::along_track: {
      const sim::PlatformPath* given = scenario.reference.path();
      if (!given) {
        return {name, "m", [](const Sample&) { return std::numeric_limits<double>::quiet_NaN(); },
                nullptr, "not measured: the reference is not a platform path"};
      }
      auto path = std::make_shared<const sim::PlatformPath>(*given);
      if (which == DerivedColumn::cross_track) {
        return {name, "m",
                [path](const Sample& s) {
                  double arc = 0;
                  return projection(*path, s, arc).distance;
                },
                nullptr,
                "the platform's distance from its path (the reference's segment or a neighbour)"};
      }
      return {name, "m",
              [path](const Sample& s) {
                double arc = 0;
                const sim::PathProjection p = projection(*path, s, arc);
                return p.arc - arc;
              },
              nullptr,
              "along-track error: the arc length of the platform's closest point on the path "
              "less the reference's (positive: ahead)"};
    }
    case DerivedColumn::platform_speed:
      return {name, "m/s", [](const Sample& s) { return s.platform_velocity.norm(); }, nullptr,
              "the platform's true speed |J(x1) x1'|, from the model's rates"};
    case DerivedColumn::platform_accel:
      return {name, "m/s^2", [](const Sample& s) { return s.platform_acceleration.norm(); },
              nullptr,
              "the platform's true acceleration |J x1'' + J' x1'|, from the model's "
              "accelerations"};
    case DerivedColumn::platform_vx:
    case DerivedColumn::platform_vy: {
      const int i = which == DerivedColumn::platform_vy;
      return {name, "m/s", [i](const Sample& s) { return s.platform_velocity[i]; }, nullptr,
              std::string("the platform's true velocity, ") + (i ? "y" : "x")};
    }
    case DerivedColumn::platform_ax:
    case DerivedColumn::platform_ay: {
      const int i = which == DerivedColumn::platform_ay;
      return {name, "m/s^2", [i](const Sample& s) { return s.platform_acceleration[i]; }, nullptr,
              std::string("the platform's true acceleration, ") + (i ? "y" : "x")};
    }
    case DerivedColumn::platform_error:
      return {name, "m", [](const Sample& s) { return (s.platform - s.platform_ref).norm(); },
              nullptr, "the platform's distance from its reference position |(e_x, e_y)|"};
    case DerivedColumn::joint2:
      return {name, "rad", [](const Sample& s) { return s.x1[1] - s.x1[0]; }, nullptr,
              "joint 2's relative angle theta2 - theta1"};
    case DerivedColumn::sway_x:
    case DerivedColumn::sway_y: {
      const int i = which == DerivedColumn::sway_y;
      return {name, "m", [i](const Sample& s) { return s.sway[i]; }, nullptr,
              std::string("the platform's displacement from the rigid kinematics of theta1, "
                          "theta2, ") +
                  (i ? "y" : "x") + " (zero with pinned-pinned modes)"};
    }
  }
  return {name, "", nullptr, nullptr, ""};  // unreachable: every enumerator is handled
}

std::vector<CsvColumn> trajectory_csv_columns(const sim::Scenario& scenario,
                                              const std::vector<DerivedColumn>& derived) {
  std::vector<CsvColumn> columns = trajectory_columns(csv_extras(scenario));
  for (DerivedColumn d : derived) {
    const std::string name = to_string(d);
    const bool held = std::any_of(columns.begin(), columns.end(),
                                  [&](const CsvColumn& c) { return c.name == name; });
    if (!held) columns.push_back(derived_column(d, scenario));
  }
  return columns;
}

}  // namespace boomsim::server
