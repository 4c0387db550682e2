// Warnings: what a valid job says that is probably a mistake (degrees for radians, ms for s, kN·m
// for N·m, a start off the path, a run shorter than its move), each at its key's place as
//   FILE:LINE:COLUMN: KEY: warning: what is suspected; the unit
// They change nothing unless asked: `--strict` (and boomsimd's `strict = true`) makes them errors.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "sim/simulate.h"

namespace boomsim::server {

struct Job;

struct JobWarning {
  std::string file;
  long line = 1;
  long column = 1;
  std::string key;      // "initial.theta1", "actuators.torque_limit[0]"
  std::string message;  // what is suspected, and the unit

  // "FILE:LINE:COL: KEY: warning: MESSAGE", control characters escaped.
  std::string text() const;
  bool operator==(const JobWarning&) const = default;
};

// An angle that is probably in degrees: beyond ±2π [rad].
inline constexpr double kMaxLikelyAngle = 2 * std::numbers::pi;
// A controller period or delay that is probably in ms: this many seconds or more.
inline constexpr double kMinLikelyMilliseconds = 0.05;
// How far [m] the initial platform may be from a path's first waypoint.
inline constexpr double kMaxStartOffPath = 0.01;

// The generalized gravity forces on θ1 and θ2 at the pose x1 (the model's h at rest): what the
// joints' torques U1, U2 must give to hold the booms there [N m].
Eigen::Vector2d holding_torques(const sim::VehicleParameters& vehicle, const sim::Vector6& x1);

// The end of the reference's move (a quintic's end_time, a path's last segment, with a shaper's
// delay), or 0 for the ramps, which never end.
double move_end(const sim::Reference& reference);

// The warnings of `job`, parsed from `text` (a valid job: parse_job accepted it) named
// `source_name`, in the order of the file's keys.
std::vector<JobWarning> job_warnings(std::string_view text, std::string_view source_name,
                                     const Job& job);

// The warnings, one line each.
std::string warnings_text(const std::vector<JobWarning>& warnings);

}  // namespace boomsim::server
