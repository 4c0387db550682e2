// Error series per tracked coordinate and for the platform; settling (2 % of peak), overshoot,
// RMS and maxima over the run and after settling; peaks of deflection and force; energy drift;
// the Lyapunov decay bound V2(t) ≤ V2(0) e^{−2 min(c1,c2) t}.
#include "server/outputs/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "server/base/number_format.h"
#include "server/outputs/envelope.h"
#include "server/outputs/hydraulic_metrics.h"
#include "sim/disturbance.h"
#include "sim/model.h"
#include "sim/path.h"
#include "sim/reference.h"

namespace boomsim::server {
namespace {

using nlohmann::json;
using sim::Sample;

struct ErrorSeries {
  std::string name;
  std::function<double(const Sample&)> error;
  bool signed_error = true;  // false for a distance, which cannot overshoot
};

std::vector<ErrorSeries> error_series() {
  std::vector<ErrorSeries> out;
  for (int i = 0; i < 6; ++i) {
    out.push_back({sim::kCoordinateNames[i], [i](const Sample& s) { return s.x1[i] - s.r[i]; }});
  }
  out.push_back({"x", [](const Sample& s) { return s.platform.x() - s.platform_ref.x(); }});
  out.push_back({"y", [](const Sample& s) { return s.platform.y() - s.platform_ref.y(); }});
  out.push_back(
      {"platform", [](const Sample& s) { return (s.platform - s.platform_ref).norm(); }, false});
  return out;
}

// The last crossing of the band from outside, interpolated between samples; 0 if never outside.
// Nothing when that crossing leaves less than kSettledFraction of the run in the band after it.
std::optional<double> settling_time(const std::vector<double>& t, const std::vector<double>& e,
                                    double band) {
  const double end = t.back(), start = t.front();
  for (std::size_t k = e.size(); k-- > 0;) {
    if (std::abs(e[k]) > band) {
      if (k + 1 >= e.size()) return std::nullopt;
      const double a = std::abs(e[k]), b = std::abs(e[k + 1]);
      const double settle = t[k] + (a - band) / (a - b) * (t[k + 1] - t[k]);
      if (end - settle < kSettledFraction * (end - start)) return std::nullopt;
      return settle;
    }
  }
  return 0.0;
}

constexpr const char* kNotSettled =
    "not settled within the run: the error left the settling band less than 10 % of the run "
    "before its end";

json tracking(const sim::Trajectory& traj, double noise_floor) {
  json out = {{"settling_time", json::object()},
              {"overshoot_percent", json::object()},
              {"rms", json::object()},
              {"max_abs", json::object()},
              {"rms_after_settle", json::object()},
              {"max_abs_after_settle", json::object()},
              {"final", json::object()},
              {"initial", json::object()},
              {"why_null", json::object()}};
  std::vector<double> t;
  for (const Sample& s : traj.samples) t.push_back(s.t);
  for (const ErrorSeries& series : error_series()) {
    std::vector<double> e;
    double peak = 0, sum2 = 0;
    for (const Sample& s : traj.samples) {
      e.push_back(series.error(s));
      peak = std::max(peak, std::abs(e.back()));
      sum2 += e.back() * e.back();
    }
    const std::optional<double> settled =
        settling_time(t, e, std::max(kSettlingBand * peak, noise_floor));
    const double settle = settled.value_or(t.back());
    double after_sum2 = 0, after_max = 0;
    std::size_t after_n = 0;
    for (std::size_t k = 0; k < e.size() && settled; ++k) {
      if (t[k] < settle) continue;
      after_sum2 += e[k] * e[k];
      after_max = std::max(after_max, std::abs(e[k]));
      ++after_n;
    }
    const std::string& n = series.name;
    out["settling_time"][n] = settled ? json(*settled) : json(nullptr);
    out["rms"][n] = std::sqrt(sum2 / e.size());
    out["max_abs"][n] = peak;
    out["rms_after_settle"][n] =
        settled ? json(after_n ? std::sqrt(after_sum2 / after_n) : 0.0) : json(nullptr);
    out["max_abs_after_settle"][n] = settled ? json(after_max) : json(nullptr);
    if (!settled) {
      out["why_null"]["settling_time." + n] = kNotSettled;
      out["why_null"]["rms_after_settle." + n] = kNotSettled;
      out["why_null"]["max_abs_after_settle." + n] = kNotSettled;
    }
    out["final"][n] = e.back();
    out["initial"][n] = e.front();
    // Overshoot: how far past zero the error swings, relative to a step-like initial error.
    if (series.signed_error && std::abs(e.front()) > 0.5 * peak && peak > 0) {
      double past = 0;
      for (double v : e) past = std::max(past, -std::copysign(1.0, e.front()) * v);
      out["overshoot_percent"][n] = 100 * past / std::abs(e.front());
    } else {
      out["overshoot_percent"][n] = nullptr;
    }
  }
  return out;
}

json peaks(const sim::Trajectory& traj) {
  json out;
  // After a payload step the modal coordinates are those of the load in force (clamped-free
  // modes depend on it): each sample is read in its own load's modes.
  sim::VehicleParameters p = traj.vehicle;
  for (int boom : {1, 2}) {
    double best = -1, at_s = 0, at_t = 0;
    for (const Sample& s : traj.samples) {
      if (!traj.payload_changes.empty()) p.load = s.load;
      const sim::DeflectionPeak peak = sim::peak_boom_deflection(p, boom, s.x1);
      if (peak.value > best) best = peak.value, at_s = peak.at_s, at_t = s.t;
    }
    out["peak_deflection"][boom == 1 ? "boom1" : "boom2"] = {
        {"value", best}, {"at_s", at_s}, {"at_t", at_t}};
  }
  for (int i = 0; i < 6; ++i) {
    double best = 0, at_t = 0;
    for (const Sample& s : traj.samples) {
      if (std::abs(s.Q[i]) > best) best = std::abs(s.Q[i]), at_t = s.t;
    }
    const std::string name = std::string(1, 'Q') + std::to_string(i + 1);
    out["peak_abs_Q"][name] = best;
    out["peak_abs_Q_at_t"][name] = at_t;
    if (i < 2) out["peak_joint_torque"][name] = best;
  }
  return out;
}

// A percentage to three significant digits, for sentences.
std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g %%", 100 * fraction);
  return text;
}

// The first sample where a drive limit binds, and the fraction of samples where it does.
struct LimitUse {
  std::optional<double> first;
  double fraction = 0;
};
LimitUse limit_use(const sim::Trajectory& traj, std::uint8_t mask) {
  LimitUse u;
  std::size_t n = 0;
  for (const Sample& s : traj.samples) {
    if (!(s.limits & mask)) continue;
    if (!u.first) u.first = s.t;
    ++n;
  }
  u.fraction = traj.samples.empty() ? 0 : static_cast<double>(n) / traj.samples.size();
  return u;
}

// Per joint: how often the drive's limits bound, and the peaks of command and delivery.
json actuator_metrics(const Job& job, const sim::Trajectory& traj) {
  const sim::ActuatorSettings& a = job.scenario.actuators;
  json out = {{"applies", a.any()}};
  if (!a.any()) {
    out["why"] = "no [actuators] in the job: the plant receives the law's torques";
    return out;
  }
  for (int j = 0; j < 2; ++j) {
    const LimitUse sat = limit_use(traj, sim::kSaturated[j]);
    const LimitUse rate = limit_use(traj, sim::kRateLimited[j]);
    double commanded = 0, applied = 0;
    for (const Sample& s : traj.samples) {
      commanded = std::max(commanded, std::abs(s.Q_cmd[j]));
      applied = std::max(applied, std::abs(s.Q[j]));
    }
    const std::string name = "Q" + std::to_string(j + 1);
    out[name] = {{"torque_limit", a.torque_limit[j] > 0 ? json(a.torque_limit[j]) : json(nullptr)},
                 {"rate_limit", a.rate_limit[j] > 0 ? json(a.rate_limit[j]) : json(nullptr)},
                 {"bandwidth", a.bandwidth[j] > 0 ? json(a.bandwidth[j]) : json(nullptr)},
                 {"saturated_fraction", sat.fraction},
                 {"first_saturated_at", sat.first ? json(*sat.first) : json(nullptr)},
                 {"rate_limited_fraction", rate.fraction},
                 {"first_rate_limited_at", rate.first ? json(*rate.first) : json(nullptr)},
                 {"peak_commanded", commanded},
                 {"peak_applied", applied},
                 {"peak_applied_any_evaluation", traj.stats.peak_applied[j]}};
  }
  return out;
}

// The platform's response to each disturbance: its tracking error measured from what it was at
// the event, peak and final in the window up to the next event, and the time after which it
// stays within the settling band of its final value.
json disturbance_metrics(const Job& job, const sim::Trajectory& traj, double noise_floor) {
  const sim::DisturbanceSettings& d = job.scenario.disturbance;
  json out = json::object();
  std::vector<std::pair<std::string, double>> events;
  if (d.windy()) events.push_back({"wind", d.wind_start});
  for (std::size_t i = 0; i < d.payload_steps.size(); ++i)
    events.push_back({"payload_step_" + std::to_string(i + 1), d.payload_steps[i].time});
  std::sort(events.begin(), events.end(),
            [](const auto& a, const auto& b) { return a.second < b.second; });
  const double end_of_run = traj.samples.back().t;
  for (std::size_t e = 0; e < events.size(); ++e) {
    const double from = events[e].second;
    const double to = e + 1 < events.size() ? events[e + 1].second : end_of_run;
    std::vector<double> t, excursion;
    Eigen::Vector2d at_event = Eigen::Vector2d::Zero();
    bool started = false;
    for (const Sample& s : traj.samples) {
      if (s.t < from || s.t > to) continue;
      const Eigen::Vector2d error = s.platform - s.platform_ref;
      if (!started) at_event = error, started = true;
      t.push_back(s.t);
      excursion.push_back((error - at_event).norm());
    }
    json item = {{"t", from}, {"window_end", to}};
    if (t.size() < 2) {
      item["peak_excursion"] = nullptr;
      item["recovery_time"] = nullptr;
      item["why"] = "fewer than two samples between this event and the next";
      out[events[e].first] = item;
      continue;
    }
    std::size_t peak_at = 0;
    for (std::size_t k = 0; k < excursion.size(); ++k)
      if (excursion[k] > excursion[peak_at]) peak_at = k;
    const double final_value = excursion.back();
    std::vector<double> from_final;
    for (double x : excursion) from_final.push_back(x - final_value);
    const double peak = excursion[peak_at];
    const std::optional<double> settled =
        settling_time(t, from_final, std::max(kSettlingBand * peak, noise_floor));
    item["peak_excursion"] = peak;
    item["peak_at_t"] = t[peak_at];
    item["final_offset"] = final_value;
    item["recovery_time"] = settled ? json(*settled - from) : json(nullptr);
    if (!settled) {
      item["why"] =
          "not recovered before the window's end: the excursion left the band around its final "
          "value less than 10 % of the window before its end";
    }
    out[events[e].first] = item;
  }
  return out;
}

// A platform path: the platform's distance from the path (cross-track) and its lag along it
// (along-track: the arc of its closest point less the reference's), its peak speed and
// acceleration (the true ones at the samples, from the model's rates and accelerations) against
// the path's limits, and where it was at each waypoint's scheduled time.
json platform_path_metrics(const Job& job, const sim::PlatformPath& path,
                           const sim::Trajectory& traj) {
  double cross_max = 0, cross_sum2 = 0, along_max = 0, along_sum2 = 0, speed_max = 0, accel_max = 0,
         cross_after = 0, along_after = 0;
  bool after_seen = false;  // a sample at or after the path's first second
  for (const Sample& s : traj.samples) {
    const double reference = sim::reference_arc(path.plan, s.t);
    const sim::PathProjection proj = sim::project_on_path(path, s.platform, reference);
    const double along = proj.arc - reference;
    cross_max = std::max(cross_max, proj.distance);
    if (s.t >= path.start_time + 1.0) {
      after_seen = true;
      cross_after = std::max(cross_after, proj.distance);
      along_after = std::max(along_after, std::abs(along));
    }
    cross_sum2 += proj.distance * proj.distance;
    along_max = std::max(along_max, std::abs(along));
    along_sum2 += along * along;
    speed_max = std::max(speed_max, s.platform_velocity.norm());
    accel_max = std::max(accel_max, s.platform_acceleration.norm());
  }
  const double n = static_cast<double>(traj.samples.size());
  json waypoints = json::array();
  for (std::size_t i = 0; i < path.plan.segments.size(); ++i) {
    const auto& seg = path.plan.segments[i];
    const double due = seg.start + seg.law.duration;
    json item = {{"index", i + 1}, {"due_at", due}};
    // The sample at or after the time it is due (none if the run ends first).
    const auto at = std::lower_bound(traj.samples.begin(), traj.samples.end(), due,
                                     [](const Sample& s, double t) { return s.t < t; });
    if (at == traj.samples.end()) {
      item["distance"] = nullptr;
      item["why"] = "the run ends before the platform is due there";
    } else {
      item["distance"] = (at->platform - seg.to).norm();
      item["sampled_at"] = at->t;
    }
    waypoints.push_back(item);
  }
  // After the first second: null where the run ends within it (nothing measured there).
  const json after_cross = after_seen ? json(cross_after) : json(nullptr);
  const json after_along = after_seen ? json(along_after) : json(nullptr);
  return {{"cross_track",
           {{"max_abs", cross_max},
            {"rms", std::sqrt(cross_sum2 / n)},
            {"max_abs_after_first_second", after_cross}}},
          {"along_track",
           {{"max_abs", along_max},
            {"rms", std::sqrt(along_sum2 / n)},
            {"max_abs_after_first_second", after_along}}},
          {"peak_speed", speed_max},
          {"max_speed", path.max_speed},
          {"peak_accel", accel_max},
          {"max_accel", path.max_accel},
          {"accel_method",
           "the model's accelerations at the samples: J(x1) x1'' + J' x1' (exact to the solver's "
           "tolerance; between samples not seen)"},
          {"end_of_path", path.plan.end},
          {"waypoints", waypoints}};
}

// Where the repository explains each check (docs/MODEL.md, by section).
constexpr const char* kEnergyDoc =
    "docs/MODEL.md#what-the-print-gets-wrong-and-the-checks-that-show-it";
constexpr const char* kLyapunovDoc = "docs/MODEL.md#the-lyapunov-argument-behind-the-reports-check";

// The events after which the sway is measured: each move's end (a path's segments, a quintic's
// end), the wind's onset and each payload step, in time; `starts` gets when each move starts.
std::vector<std::pair<double, std::string>> sway_events(const Job& job,
                                                        std::vector<double>& starts) {
  std::vector<std::pair<double, std::string>> events;
  const sim::Scenario& s = job.scenario;
  // A shaped reference ends its moves later, by its last impulse.
  double lag = 0;
  if (const sim::Shaping* shaping = s.reference.shaping())
    lag = sim::shaper_impulses(shaping->shaper, shaping->frequency, shaping->damping).back().t;
  if (const sim::PlatformPath* path = s.reference.path()) {
    for (std::size_t i = 0; i < path->plan.segments.size(); ++i) {
      const auto& seg = path->plan.segments[i];
      events.push_back(
          {seg.start + seg.law.duration + lag, "segment " + std::to_string(i + 1) + " ends"});
      starts.push_back(seg.start);
    }
  } else if (const auto* q = std::get_if<sim::Quintic>(&s.reference.form)) {
    events.push_back({q->end_time + lag, "the move ends"});
    starts.push_back(q->start_time);
  }
  if (s.disturbance.windy()) events.push_back({s.disturbance.wind_start, "the wind starts"});
  for (const sim::PayloadStep& step : s.disturbance.payload_steps)
    events.push_back({step.time, "the load steps to " + format_number(step.load) + " kg"});
  std::sort(events.begin(), events.end());
  return events;
}

// The platform's sway (its displacement from the rigid kinematics of θ1, θ2): its peak and RMS,
// and after each event the residual, the largest distance of the sway from its mean over the
// window up to the next event or the next move's start (or the run's end): what still rings, the
// static sag apart.
json platform_sway_metrics(const Job& job, const sim::Trajectory& traj) {
  json out;
  if (job.scenario.vehicle.modes != sim::ModeFamily::clamped_free || traj.samples.empty()) {
    out["applies"] = false;
    out["why"] =
        "pinned-pinned modes vanish at both ends of each boom: the platform does not sway "
        "(vehicle.modes = \"clamped-free\" makes it)";
    return out;
  }
  double peak = 0, sum2 = 0, tip[2] = {0, 0};
  for (const Sample& x : traj.samples) {
    peak = std::max(peak, x.sway.norm());
    sum2 += x.sway.squaredNorm();
    for (int j = 0; j < 2; ++j) tip[j] = std::max(tip[j], std::abs(x.tip[j]));
  }
  out["applies"] = true;
  out["peak"] = peak;
  out["rms"] = std::sqrt(sum2 / traj.samples.size());
  out["peak_tip_deflection"] = {{"boom1", tip[0]}, {"boom2", tip[1]}};
  out["residual_is"] = "the largest distance of the sway from its mean over the window";
  std::vector<double> starts;  // of each move: they end the window before them
  const auto events = sway_events(job, starts);
  const double end = traj.samples.back().t;
  json after = json::array();
  for (std::size_t i = 0; i < events.size(); ++i) {
    const double from = events[i].first;
    double until = i + 1 < events.size() ? events[i + 1].first : end;
    for (double start : starts)
      if (start > from) until = std::min(until, start);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    std::size_t n = 0;
    for (const Sample& x : traj.samples) {
      if (x.t < from || x.t > until) continue;
      mean += x.sway;
      ++n;
    }
    if (n == 0 || !(until > from)) continue;  // an event at the run's end, or two at once
    mean /= static_cast<double>(n);
    double residual = 0;
    for (const Sample& x : traj.samples)
      if (x.t >= from && x.t <= until) residual = std::max(residual, (x.sway - mean).norm());
    after.push_back({{"event", events[i].second},
                     {"from", from},
                     {"until", until},
                     {"residual", residual},
                     {"mean", {mean.x(), mean.y()}}});
  }
  out["after"] = after;
  return out;
}

json energy_drift(const Job& job, const sim::Trajectory& traj) {
  const sim::Scenario& s = job.scenario;
  std::string why;
  if (s.vehicle.model == sim::ModelVariant::paper) {
    why = "the printed model does not conserve energy";
  } else if (s.controller.kind != sim::ControllerKind::none) {
    why = "the controller does work on the plant";
  } else if (s.vehicle.damping[0] > 0 || s.vehicle.damping[1] > 0) {
    why = "modal damping dissipates energy";
  } else if (s.disturbance.windy()) {
    why = "the wind does work on the plant";
  } else if (!s.disturbance.payload_steps.empty()) {
    why = "the load changes during the run";
  }
  if (!why.empty()) {
    return {{"applies", false}, {"why", why}, {"relative", nullptr}, {"doc", kEnergyDoc}};
  }
  const double e0 = traj.samples.front().energy;
  double worst = 0;
  for (const Sample& x : traj.samples) worst = std::max(worst, std::abs(x.energy - e0));
  return {{"applies", true},
          {"why", "uncontrolled and undamped: the model conserves energy"},
          {"relative", e0 != 0 ? worst / std::abs(e0) : worst},
          {"doc", kEnergyDoc}};
}

// What the run did that law (6)'s proof does not allow for (it assumes the exact, continuous,
// unbounded law on the plant it models, and no other force), each said with where.
std::vector<std::string> broken_assumptions(const Job& job, const sim::Trajectory& traj) {
  const sim::Scenario& sc = job.scenario;
  std::vector<std::string> out;
  if (const sim::SampledTiming* sampled = sc.sampled()) {
    out.push_back("the law is sampled every " + format_number(sampled->period) + " s and held" +
                  (sampled->delay > 0 ? ", and applied " + format_number(sampled->delay) + " s late"
                                      : std::string()));
  }
  const LimitUse sat = limit_use(traj, sim::kSaturated[0] | sim::kSaturated[1]);
  if (sat.first) {
    out.push_back("the torque limit was active from t = " + format_number(*sat.first) + " s (" +
                  percent(sat.fraction) + " of the samples)");
  }
  const LimitUse rate = limit_use(traj, sim::kRateLimited[0] | sim::kRateLimited[1]);
  if (rate.first) {
    out.push_back("the rate limit was active from t = " + format_number(*rate.first) + " s (" +
                  percent(rate.fraction) + " of the samples)");
  }
  if (sc.actuators.bandwidth[0] > 0 || sc.actuators.bandwidth[1] > 0)
    out.push_back("the drives lag the command");
  if (sc.actuators.hydraulic_drive())
    out.push_back("hydraulic cylinders deliver the joint commands through an inner force loop");
  if (sc.sensors.noisy()) out.push_back("the controller sees noisy measurements");
  if (sc.sensors.counts_per_rev > 0) out.push_back("the controller sees quantised angles");
  if (sc.sensors.joint_angle == sim::JointAngle::root_tangent)
    out.push_back("the controller sees the root tangents, not the model's chord angles");
  if (sc.disturbance.windy()) {
    out.push_back("wind acts from t = " + format_number(sc.disturbance.wind_start) + " s");
  }
  if (!sc.disturbance.payload_steps.empty()) {
    out.push_back("the plant's load changes at t = " +
                  format_number(sc.disturbance.payload_steps.front().time) +
                  " s, away from the controller's model");
  }
  return out;
}

// Three outcomes: "holds", "violated" (where and by how much) or "not applicable" (why). Where
// the proof does not apply, the observed excess is still reported, but never as "holds".
json lyapunov_check(const Job& job, const sim::Trajectory& traj) {
  const sim::ControllerSettings& c = job.scenario.controller;
  const double rate = 2 * std::min(c.c1, c.c2);
  const bool backstepping = c.kind == sim::ControllerKind::backstepping;
  const bool assumptions =
      backstepping && c.actuation == sim::Actuation::full && c.model == job.scenario.vehicle;
  const double v0 = traj.samples.front().lyapunov;
  json out = {
      {"rate", rate},
      {"rate_reason",
       "law (6) gives dV2/dt = -c1 z1'z1 - c2 z2'z2 <= -2 min(c1, c2) V2, so "
       "V2(t) <= V2(0) exp(-2 min(c1, c2) t)"},
      {"assumptions_hold", assumptions},
      {"tolerance", kLyapunovTolerance},
      {"initial", backstepping ? json(v0) : json(nullptr)},
      {"bound_defined", backstepping && v0 > 0},
      {"doc", kLyapunovDoc},
  };
  const auto not_applicable = [&](const std::string& why) {
    out["outcome"] = "not applicable";
    out["passed"] = nullptr;
    out["why"] = why;
  };
  if (!backstepping) {
    out["worst_violation"] = nullptr;
    out["worst_at_t"] = nullptr;
    out["peak"] = nullptr;
    not_applicable("no backstepping controller in this run");
    return out;
  }
  double worst = 0, at_t = 0, peak = 0;
  for (const Sample& s : traj.samples) peak = std::max(peak, s.lyapunov);
  if (v0 > 0) {
    worst = -1;
    for (const Sample& s : traj.samples) {
      const double bound = v0 * std::exp(-rate * s.t);
      if (bound <= kLyapunovFloor * v0) break;
      const double excess = s.lyapunov / bound - 1;
      if (excess > worst) worst = excess, at_t = s.t;
    }
  }
  out["worst_violation"] = v0 > 0 ? json(std::max(worst, 0.0)) : json(nullptr);
  out["worst_at_t"] = v0 > 0 ? json(at_t) : json(nullptr);
  out["peak"] = peak;
  const std::vector<std::string> broken = broken_assumptions(job, traj);
  if (!assumptions || !broken.empty()) {
    std::string why;
    if (c.actuation == sim::Actuation::joints) why = "joints-only actuation";
    if (!(c.model == job.scenario.vehicle))
      why +=
          std::string(why.empty() ? "" : " and ") + "the controller's model differs from the plant";
    for (const std::string& b : broken) why += (why.empty() ? "" : "; ") + b;
    out["assumptions_hold"] = false;
    not_applicable(why + ": the proof's assumptions do not hold, so it promises no bound");
    return out;
  }
  if (!(v0 > 0)) {
    not_applicable(
        "V2(0) = 0 (the run starts on the reference): the bound is zero and the check has "
        "nothing to measure; V2 peaked at " +
        format_number(peak));
    return out;
  }
  const bool holds = worst <= kLyapunovTolerance;
  out["outcome"] = holds ? "holds" : "violated";
  out["passed"] = holds;
  out["why"] = holds
                   ? "the proof's assumptions hold, and so does the bound"
                   : "the proof's assumptions hold, yet V2 exceeded the bound by " +
                         format_number(worst) + " (relative) at t = " + format_number(at_t) + " s";
  return out;
}

void flatten(const json& node, const std::string& path, std::map<std::string, json>& out) {
  if (node.is_object()) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      flatten(it.value(), path.empty() ? it.key() : path + "." + it.key(), out);
    }
  } else if (node.is_number() || node.is_boolean() || node.is_null()) {
    out[path] = node;
  }
}

}  // namespace

std::string why_null(const json& metrics, const std::string& path) {
  if (const auto w = metrics.find("why_null"); w != metrics.end() && w->contains(path))
    return (*w)[path].get<std::string>();
  if (path.starts_with("lyapunov_check.") && metrics.contains("lyapunov_check"))
    return metrics["lyapunov_check"].value("why", std::string());
  return {};
}

json compute_metrics(const Job& job, const sim::Trajectory& traj) {
  const double noise_floor = kNoiseFloorAtols * job.scenario.solver.atol;
  json out = tracking(traj, noise_floor);
  out["settling_band"] = kSettlingBand;
  out["settling_noise_floor"] = noise_floor;
  out.update(peaks(traj));
  out["energy_drift"] = energy_drift(job, traj);
  out["lyapunov_check"] = lyapunov_check(job, traj);
  out["actuators"] = actuator_metrics(job, traj);
  if (job.scenario.actuators.hydraulic_drive()) out["hydraulics"] = hydraulic_metrics(job, traj);
  if (const sim::PlatformPath* path = job.scenario.reference.path())
    out["platform_path"] = platform_path_metrics(job, *path, traj);
  out["disturbance_response"] = disturbance_metrics(job, traj, noise_floor);
  out["platform_sway"] = platform_sway_metrics(job, traj);
  out["ended"] = run_ended(traj.envelope);
  out["envelope"] = envelope_json(job.scenario, traj);
  out["stability"] = stability_json(job.scenario, traj);
  if (job.scenario.disturbance.windy()) {
    double peak = 0;
    for (const Sample& x : traj.samples) peak = std::max(peak, x.wind_force.norm());
    out["wind"] = {{"peak_basket_force", peak}};
  }
  if (!traj.measured.empty()) {
    // How far what the controller saw was from the state: the leak of the modes into a
    // root-tangent encoder, the noise, the quantisation.
    double theta = 0, rate = 0;
    std::size_t k = 0;
    for (const sim::MeasuredSample& m : traj.measured) {
      while (k + 1 < traj.samples.size() && traj.samples[k].t < m.t) ++k;
      if (traj.samples[k].t != m.t) continue;
      theta =
          std::max(theta, (m.x1.head<2>() - traj.samples[k].x1.head<2>()).cwiseAbs().maxCoeff());
      rate = std::max(rate, (m.x2.head<2>() - traj.samples[k].x2.head<2>()).cwiseAbs().maxCoeff());
    }
    out["sensors"] = {{"joint_angle", sim::to_string(job.scenario.sensors.joint_angle)},
                      {"samples", traj.measured.size()},
                      {"max_abs_theta_error", theta},
                      {"max_abs_theta_dot_error", rate},
                      {"compared_at", "the output samples that coincide with the controller's"}};
  }
  if (const sim::SampledTiming* sampled = job.scenario.sampled()) {
    out["sampled_control"] = {{"sample_period", sampled->period},
                              {"delay", sampled->delay},
                              {"ticks", traj.stats.controller_ticks}};
  }
  out["units"] = {
      {"settling_time", "s"},    {"theta", "rad"},         {"q", "m"},
      {"x, y, platform", "m"},   {"peak_deflection", "m"}, {"platform_sway", "m"},
      {"Q1, Q2", "N m"},         {"Q3..Q6", "N"},          {"peak_excursion, final_offset", "m"},
      {"peak_basket_force", "N"}};
  return out;
}

std::map<std::string, json> flatten_metrics(const json& metrics) {
  std::map<std::string, json> out;
  flatten(metrics, "", out);
  return out;
}

}  // namespace boomsim::server
