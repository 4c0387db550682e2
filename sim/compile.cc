// sim::compile: what a scenario as written needs before it runs (the path's plan, the IK's poses,
// the baselines' gains, the "auto" shaper) and the checks of its values against the physics.
#include "sim/compile.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <tuple>
#include <utility>

#include "sim/controller.h"
#include "sim/hydraulic_checks.h"
#include "sim/integrators.h"
#include "sim/method_choice.h"
#include "sim/model.h"
#include "sim/path.h"

namespace boomsim::sim {
namespace {

using Problems = std::vector<Problem>;

void add(Problems& out, std::string section, std::string key, std::string message,
         std::string accepted, std::string at = {}) {
  out.push_back(
      {std::move(section), std::move(key), std::move(message), std::move(accepted), std::move(at)});
}

// "name[i]"
std::string indexed(const char* name, std::size_t i) {
  std::string text = name;
  text += '[';
  text += std::to_string(i);
  text += ']';
  return text;
}

// One waypoint against the reach annulus, the singular poses, the waypoint before it and the
// segment from there (along which |p| ranges from its closest approach to the foot to its far
// end; the elbow's sine is smallest at one end of that range). False when refused.
bool check_waypoint(const PlatformPath& path, std::size_t i, const Eigen::Vector2d& p,
                    Problems& out) {
  const double l1 = path.l1, l2 = path.l2, d = p.norm();
  const std::string key = indexed("waypoints", i), reach = waypoint_accepted(l1, l2);
  if (d <= std::abs(l1 - l2) || d >= l1 + l2) {
    add(out, "reference", key,
        "is " + number_text(d) + " m from the boom foot, outside the reach annulus", reach);
    return false;
  }
  if (const double sine = elbow_sine(l1, l2, d); sine < kMinElbowSine) {
    add(out, "reference", key,
        "is too near a singular pose there: |sin(theta1 - theta2)| = " + number_text(sine) +
            " (the booms nearly aligned or folded)",
        reach);
    return false;
  }
  if (path.waypoints.empty()) return true;
  const Eigen::Vector2d a = path.waypoints.back(), b = p;
  if ((b - a).norm() < 1e-6) {
    add(out, "reference", key, "repeats the waypoint before it",
        "distinct consecutive waypoints (use dwell to wait at one)");
    return false;
  }
  const double u = std::clamp(-a.dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  const double d_min = (a + u * (b - a)).norm(), d_max = std::max(a.norm(), b.norm());
  const double sine = std::min(elbow_sine(l1, l2, d_min), elbow_sine(l1, l2, d_max));
  if (d_min <= std::abs(l1 - l2) || sine < kMinElbowSine) {
    add(out, "reference", key,
        "the segment from waypoint " + std::to_string(i - 1) +
            " passes too near a singular pose: |sin(theta1 - theta2)| falls to " +
            number_text(sine) + " (at " + number_text(d_min) + " m from the foot)",
        "segments that keep |sin(theta1 - theta2)| >= " + number_text(kMinElbowSine) +
            " (add a waypoint to go around)");
  }
  return true;  // kept, as the reader always kept it: the problem is the segment's
}

// One segment's given duration against the time law's limits.
void check_segment_time(const PlatformPath& path, std::size_t i, Problems& out) {
  const double duration = path.segment_times[i];
  const std::string key = indexed("segment_times", i);
  const double length = (path.waypoints[i + 1] - path.waypoints[i]).norm();
  const auto law = law_for_duration(path.profile, length, duration, path.max_accel);
  if (!law) {
    add(out, "reference", key,
        "is too short for a trapezoid at max_accel = " + number_text(path.max_accel) +
            " m/s^2 over " + number_text(length) + " m",
        "at least " + number_text(2 * std::sqrt(length / path.max_accel)) + " s");
  } else if (law->peak_speed() > path.max_speed * (1 + 1e-9)) {
    add(out, "reference", key,
        "makes the platform reach " + number_text(law->peak_speed()) +
            " m/s, above max_speed = " + number_text(path.max_speed),
        "at least " +
            number_text(fastest_law(path.profile, length, path.max_speed, 1e300).duration) +
            " s for this segment");
  } else if (law->peak_accel() > path.max_accel * (1 + 1e-9)) {
    add(out, "reference", key,
        "makes the platform accelerate at " + number_text(law->peak_accel()) +
            " m/s^2, above max_accel = " + number_text(path.max_accel),
        "a longer duration for this segment");
  }
}

// The waypoints as written (NaN: refused by the reader) become the accepted ones; the segment
// times are checked once every waypoint is accepted; a path without problems is planned.
void compile_path(PlatformPath& path, Problems& out) {
  const std::vector<Eigen::Vector2d> written = std::move(path.waypoints);
  path.waypoints.clear();
  bool readable = true;
  for (std::size_t i = 0; i < written.size(); ++i) {
    if (!written[i].allFinite()) {
      readable = false;
      continue;
    }
    if (check_waypoint(path, i, written[i], out)) path.waypoints.push_back(written[i]);
  }
  const bool every_point = path.waypoints.size() == written.size();
  for (std::size_t i = 0; i < path.segment_times.size(); ++i) {
    if (!std::isfinite(path.segment_times[i])) {
      readable = false;
    } else if (every_point) {
      check_segment_time(path, i, out);
    }
  }
  if (readable && out.empty() && !written.empty()) path.plan = plan_path(path);
}

// [initial] platform = [x, y]: θ1, θ2 from the IK, in the path's elbow (or "up").
void place_initial_platform(Scenario& sc, const Eigen::Vector2d& p, Problems& out) {
  const PlatformPath* path = sc.reference.path();
  const Elbow elbow = path ? path->elbow : Elbow::up;
  const auto theta = inverse_kinematics(sc.vehicle.l1, sc.vehicle.l2, elbow, p);
  if (!theta || elbow_sine(sc.vehicle.l1, sc.vehicle.l2, p.norm()) < kMinElbowSine) {
    add(out, "initial", "platform",
        "is " + number_text(p.norm()) + " m from the boom foot, out of reach or at a singular pose",
        std::string(kPlatformAccepted));
    return;
  }
  sc.initial.x1.head<2>() = *theta;
}

// The baselines' default gains (PD's at the initial pose), where the job gives none.
void default_gains(const Draft& draft, Scenario& sc) {
  ControllerSettings& c = sc.controller;
  ControllerSettings defaults = c;
  if (c.kind == ControllerKind::pd) {
    pd_gains(defaults, c.model, sc.initial.x1.head<2>());
  } else if (c.kind == ControllerKind::computed_torque) {
    computed_torque_gains(defaults);
  } else {
    return;
  }
  if (!draft.kp_given) c.kp = defaults.kp;
  if (!draft.kd_given) c.kd = defaults.kd;
}

// Joints-only actuation: motor torques at the pins unless the job says "chord", read by encoders
// at the pins unless the job names the sensor.
void default_input_map(const Draft& draft, Scenario& sc) {
  ControllerSettings& c = sc.controller;
  if (c.actuation != Actuation::joints) return;
  if (!draft.torque_map_given) c.torque_map = TorqueMap::pins;
  if (!draft.joint_angle_given && c.torque_map == TorqueMap::pins)
    sc.sensors.joint_angle = JointAngle::root_tangent;
}

// The cantilever modes come with the complete Lagrangian only: the paper's printed matrices are
// the sine modes'.
void check_modes(const Scenario& sc, Problems& out) {
  for (const auto& [p, section, key] :
       {std::tuple{&sc.vehicle, "vehicle", "modes"},
        std::tuple{&sc.controller.model, "controller", "model.modes"}}) {
    if (p->modes != ModeFamily::clamped_free || p->model == ModelVariant::full) continue;
    // The controller's model is the plant's unless the job says otherwise: one problem then.
    const VehicleParameters& plant = sc.vehicle;
    if (p != &plant && p->modes == plant.modes && p->model == plant.model) continue;
    add(out, section, key,
        std::string("got \"clamped-free\" with ") +
            (section == std::string("vehicle") ? "" : "controller.") + "model = \"" +
            to_string(p->model) +
            "\", whose printed matrices belong to the "
            "pinned-pinned sine modes",
        "\"clamped-free\" with model = \"full\" (the complete Lagrangian), or "
        "\"pinned-pinned\"");
  }
}

// A start the run would at once end as diverged.
void check_start(const Scenario& sc, Problems& out) {
  const double limit = sc.solver.divergence_deflection;
  for (int boom = 1; limit > 0 && boom <= 2; ++boom) {
    if (auto peak = deflection_past(sc.vehicle, boom, limit, sc.initial.x1)) {
      add(out, "initial", boom == 1 ? "q11" : "q21",
          "boom " + std::to_string(boom) + " starts deflected " + number_text(peak->value) +
              " m, more than simulation.divergence_deflection (" + number_text(limit) +
              ") of its " + number_text(boom == 1 ? sc.vehicle.l1 : sc.vehicle.l2) +
              " m length: the run would end at once as diverged",
          "a smaller initial deflection, or a larger simulation.divergence_deflection (0: no "
          "check)");
    }
  }
}

// The sampled controller against the run: its ticks, the commands in flight, measured.csv.
void check_sampling(const Scenario& sc, const CompileOptions& options, Problems& out) {
  const SampledTiming* sampled = sc.sampled();
  if (!sampled) return;
  const double T = sampled->period, duration = sc.solver.duration;
  if (T >= duration) {
    add(out, "controller", "sample_period", "got " + number_text(T),
        "0 (continuous) or less than simulation.duration (" + number_text(duration) + ")");
  } else if (duration / T > static_cast<double>(sc.solver.max_steps)) {
    add(out, "controller", "sample_period",
        "simulation.duration / sample_period asks for " + number_text(std::floor(duration / T)) +
            " ticks, more than simulation.max_steps (" + std::to_string(sc.solver.max_steps) +
            "): every tick takes at least one step",
        "a longer period, or a larger simulation.max_steps");
  }
  if (sampled->delay / T > kMaxCommandsInFlight) {
    add(out, "controller", "delay",
        "holds " + number_text(std::floor(sampled->delay / T)) +
            " commands in flight (delay / sample_period); at most " +
            number_text(kMaxCommandsInFlight) + " are accepted",
        "a shorter delay or a longer sample_period");
  }
  if (sc.sensors.any() && duration / T > static_cast<double>(options.max_measured_ticks)) {
    add(out, "controller", "sample_period",
        "with [sensors], measured.csv would hold a row for each of " +
            number_text(std::floor(duration / T)) + " ticks; at most " +
            std::to_string(options.max_measured_ticks) + " are accepted",
        "a longer sample_period or a shorter run");
  }
}

// What only a sampled controller has: a delay (as written), an integral.
void check_controller(const Scenario& sc, double delay, Problems& out) {
  const bool sampled = sc.sampled() != nullptr;
  const double duration = sc.solver.duration;
  if (delay > 0 && !sampled) {
    add(out, "controller", "delay",
        "a delay needs a sampled controller (controller.sample_period is 0)",
        "controller.sample_period > 0 with the delay, or delay = 0");
  } else if (delay >= duration) {
    add(out, "controller", "delay", "got " + number_text(delay) + ", not shorter than the run",
        "a delay shorter than simulation.duration (" + number_text(duration) + ")");
  }
  if ((sc.controller.ki[0] > 0 || sc.controller.ki[1] > 0) && !sampled) {
    add(out, "controller", "ki",
        "an integral needs a sampled controller (controller.sample_period is 0): it is the "
        "discrete integrator a controller runs",
        "controller.sample_period > 0 with ki, or ki = 0");
  }
}

// The drives: a slew needs a lag, and both are modelled between a sampled controller's ticks.
void check_drives(const Scenario& sc, Problems& out) {
  const ActuatorSettings& a = sc.actuators;
  for (std::size_t j = 0; j < 2; ++j) {
    const std::string joint = indexed("", j);
    if (a.rate_limit[j] > 0 && !(a.bandwidth[j] > 0)) {
      add(out, "actuators", indexed("rate_limit", j),
          "a rate limit needs the drive's lag (actuators.bandwidth" + joint +
              " is 0): a held command jumps, at an infinite rate",
          "actuators.bandwidth" + joint + " > 0 with it, or rate_limit" + joint + " = 0",
          "rate_limit");
    }
  }
  for (const char* key : {"bandwidth", "rate_limit"}) {
    const auto& values = std::string(key) == "bandwidth" ? a.bandwidth : a.rate_limit;
    if ((values[0] > 0 || values[1] > 0) && !sc.sampled()) {
      add(out, "actuators", key,
          "the drive's lag and slew are modelled between a sampled controller's ticks, and "
          "controller.sample_period is 0",
          "controller.sample_period > 0 (a real drive's controller is sampled), or no " +
              std::string(key));
    }
  }
}

// Noise and quantisation: a random or staircase right-hand side defeats error control.
void check_sensors(const Scenario& sc, Problems& out) {
  if (sc.sensors.noisy() && !sc.sampled()) {
    add(out, "sensors", "sigma",
        "noise needs a sampled controller (controller.sample_period is 0): a random right-hand "
        "side would defeat the integrator's error control",
        "controller.sample_period > 0 with sensors.sigma, or no sigma");
  }
  if (sc.sensors.counts_per_rev > 0 && !sc.sampled()) {
    add(out, "sensors", "counts_per_rev",
        "quantisation needs a sampled controller (controller.sample_period is 0): a staircase "
        "in the right-hand side would defeat the integrator's error control",
        "controller.sample_period > 0 with counts_per_rev, or counts_per_rev = 0");
  }
}

// The wind's period and start, the payload steps in order within the run.
void check_disturbance(const Scenario& sc, Problems& out) {
  const DisturbanceSettings& d = sc.disturbance;
  const double duration = sc.solver.duration;
  if (d.gust_amplitude != 0 && !(d.gust_period > 0)) {
    add(out, "disturbance", "gust_period", "a gust amplitude needs its period (gust_period is 0)",
        "a period > 0 s with disturbance.gust_amplitude");
  }
  if (d.windy() && d.wind_start >= duration) {
    add(out, "disturbance", "wind_start",
        "got " + number_text(d.wind_start) + ", at or after the run's end",
        "a time before simulation.duration (" + number_text(duration) + ")");
  }
  double previous = 0;
  for (std::size_t i = 0; i < d.payload_steps.size(); ++i) {
    const double time = d.payload_steps[i].time;
    if (!(time > previous) || !(time < duration)) {
      add(out, "disturbance", indexed("payload_steps", i) + ".time", "got " + number_text(time),
          "a time after " +
              (i == 0 ? std::string("0") : "the step before (" + number_text(previous) + ")") +
              " and before simulation.duration (" + number_text(duration) + ")");
    }
    previous = std::max(previous, time);
  }
}

// [vehicle] theta1_range, theta2_range along a platform path whose every waypoint was accepted:
// each segment's IK at 400 points and its ends (a stated resolution: 1/400 of the segment).
void check_joint_ranges(const Scenario& sc, const PlatformPath& path, Problems& out) {
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    bool reported = false;
    for (int k = 0; k <= 400 && !reported; ++k) {
      const Eigen::Vector2d p =
          path.waypoints[i - 1] + (k / 400.0) * (path.waypoints[i] - path.waypoints[i - 1]);
      const auto theta = inverse_kinematics(path.l1, path.l2, path.elbow, p);
      if (!theta) continue;
      for (int j = 0; j < 2 && !reported; ++j) {
        const auto& range = j == 0 ? sc.joint_ranges.theta1 : sc.joint_ranges.theta2;
        if (!range || ((*theta)[j] >= (*range)[0] && (*theta)[j] <= (*range)[1])) continue;
        const std::string name = j == 0 ? "theta1" : "theta2";
        add(out, "reference", indexed("waypoints", i),
            "the segment from waypoint " + std::to_string(i - 1) + " takes " + name + " to " +
                number_text((*theta)[j]) + " rad at [" + number_text(p.x()) + ", " +
                number_text(p.y()) + "], outside vehicle." + name + "_range [" +
                number_text((*range)[0]) + ", " + number_text((*range)[1]) + "]",
            "waypoints whose segments keep both joints within their ranges");
        reported = true;
      }
    }
  }
}

// The chassis's pads in order: rear behind front.
void check_chassis(const Scenario& sc, Problems& out) {
  const auto& x = sc.chassis.supports;
  if (!sc.chassis.given() || x[0] < x[1]) return;
  add(out, "vehicle.chassis", "supports",
      "the rear pad at x = " + number_text(x[0]) +
          " m is not behind the front one at x = " + number_text(x[1]) + " m",
      "[x_rear, x_front] with x_rear < x_front");
}

// A shaper needs a mode that rings: a damping ratio below 1 (given, or boom 2's).
void check_shaper_damping(const Draft& draft, const Scenario& sc, Problems& out) {
  const Shaping* shaping = sc.reference.shaping();
  if (!shaping || shaping->shaper == Shaper::none || draft.shaper_frequency_auto ||
      shaping->damping < 1) {
    return;
  }
  add(out, "reference", "shaper_damping",
      "is " + number_text(shaping->damping) +
          ": a mode damped that much does not ring, and a shaper has nothing to cancel",
      "a damping ratio below 1 (the default is boom 2's modal damping)",
      draft.shaper_damping_given ? "shaper_damping" : "shaper");
}

// When the shaped move starts: a quintic's start_time, a platform path's.
double move_start(const Reference& reference) {
  if (const auto* q = std::get_if<Quintic>(&reference.form)) return q->start_time;
  if (const PlatformPath* path = reference.path()) return path->start_time;
  return 0;
}

// The time scales a job sets against the run's duration and sample interval: the move starts
// within the run, and a shaper's last impulse (its delay, 1 / (2 f_d) for ZV, twice that for ZVD
// and EI) lies within it too, or the move stops short of its end; a gust's period spans at least
// kMinGustSamples sample intervals, or its sine is seen only at the integrator's steps.
void check_time_scales(const Scenario& sc, bool frequency_known, Problems& out) {
  const double duration = sc.solver.duration;
  const Shaping* shaping = sc.reference.shaping();
  const double start = move_start(sc.reference);
  if (shaping && start >= duration) {
    add(out, "reference", "start_time",
        "got " + number_text(start) + ", at or after the run's end: the move would never happen",
        "a time before simulation.duration (" + number_text(duration) + ")");
  } else if (shaping && frequency_known && shaping->shaper != Shaper::none &&
             shaping->frequency > 0 && std::isfinite(shaping->frequency)) {
    const double last =
        shaper_impulses(shaping->shaper, shaping->frequency, shaping->damping).back().t;
    if (start + last >= duration) {
      // The delay goes as 1 / f: the lowest frequency whose last impulse is within the run.
      const double lowest = shaping->frequency * last / (duration - start);
      add(out, "reference", "shaper_frequency",
          "puts the " + std::string(to_string(shaping->shaper)) + " shaper's last impulse at " +
              number_text(start + last) + " s, at or after the run's end (simulation.duration = " +
              number_text(duration) + "): the move would stop short",
          "a frequency above " + number_text(lowest) +
              " Hz, so that every impulse lies within the run (or a longer run)");
    }
  }
  const DisturbanceSettings& d = sc.disturbance;
  const double interval = sc.solver.sample_interval;
  if (d.gust_amplitude != 0 && d.gust_period > 0 && d.gust_period < kMinGustSamples * interval) {
    add(out, "disturbance", "gust_period",
        "got " + number_text(d.gust_period) + " s, shorter than " + number_text(kMinGustSamples) +
            " sample intervals (simulation.sample_interval = " + number_text(interval) +
            "): the gust would be seen only at the integrator's steps",
        "a period of at least " + number_text(kMinGustSamples * interval) +
            " s, or a shorter simulation.sample_interval");
  }
}

// shaper_frequency = "auto": the lowest lightly damped mode of the loop (plant and controller)
// linearised at the initial state, at the start of the move; its damping ratio unless the job
// gives shaper_damping.
void resolve_shaper(const Draft& draft, Scenario& sc, Shaping& shaping, Problems& out) {
  Scenario probe = sc;
  probe.reference.shaping()->shaper = Shaper::none;
  const ClosedLoop loop(probe);
  const LoopSpectrum spectrum = loop_spectrum(probe, loop);
  double best = std::numeric_limits<double>::infinity(), zeta = 0;
  for (const std::complex<double>& l : spectrum.eigenvalues) {
    const double size = std::abs(l), z = size > 0 ? -l.real() / size : 1;
    if (l.imag() > 0 && z < kLightDamping && size < best) best = size, zeta = z;
  }
  if (!std::isfinite(best)) {
    add(out, "reference", "shaper_frequency",
        "\"auto\" found no lightly damped mode in the loop linearised at the start",
        "a frequency in Hz");
    return;
  }
  const double hz = best / (2 * std::numbers::pi);
  if (hz > 1e4) {
    add(out, "reference", "shaper_frequency",
        "\"auto\" found the lowest lightly damped mode at " + number_text(hz) + " Hz",
        "a frequency in Hz <= 1e4 (such a mode is too fast for a shaper to matter)");
    return;
  }
  shaping.frequency = hz;
  // An undamped mode's difference-quotient eigenvalue may sit a hair to the right of the axis
  // (ζ ≈ −1e-6): it is undamped.
  if (!draft.shaper_damping_given) shaping.damping = std::max(0.0, zeta);
}

}  // namespace

std::string waypoint_accepted(double l1, double l2) {
  return "a point [x, y] in m with |l1 - l2| < |p| < l1 + l2 (" + number_text(std::abs(l1 - l2)) +
         " to " + number_text(l1 + l2) +
         " m from the boom foot) and |sin(theta1 - theta2)| >= " + number_text(kMinElbowSine) +
         " there";
}

Compiled compile(const Draft& draft, const CompileOptions& options) {
  Compiled out{draft.scenario, {}, {}};
  Scenario& sc = out.scenario;
  if (draft.sample_period > 0) {
    sc.controller.timing = SampledTiming{draft.sample_period, draft.delay};
  } else {
    sc.controller.timing = ContinuousTiming{};
  }
  // The IK of a platform path uses the plant's booms, and the initial pose's elbow unless the
  // path names one.
  PlatformPath* path = sc.reference.path();
  const std::size_t written_waypoints = path ? path->waypoints.size() : 0;
  if (path) {
    path->l1 = sc.vehicle.l1;
    path->l2 = sc.vehicle.l2;
    if (!draft.elbow_given) path->elbow = elbow_of(sc.initial.x1[0], sc.initial.x1[1]);
    compile_path(*path, out.value_problems);
  }
  if (draft.initial_platform)
    place_initial_platform(sc, *draft.initial_platform, out.value_problems);
  default_gains(draft, sc);
  default_input_map(draft, sc);
  Problems& problems = out.scenario_problems;
  if (draft.static_deflection && sc.controller.actuation != Actuation::joints) {
    add(problems, "initial", "deflection",
        "\"static\" is the sag held by the joints' torques alone, and controller.actuation is "
        "\"full\" (the modal forces would hold the booms too)",
        "\"zero\", or controller.actuation = \"joints\"");
  } else if (draft.static_deflection) {
    sc.initial.x1 =
        static_deflection(sc.vehicle, sc.initial.x1, sc.controller.torque_map == TorqueMap::pins);
  }

  check_modes(sc, problems);
  check_start(sc, problems);
  check_sampling(sc, options, problems);
  check_controller(sc, draft.delay, problems);
  check_drives(sc, problems);
  check_hydraulics(sc, problems);
  check_sensors(sc, problems);
  check_disturbance(sc, problems);
  check_chassis(sc, problems);
  if (path && path->waypoints.size() == written_waypoints) check_joint_ranges(sc, *path, problems);
  check_shaper_damping(draft, sc, problems);
  Shaping* shaping = sc.reference.shaping();
  if (shaping && draft.shaper_frequency_auto && options.resolve_auto && out.ok()) {
    resolve_shaper(draft, sc, *shaping, problems);
  }
  // An "auto" shaper's impulses are checked once it has its frequency (unresolved, it has none).
  const bool frequency_known = !draft.shaper_frequency_auto || (options.resolve_auto && out.ok());
  check_time_scales(sc, frequency_known, problems);
  return out;
}

}  // namespace boomsim::sim
