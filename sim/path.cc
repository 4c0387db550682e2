// Platform paths: the plan (segment start times and laws), the platform's reference along it,
// and the closed-form inverse kinematics of the rigid two-boom arm.
#include "sim/path.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace boomsim::sim {
namespace {

// The quintic's peaks per unit length: ṡ ≤ 15/8 L/T, |s̈| ≤ 10/√3 L/T².
constexpr double kQuinticSpeed = 15.0 / 8.0;
const double kQuinticAccel = 10.0 / std::sqrt(3.0);

double cosine_of_elbow(double l1, double l2, double d) {
  return (d * d - l1 * l1 - l2 * l2) / (2 * l1 * l2);
}

}  // namespace

std::optional<Eigen::Vector2d> inverse_kinematics(double l1, double l2, Elbow elbow,
                                                  const Eigen::Vector2d& p) {
  double c = cosine_of_elbow(l1, l2, p.norm());
  if (std::abs(c) > 1 + 1e-12) return std::nullopt;
  c = std::clamp(c, -1.0, 1.0);
  const double delta = (elbow == Elbow::up ? 1.0 : -1.0) * std::acos(c);  // θ1 − θ2
  const double beta = std::atan2(l2 * std::sin(delta), l1 + l2 * std::cos(delta));
  const double theta1 = std::atan2(p.y(), p.x()) + beta;
  return Eigen::Vector2d(theta1, theta1 - delta);
}

std::optional<JointPose> inverse_kinematics(double l1, double l2, Elbow elbow,
                                            const Eigen::Vector2d& p, const Eigen::Vector2d& v,
                                            const Eigen::Vector2d& a) {
  const auto theta = inverse_kinematics(l1, l2, elbow, p);
  if (!theta) return std::nullopt;
  const double s1 = std::sin((*theta)[0]), c1 = std::cos((*theta)[0]);
  const double s2 = std::sin((*theta)[1]), c2 = std::cos((*theta)[1]);
  Eigen::Matrix2d J;
  J << -l1 * s1, -l2 * s2, l1 * c1, l2 * c2;
  JointPose out;
  out.theta = *theta;
  out.rate = J.partialPivLu().solve(v);
  const double w1 = out.rate[0] * out.rate[0], w2 = out.rate[1] * out.rate[1];
  const Eigen::Vector2d jdot_rate(-l1 * c1 * w1 - l2 * c2 * w2, -l1 * s1 * w1 - l2 * s2 * w2);
  out.acceleration = J.partialPivLu().solve(a - jdot_rate);
  return out;
}

double elbow_sine(double l1, double l2, double d) {
  const double c = cosine_of_elbow(l1, l2, d);
  return std::abs(c) >= 1 ? 0.0 : std::sqrt(1 - c * c);
}

Elbow elbow_of(double theta1, double theta2) {
  return std::sin(theta1 - theta2) >= 0 ? Elbow::up : Elbow::down;
}

void quintic_profile(double length, double duration, double t, double& s, double& v, double& a) {
  const double x = std::clamp(t, 0.0, duration) / duration, x2 = x * x, x3 = x2 * x;
  s = length * (10 * x3 - 15 * x3 * x + 6 * x3 * x2);
  v = length * (30 * x2 - 60 * x3 + 30 * x3 * x) / duration;
  a = length * (60 * x - 180 * x2 + 120 * x3) / (duration * duration);
}

void SegmentLaw::at(double tau, double& s, double& v, double& a) const {
  tau = std::clamp(tau, 0.0, duration);
  if (duration <= 0) {
    s = length, v = a = 0;
    return;
  }
  if (profile == PathProfile::quintic) {
    quintic_profile(length, duration, tau, s, v, a);
    return;
  }
  const double ramp = cruise / accel;
  if (tau < ramp) {
    s = 0.5 * accel * tau * tau, v = accel * tau, a = accel;
  } else if (tau <= duration - ramp) {
    s = 0.5 * accel * ramp * ramp + cruise * (tau - ramp), v = cruise, a = 0;
  } else {
    const double left = duration - tau;
    s = length - 0.5 * accel * left * left, v = accel * left, a = -accel;
  }
}

double SegmentLaw::peak_speed() const {
  if (duration <= 0) return 0;
  return profile == PathProfile::quintic ? kQuinticSpeed * length / duration : cruise;
}

double SegmentLaw::peak_accel() const {
  if (duration <= 0) return 0;
  return profile == PathProfile::quintic ? kQuinticAccel * length / (duration * duration) : accel;
}

std::vector<double> SegmentLaw::corners() const {
  if (profile != PathProfile::trapezoid || duration <= 0) return {};
  const double ramp = cruise / accel;
  if (duration - 2 * ramp <= 1e-12 * duration) return {0.5 * duration};
  return {ramp, duration - ramp};
}

SegmentLaw fastest_law(PathProfile profile, double length, double max_speed, double max_accel) {
  SegmentLaw law;
  law.profile = profile;
  law.length = length;
  if (profile == PathProfile::quintic) {
    law.duration =
        std::max(kQuinticSpeed * length / max_speed, std::sqrt(kQuinticAccel * length / max_accel));
    return law;
  }
  law.accel = max_accel;
  if (length >= max_speed * max_speed / max_accel) {
    law.cruise = max_speed;
    law.duration = length / max_speed + max_speed / max_accel;
  } else {
    law.cruise = std::sqrt(length * max_accel);
    law.duration = 2 * std::sqrt(length / max_accel);
  }
  return law;
}

std::optional<SegmentLaw> law_for_duration(PathProfile profile, double length, double duration,
                                           double max_accel) {
  SegmentLaw law;
  law.profile = profile;
  law.length = length;
  law.duration = duration;
  if (profile == PathProfile::quintic) return law;
  const double disc = max_accel * max_accel * duration * duration - 4 * max_accel * length;
  if (disc < 0) return std::nullopt;  // even a triangle at max_accel is too slow
  law.accel = max_accel;
  law.cruise = (max_accel * duration - std::sqrt(disc)) / 2;
  return law;
}

PathPlan plan_path(const PlatformPath& path) {
  PathPlan plan;
  double t = path.start_time;
  for (std::size_t i = 0; i + 1 < path.waypoints.size(); ++i) {
    PathPlan::Segment seg;
    seg.from = path.waypoints[i];
    seg.to = path.waypoints[i + 1];
    seg.start = t;
    const double length = (seg.to - seg.from).norm();
    if (i < path.segment_times.size()) {
      seg.law = law_for_duration(path.profile, length, path.segment_times[i], path.max_accel)
                    .value_or(fastest_law(path.profile, length, path.max_speed, path.max_accel));
    } else {
      seg.law = fastest_law(path.profile, length, path.max_speed, path.max_accel);
    }
    t += seg.law.duration;
    plan.end = t;
    if (i + 2 < path.waypoints.size()) t += path.dwell;
    plan.segments.push_back(seg);
  }
  if (plan.segments.empty()) plan.end = path.start_time;
  return plan;
}

void platform_reference(const PlatformPath& path, double t, Eigen::Vector2d& p, Eigen::Vector2d& v,
                        Eigen::Vector2d& a) {
  v.setZero();
  a.setZero();
  p = path.waypoints.empty() ? Eigen::Vector2d::Zero() : path.waypoints.front();
  for (const PathPlan::Segment& seg : path.plan.segments) {
    if (t < seg.start) return;  // before it (or dwelling before it): at its start
    if (t <= seg.start + seg.law.duration) {
      const Eigen::Vector2d dir = seg.law.length > 0
                                      ? Eigen::Vector2d((seg.to - seg.from) / seg.law.length)
                                      : Eigen::Vector2d::Zero();
      double s = 0, sv = 0, sa = 0;
      seg.law.at(t - seg.start, s, sv, sa);
      p = seg.from + s * dir;
      v = sv * dir;
      a = sa * dir;
      return;
    }
    p = seg.to;
  }
}

std::vector<double> path_breakpoints(const PathPlan& plan) {
  std::vector<double> out;
  for (const PathPlan::Segment& seg : plan.segments) {
    out.push_back(seg.start);
    for (double c : seg.law.corners()) out.push_back(seg.start + c);
    out.push_back(seg.start + seg.law.duration);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

PathProjection project_on_path(const PlatformPath& path, const Eigen::Vector2d& p,
                               double reference_arc) {
  // The reference's segment: the last that starts at or before its arc.
  const std::size_t segments = path.waypoints.size() > 1 ? path.waypoints.size() - 1 : 0;
  std::size_t on = 0;
  double start = 0;
  for (std::size_t i = 0; i + 1 < segments; ++i) {
    start += (path.waypoints[i + 1] - path.waypoints[i]).norm();
    if (start <= reference_arc) on = i + 1;
  }
  PathProjection best{INFINITY, 0};
  double before = 0;
  for (std::size_t i = 0; i < segments; ++i) {
    const Eigen::Vector2d a = path.waypoints[i], b = path.waypoints[i + 1];
    const double length = (b - a).norm();
    const bool near = i + 1 >= on && i <= on + 1;  // the reference's segment or a neighbour
    const double u =
        length > 0 ? std::clamp((p - a).dot(b - a) / (length * length), 0.0, 1.0) : 0.0;
    const double distance = (a + u * (b - a) - p).norm();
    if (near && distance < best.distance) best = {distance, before + u * length};
    before += length;
  }
  if (path.waypoints.size() == 1) best = {(p - path.waypoints.front()).norm(), 0};
  return best;
}

double reference_arc(const PathPlan& plan, double t) {
  double arc = 0;
  for (const PathPlan::Segment& seg : plan.segments) {
    if (t < seg.start) break;
    double s = 0, v = 0, a = 0;
    seg.law.at(t - seg.start, s, v, a);
    arc += s;
    if (t <= seg.start + seg.law.duration) break;
  }
  return arc;
}

}  // namespace boomsim::sim
