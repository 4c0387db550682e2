// Work-platform paths: straight segments between waypoints in the boom plane with a time law per
// segment (quintic or trapezoid), turned into joint references by the closed-form inverse
// kinematics of the rigid booms, with θ̇ and θ̈ from the analytic Jacobian and its derivative.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "sim/enum_names.h"

namespace boomsim::sim {

using boomsim::to_string;

enum class PathProfile { quintic, trapezoid };
// The knuckle above (θ1 > θ2, sin(θ1 − θ2) > 0) or below the line from the boom foot to the
// platform.
enum class Elbow { up, down };

// The smallest |sin(θ1 − θ2)| a path may reach: booms aligned or folded make the Jacobian
// singular (joint rates without bound for a finite platform speed).
inline constexpr double kMinElbowSine = 0.1;

// Optional joint limits [lo, hi] of θ1, θ2 and of joint 2's relative angle θ2 − θ1 [rad], checked
// along a platform path (θ1, θ2) and during the run (all three; sim/envelope.h).
struct JointRanges {
  std::optional<std::array<double, 2>> theta1, theta2, joint2;
  bool operator==(const JointRanges&) const = default;
};

struct JointPose {
  Eigen::Vector2d theta = Eigen::Vector2d::Zero();
  Eigen::Vector2d rate = Eigen::Vector2d::Zero();
  Eigen::Vector2d acceleration = Eigen::Vector2d::Zero();
};

// θ for a platform position p (nullopt outside the reach annulus |l1 − l2| ≤ |p| ≤ l1 + l2).
std::optional<Eigen::Vector2d> inverse_kinematics(double l1, double l2, Elbow elbow,
                                                  const Eigen::Vector2d& p);
// θ, θ̇, θ̈ for the platform's p, ṗ, p̈: θ̇ = J⁻¹ ṗ, θ̈ = J⁻¹ (p̈ − J̇ θ̇).
std::optional<JointPose> inverse_kinematics(double l1, double l2, Elbow elbow,
                                            const Eigen::Vector2d& p, const Eigen::Vector2d& v,
                                            const Eigen::Vector2d& a);
// |sin(θ1 − θ2)| at a platform distance d from the boom foot (either elbow).
double elbow_sine(double l1, double l2, double d);
// The elbow of a joint configuration.
Elbow elbow_of(double theta1, double theta2);

// The rest-to-rest quintic over `length` in `duration`: s = L (10τ³ − 15τ⁴ + 6τ⁵), τ = t / T
// clamped to [0, 1], and its first two derivatives (the joint moves' law and the paths').
void quintic_profile(double length, double duration, double t, double& s, double& v, double& a);

// One segment's time law over its length: distance, speed and acceleration along it.
struct SegmentLaw {
  PathProfile profile = PathProfile::quintic;
  double length = 0, duration = 0;
  double cruise = 0;  // trapezoid: the cruising speed
  double accel = 0;   // trapezoid: the acceleration of its ramps

  // s, ṡ, s̈ at τ ∈ [0, duration].
  void at(double tau, double& s, double& v, double& a) const;
  double peak_speed() const;
  double peak_accel() const;
  // Times in (0, duration) where s̈ jumps (the trapezoid's corners).
  std::vector<double> corners() const;
  bool operator==(const SegmentLaw&) const = default;
};

// The fastest law within the limits; or, with a given duration, the law taking it, or nullopt
// when that duration is too short for max_accel (a trapezoid) — its peaks are then checked.
SegmentLaw fastest_law(PathProfile profile, double length, double max_speed, double max_accel);
std::optional<SegmentLaw> law_for_duration(PathProfile profile, double length, double duration,
                                           double max_accel);

// The path's segments with their start times (a plan, computed once).
struct PathPlan {
  struct Segment {
    Eigen::Vector2d from, to;
    double start = 0;
    SegmentLaw law;
    bool operator==(const Segment&) const = default;
  };
  std::vector<Segment> segments;
  double end = 0;  // when the last segment ends
  bool operator==(const PathPlan&) const = default;
};
struct PlatformPath {
  std::vector<Eigen::Vector2d> waypoints;
  PathProfile profile = PathProfile::quintic;
  double max_speed = 0.4;             // m/s (EN 280's for raising and lowering the platform)
  double max_accel = 0.5;             // m/s²
  std::vector<double> segment_times;  // empty: each segment as fast as the limits allow
  double dwell = 0;                   // s, at each waypoint after the first and before the last
  double start_time = 0;
  Elbow elbow = Elbow::up;
  double l1 = 7.5, l2 = 8.5;  // the rigid booms of the IK (the vehicle's)
  PathPlan plan;              // from the above, by plan_path (the job parser fills it)

  bool operator==(const PlatformPath&) const = default;
};

PathPlan plan_path(const PlatformPath& path);

// The platform's reference position, velocity and acceleration at t.
void platform_reference(const PlatformPath& path, double t, Eigen::Vector2d& p, Eigen::Vector2d& v,
                        Eigen::Vector2d& a);
// The times where the reference is not smooth: segment starts and ends, trapezoid corners.
std::vector<double> path_breakpoints(const PathPlan& plan);

// The distance from p to the path and the arc length of the closest point, on the segment the
// reference is on (at arc `reference_arc`) or its neighbours: a path that comes back on itself
// (closed, or retracing a segment) is followed where the reference is, not at whichever of its
// passes happens to be nearest.
struct PathProjection {
  double distance = 0, arc = 0;
};
PathProjection project_on_path(const PlatformPath& path, const Eigen::Vector2d& p,
                               double reference_arc);
// The arc length travelled by the reference at t.
double reference_arc(const PathPlan& plan, double t);

}  // namespace boomsim::sim

namespace boomsim {

template <>
struct EnumNames<sim::PathProfile> {
  static constexpr std::array<std::pair<sim::PathProfile, const char*>, 2> names = {{
      {sim::PathProfile::quintic, "quintic"},
      {sim::PathProfile::trapezoid, "trapezoid"},
  }};
};

template <>
struct EnumNames<sim::Elbow> {
  static constexpr std::array<std::pair<sim::Elbow, const char*>, 2> names = {{
      {sim::Elbow::up, "up"},
      {sim::Elbow::down, "down"},
  }};
};

}  // namespace boomsim
