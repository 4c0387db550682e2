// The static load cases: per case a plant with the case's load, the pose of the reference with
// the modes' static deflection, and the chassis's statics (sim/chassis.h) under gravity, the wind
// and the manual force.
#include "sim/stability_cases.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "sim/model.h"
#include "sim/number_text.h"

namespace boomsim::sim {
namespace {

std::string number(double v) {
  return number_text(v);
}

// The case's loads apart from gravity at the pose x1 (at rest): the wind, from t = 0 on and
// without gusts, and the manual force at the platform.
struct CaseLoads {
  DisturbanceSettings wind;
  Eigen::Vector2d manual = Eigen::Vector2d::Zero();
};

CaseLoads case_loads(const Scenario& s, const StabilityCase& c) {
  CaseLoads out;
  out.wind = s.disturbance;
  out.wind.wind_speed = c.wind_speed;
  out.wind.wind_start = 0;
  out.wind.gust_amplitude = 0;
  out.wind.payload_steps.clear();
  out.manual = {c.manual_force, 0};
  return out;
}

// The generalized forces of the case's loads at rest at x1.
Vector6 external_forces(const VehicleParameters& p, const CaseLoads& loads, const Vector6& x1) {
  const Vector6 rest = Vector6::Zero();
  Vector6 Q = wind_forces(loads.wind, p, 0, x1, rest);
  Q += platform_jacobian(p, x1).transpose() * loads.manual;
  return Q;
}

// The modes at rest under the loads with the joints held at θ1, θ2: h(x1, 0) = Q on the four
// modal rows, by Newton's method with a central-difference Jacobian (the equations are linear in
// the q's for pinned-pinned modes and nearly so for clamped-free ones: two or three steps).
// `converged` is false where 20 steps do not settle the q's to 1e-12 of the differences' step,
// or where anything is not finite.
Vector6 static_pose(const BoomModel& model, const CaseLoads& loads, double theta1, double theta2,
                    bool& converged) {
  converged = false;
  Vector6 x1 = Vector6::Zero();
  x1[kTheta1] = theta1;
  x1[kTheta2] = theta2;
  const VehicleParameters& p = model.parameters();
  const Vector6 rest = Vector6::Zero();
  auto residual = [&](const Vector6& x) -> Eigen::Vector4d {
    return (model.bias_forces(x, rest) - external_forces(p, loads, x)).tail<4>();
  };
  const double scale = 1e-3 * std::max(p.l1, p.l2);  // the differences' step [m]
  for (int iteration = 0; iteration < 20; ++iteration) {
    const Eigen::Vector4d r = residual(x1);
    Eigen::Matrix4d J;
    for (int k = 0; k < 4; ++k) {
      Vector6 up = x1, down = x1;
      up[kQ11 + k] += scale;
      down[kQ11 + k] -= scale;
      J.col(k) = (residual(up) - residual(down)) / (2 * scale);
    }
    const Eigen::Vector4d dq = J.partialPivLu().solve(-r);
    x1.tail<4>() += dq;
    if (!x1.allFinite()) return x1;
    if (dq.cwiseAbs().maxCoeff() <= 1e-12 * scale) {
      converged = true;
      break;
    }
  }
  return x1;
}

StabilityPoint point_of(const Scenario& s, const BoomModel& model, const StabilityCase& c,
                        double t) {
  const VehicleParameters& p = model.parameters();
  const CaseLoads loads = case_loads(s, c);
  const ReferenceSample ref = evaluate(s.reference, t);
  bool converged = false;
  const Vector6 x1 = static_pose(model, loads, ref.r[kTheta1], ref.r[kTheta2], converged);
  const Vector6 rest = Vector6::Zero();
  WindResultant external = wind_resultant(loads.wind, p, 0, x1, rest);
  StabilityPoint out;
  out.t = t;
  out.pose = x1;
  out.platform = platform_position(p, x1);
  external.force += loads.manual;
  external.moment += out.platform.x() * loads.manual.y() - out.platform.y() * loads.manual.x();
  out.reactions = support_reactions(s.chassis, p.g, s.envelope.ground, p.m1 + p.m2 + p.load,
                                    boom_loads(p, x1, rest, rest, external));
  out.solved = converged && std::isfinite(out.reactions.margin) && out.platform.allFinite();
  return out;
}

VehicleParameters with_load(const Scenario& s, const StabilityCase& c) {
  VehicleParameters p = s.vehicle;
  p.load *= c.load_factor;
  return p;
}

}  // namespace

std::vector<StabilityCase> stability_cases(const Scenario& s) {
  const EnvelopeSettings& e = s.envelope;
  const double load = s.vehicle.load, factor = e.overload_factor;
  std::vector<StabilityCase> out;
  out.push_back({"rated", "the rated load " + number(load) + " kg", 1, 0, 0});
  if (factor != 1) {
    out.push_back({"overload",
                   "the rated load times " + number(factor) + ": " + number(load * factor) + " kg",
                   factor, 0, 0});
  }
  if (e.manual_force == 0 && e.case_wind_speed == 0) return out;
  std::string extra;
  if (e.manual_force != 0) extra += ", a manual force of " + number(e.manual_force) + " N";
  if (e.case_wind_speed != 0) extra += ", wind at " + number(e.case_wind_speed) + " m/s";
  // With the rated load and with the overload: toward the rear pad a load at the platform can
  // steady the vehicle, so the larger load is not always the worse.
  const std::vector<StabilityCase> loads = out;
  for (const StabilityCase& load : loads) {
    for (const double sign : {1.0, -1.0}) {
      const char* toward = sign > 0 ? "front" : "rear";
      out.push_back({load.name + "+" + toward, load.description + extra + ", toward the " + toward,
                     load.load_factor, sign * e.manual_force, sign * e.case_wind_speed});
    }
  }
  return out;
}

std::optional<StabilityRefusal> stability_refusal(const Scenario& s) {
  if (!s.chassis.given()) {
    return StabilityRefusal{"vehicle.chassis",
                            "the stability cases need the chassis on its outriggers",
                            "a [vehicle.chassis] table with mass (> 0, kg), cog = [x, y] and "
                            "supports = [x_rear, x_front] (m, from the boom foot)"};
  }
  const double poses = stability_pose_count(s.solver.duration, s.envelope.stability_step);
  if (poses <= kMaxStabilityPoses) return std::nullopt;
  // The smallest step giving at most kMaxStabilityPoses poses, rounded up so that it is accepted.
  const double least = std::nextafter(s.solver.duration / (kMaxStabilityPoses - 2),
                                      std::numeric_limits<double>::max());
  return StabilityRefusal{
      "envelope.stability_step",
      "got " + number(s.envelope.stability_step) +
          " s: " + std::to_string(static_cast<long long>(poses)) +
          " poses over simulation.duration = " + number(s.solver.duration) + " s",
      "a step of at least " + number(least) + " s (at most " +
          std::to_string(static_cast<long long>(kMaxStabilityPoses)) + " poses)"};
}

double stability_pose_count(double duration, double step) {
  const double n = std::floor(duration / step + 1e-9);
  return n + 1 + (n * step < duration - 1e-9 * step ? 1 : 0);
}

std::vector<double> stability_times(double duration, double step) {
  const auto n = static_cast<std::size_t>(std::floor(duration / step + 1e-9));
  std::vector<double> out;
  for (std::size_t i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) * step;
    out.push_back(std::abs(t - duration) <= 1e-9 * step ? duration : std::min(t, duration));
  }
  if (out.back() < duration) out.push_back(duration);
  return out;
}

StabilityPoint static_point(const Scenario& s, const StabilityCase& c, double t) {
  return point_of(s, BoomModel(with_load(s, c)), c, t);
}

tl::expected<StabilityStudy, std::string> evaluate_stability_cases(const Scenario& s) {
  StabilityStudy out;
  out.step = s.envelope.stability_step;
  out.booms_catch_wind = s.disturbance.boom_area_per_length > 0;
  const std::vector<double> times = stability_times(s.solver.duration, out.step);
  for (const StabilityCase& c : stability_cases(s)) {
    const BoomModel model(with_load(s, c));
    StabilityCaseResult result{c, {}, 0};
    for (const double t : times) {
      result.points.push_back(point_of(s, model, c, t));
      if (!result.points.back().solved) {
        return tl::unexpected("case " + c.name + " at t = " + number(t) +
                              " s: the booms' static sag did not settle (Newton's method on the "
                              "modal equations, 20 steps) or is not finite");
      }
      if (result.points.back().reactions.margin < result.points[result.worst].reactions.margin)
        result.worst = result.points.size() - 1;
    }
    out.cases.push_back(std::move(result));
  }
  for (std::size_t k = 0; k < out.cases.size(); ++k) {
    const auto margin = [&](std::size_t i) {
      return out.cases[i].points[out.cases[i].worst].reactions.margin;
    };
    if (margin(k) < margin(out.worst_case)) out.worst_case = k;
  }
  return out;
}

}  // namespace boomsim::sim
