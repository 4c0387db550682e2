// sim::compile: from a Scenario as a job wrote it to the Scenario a run simulates (the path's
// plan, poses by the inverse kinematics, default gains, "auto" shapers), with its problems by key.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "sim/number_text.h"
#include "sim/simulate.h"

namespace boomsim::sim {

// A scenario as written: the job's values and the defaults of the others, and what compile is to
// derive left as it is: the IK's booms and elbow (the platform path's l1, l2, elbow), its plan,
// the initial angles of a platform position, the baselines' default gains, an "auto" shaper.
struct Draft {
  // A platform path's waypoints and segment_times as written, one an item of the array; an item
  // the reader refused is NaN (the problem is the reader's) and compile passes over it. Compile
  // keeps the accepted waypoints, and plans a path without problems.
  Scenario scenario;
  // [initial] platform = [x, y]: θ1 and θ2 by the IK, in the path's elbow (or "up").
  std::optional<Eigen::Vector2d> initial_platform;
  bool elbow_given = false;  // reference.elbow read (else the initial pose's elbow)
  bool kp_given = false;     // controller.kp (else the baseline's default gains)
  bool kd_given = false;     // controller.kd
  // controller.torque_map and sensors.joint_angle: else, with joints-only actuation, torques at
  // the pins read by encoders at the pins (the physical pair).
  bool torque_map_given = false;
  bool joint_angle_given = false;
  // reference.shaper_frequency = "auto": the loop's lowest lightly damped mode, and its damping
  // unless shaper_damping is given (the key is there; a default is boom 2's modal damping).
  bool shaper_frequency_auto = false;
  bool shaper_damping_given = false;
  // [initial] deflection = "static": the booms start at their static sag at the initial pose
  // (sim::static_deflection, with the job's torque map), written into the q's.
  bool static_deflection = false;
  // [controller] sample_period and delay as written: compile makes the controller's timing of
  // them (sampled when the period is > 0), and checks that a delay has a sampled controller.
  double sample_period = 0;
  double delay = 0;
};

// One problem, by key: the reader reports it as "SECTION.KEY: MESSAGE; accepted: ACCEPTED" at
// the place of `at` in the section (the key itself when empty: an index or a sub-key walks into
// arrays and tables, as far as the file goes).
struct Problem {
  std::string section;   // "reference"
  std::string key;       // within the section: "waypoints[2]", "payload_steps[0].time"
  std::string message;   // what is wrong
  std::string accepted;  // what is accepted ("" when the message says it)
  std::string at;        // the key whose place it is, when not `key` ("rate_limit" for [1])
};

struct CompileOptions {
  // With [sensors], a sampled run records a row a tick (measured.csv): at most this many.
  std::size_t max_measured_ticks = 2'000'000;
  // False when the reader found problems already: compile still checks everything, but leaves
  // "auto" unresolved (a job with problems never runs).
  bool resolve_auto = true;
};

// What [initial] platform must be, as problems say it (the reader's too).
inline constexpr std::string_view kPlatformAccepted = "a point [x, y] in m within the booms' reach";

// A gust's period spans at least this many sample intervals (a sine seen at 4 points a period is
// drawn and checked; below, only the integrator's steps would see it).
inline constexpr double kMinGustSamples = 4;

// Commands computed and not yet applied (delay / sample_period): each is held until it applies.
inline constexpr double kMaxCommandsInFlight = 1e5;

struct Compiled {
  Scenario scenario;  // what simulate runs; meaningful when there are no problems
  // Problems of one value (a waypoint, a segment time, the initial platform), in the order of the
  // file: a reader puts each among its own where it read that value.
  std::vector<Problem> value_problems;
  // Problems of values together (the combinations, the joint ranges along the path, the
  // shaper), in order: after the scenario's sections.
  std::vector<Problem> scenario_problems;

  bool ok() const { return value_problems.empty() && scenario_problems.empty(); }
};

// In this order: the IK's booms (the plant's) and elbow; a platform path's waypoints and segment
// times checked (reach, singular poses, repeats, the time law's limits) and the path planned; the
// initial angles of [initial] platform; the baselines' default gains at the initial pose; the
// checks of values together; last, where nothing is wrong, an "auto" shaper from the spectrum of
// the loop linearised at the start.
Compiled compile(const Draft& draft, const CompileOptions& options = {});

// What a waypoint must be, as problems say it (the reader's of a waypoint that is not a point
// too): within the booms' reach annulus and away from their singular poses.
std::string waypoint_accepted(double l1, double l2);

}  // namespace boomsim::sim
