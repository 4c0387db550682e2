// Integration of the closed loop with the job's method (or the one `auto` picks), sampled through
// the method's dense output so that the samples never influence the steps taken.
#include "sim/simulate.h"

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <memory>
#include <string>

#include "sim/cantilever_modes.h"
#include "sim/envelope.h"
#include "sim/integrators.h"
#include "sim/method_choice.h"
#include "sim/model.h"

namespace boomsim::sim {
namespace {

// The cylinders at a sample, and their generalized forces.
HydraulicSample hydraulic_sample(const HydraulicsNow& now) {
  HydraulicSample h;
  h.length = now.forces.length;
  h.speed = now.forces.speed;
  h.pressures = now.state.pressures;
  h.spool = now.state.spool;
  h.spool_command = now.spool_command;
  h.force = now.forces.force;
  h.supply_power = now.forces.supply_power;
  for (int j = 0; j < 2; ++j)
    h.relief_flow[j] = now.forces.relief_flow[2 * j] + now.forces.relief_flow[2 * j + 1];
  return h;
}

Sample make_sample(const ClosedLoop& loop, double t, const State& state) {
  const Scenario& s = *loop.scenario;
  Sample out;
  out.t = t;
  out.x1 = state.head<6>();
  out.x2 = state.segment<6>(6);
  const ReferenceSample ref = evaluate(s.reference, t);
  out.r = ref.r;
  if (loop.hydraulic()) {
    const HydraulicsNow now = loop.hydraulics(t, state.data());
    out.Q = now.forces.Q;
    out.Q_cmd = now.joint_command;
    out.hydraulic = hydraulic_sample(now);
  } else {
    out.Q = loop.applied(t, out.x1, out.x2, ref);
    out.Q_cmd = (s.sampled() ? loop.command : loop.commanded(out.x1, out.x2, ref, t)).head<2>();
    out.limits = loop.limits(t, out.Q_cmd);
  }
  if (s.disturbance.windy())
    out.Q_disturbance = wind_forces(s.disturbance, s.vehicle, t, out.x1, out.x2, &out.wind_force);
  out.load = loop.plant().parameters().load;
  out.platform = platform_position(s.vehicle, out.x1);
  out.sway = out.platform - platform_position(s.vehicle, out.x1[kTheta1], out.x1[kTheta2]);
  out.tip = {boom_deflection(s.vehicle, 1, out.x1, s.vehicle.l1),
             boom_deflection(s.vehicle, 2, out.x1, s.vehicle.l2)};
  out.platform_velocity = platform_velocity(s.vehicle, out.x1, out.x2);
  const Vector6 a = loop.plant().accelerations(out.x1, out.x2, out.Q + out.Q_disturbance);
  out.platform_acceleration = platform_acceleration(s.vehicle, out.x1, out.x2, a);
  if (s.chassis.given()) {
    const VehicleParameters& p = loop.plant().parameters();  // with the load at t
    const WindResultant wind = s.disturbance.windy()
                                   ? wind_resultant(s.disturbance, p, t, out.x1, out.x2)
                                   : WindResultant{};
    const SupportReactions r =
        support_reactions(s.chassis, p.g, s.envelope.ground, p.m1 + p.m2 + p.load,
                          boom_loads(p, out.x1, out.x2, a, wind));
    out.supports = {r.rear, r.front};
    out.stability_margin = r.margin;
  }
  out.platform_ref = platform_position(s.vehicle, ref.r[kTheta1], ref.r[kTheta2]);
  out.energy = loop.plant().kinetic_energy(out.x1, out.x2) + loop.plant().potential_energy(out.x1);
  out.lyapunov = lyapunov_function(s.controller.c1, out.x1, out.x2, ref);
  return out;
}

// The discrete events of a run, in time: the reference's breakpoints, payload steps, the wind's
// onset, and a sampled controller's ticks, the arrival of its commands after their delay and the
// kinks of its drives. The integration stops at each and restarts, never stepping across one.
class Events {
 public:
  Events(const Scenario& s, ClosedLoop& loop, Trajectory& out)
      : s_(s), loop_(loop), out_(out), sensors_(s.sensors, s.vehicle) {
    // Two events closer than this are one: k·T + delay and (k + m)·T may differ in the last bit.
    tolerance_ = 1e-12 * std::max(1.0, s.solver.duration);
    for (double b : breakpoints(s.reference, s.solver.duration)) fixed_.push_back(b);
    for (const PayloadStep& p : s.disturbance.payload_steps) fixed_.push_back(p.time);
    if (s.disturbance.windy() && s.disturbance.wind_start > 0)
      fixed_.push_back(s.disturbance.wind_start);
    std::sort(fixed_.begin(), fixed_.end());
  }

  // The state at t = 0: a sampled controller's first command is in force from the start, the
  // drives holding it already (as if the loop had been running before t = 0).
  void start(State& y0) {
    if (!s_.sampled()) return;
    const Vector6 first = tick(0.0, y0);
    loop_.apply(0.0, first);
    if (loop_.hydraulic()) {
      loop_.update_spools(0.0, y0);
      y0.tail<2>() = loop_.spool_command;
    }
    for (int j = 0; j < 2; ++j) {
      const double held = saturate(first[j], s_.actuators.torque_limit[j]);
      loop_.drives[j].start(0.0, held, held);
    }
    next_tick_ = 1;
  }

  // What happens at t (a stop time reached, the state y there): payload steps, then a tick, then
  // the commands that arrive. True where an event changed y: a payload step on clamped-free
  // booms, whose modes depend on the tip masses, carries the modal coordinates into the new
  // load's modes (carry_modal_state: the tip deflections and the platform stay where they are).
  bool handle(double t, State& y) {
    bool changed = false;
    while (next_payload_ < s_.disturbance.payload_steps.size() &&
           s_.disturbance.payload_steps[next_payload_].time <= t + tolerance_) {
      PayloadChange change;
      change.t = t;
      change.load_before = loop_.plant().parameters().load;
      change.energy_before = energy(y);
      const VehicleParameters before = loop_.plant().parameters();
      ++loop_.plant_index;
      ++next_payload_;
      if (before.modes == ModeFamily::clamped_free) {
        Vector6 x1 = y.head<6>(), x2 = y.segment<6>(6);
        carry_modal_state(before, loop_.plant().parameters(), x1, x2);
        y.head<6>() = x1;
        y.segment<6>(6) = x2;
        changed = true;
      }
      change.load_after = loop_.plant().parameters().load;
      change.energy_after = energy(y);
      out_.payload_changes.push_back(change);
    }
    if (s_.sampled()) {
      bool inner = false;  // the inner loop runs at each tick and at each command's arrival
      while (tick_time(next_tick_) <= t + tolerance_) {
        pending_.push_back({tick_time(next_tick_) + s_.sampled()->delay, tick(t, y)});
        ++next_tick_;
        inner = true;
      }
      while (!pending_.empty() && pending_.front().first <= t + tolerance_) {
        loop_.apply(t, pending_.front().second);
        pending_.pop_front();
        inner = true;
      }
      if (inner && loop_.hydraulic()) loop_.update_spools(t, y);
    }
    return changed;
  }

  // The next stop after t (the run's end at the latest).
  double next_after(double t) const {
    double next = s_.solver.duration;
    auto consider = [&](double candidate) {
      if (candidate > t + tolerance_) next = std::min(next, candidate);
    };
    for (double f : fixed_) consider(f);
    if (s_.sampled()) {
      consider(tick_time(next_tick_));
      if (!pending_.empty()) consider(pending_.front().first);
      for (const Drive& d : loop_.drives) consider(d.switch_time());
    }
    return next;
  }

 private:
  double tick_time(long k) const { return static_cast<double>(k) * s_.sampled()->period; }

  double energy(const State& y) const {
    return loop_.plant().kinetic_energy(y.head<6>(), y.segment<6>(6)) +
           loop_.plant().potential_energy(y.head<6>());
  }

  // The controller samples the state at t: what it sees (recorded), and what it commands.
  Vector6 tick(double t, const State& y) {
    Vector6 x1 = y.head<6>(), x2 = y.segment<6>(6);
    sensors_.measure(x1, x2);
    if (s_.sensors.any()) out_.measured.push_back({t, x1, x2});
    ++out_.stats.controller_ticks;
    const ReferenceSample ref = evaluate(s_.reference, t);
    const Vector6 command = loop_.controller.forces(x1, x2, ref, t);
    loop_.controller.integrate(s_.sampled()->period, x1, ref);
    return command;
  }

  const Scenario& s_;
  ClosedLoop& loop_;
  Trajectory& out_;
  Sensors sensors_;
  double tolerance_ = 0;
  std::vector<double> fixed_;
  std::size_t next_payload_ = 0;
  long next_tick_ = 0;
  std::deque<std::pair<double, Vector6>> pending_;  // (arrival time, command)
};

std::string three_digits(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

// Why the run has diverged at x1 (a boom deflecting more than `limit` of its length); empty
// where it has not.
std::string divergence(const VehicleParameters& p, double limit, const Vector6& x1) {
  for (int boom = 1; boom <= 2; ++boom) {
    const auto peak = deflection_past(p, boom, limit, x1);
    if (!peak) continue;
    return "diverged: boom " + std::to_string(boom) + " deflects " + three_digits(peak->value) +
           " m at " + three_digits(peak->at_s) + " m from its root, more than " +
           "simulation.divergence_deflection = " + three_digits(limit) + " of its " +
           three_digits(boom == 1 ? p.l1 : p.l2) +
           " m length, far beyond the small deflections the model holds for";
  }
  return {};
}

// A plug-in's fault is the cause of whatever failed after it.
tl::unexpected<SimulationError> failure(const ClosedLoop* loop, std::string message, double t) {
  if (loop) {
    if (std::string fault = loop->controller.fault(); !fault.empty()) message = std::move(fault);
  }
  return tl::unexpected(SimulationError{std::move(message), t});
}

// Each cylinder's hydraulic mode at the initial pose, and the force gain in use.
void record_hydraulic_modes(const Scenario& s, Trajectory& out) {
  out.hydraulic = true;
  const HydraulicSettings& h = s.actuators.hydraulic;
  out.cylinders = h.cylinders;
  const auto modes = hydraulic_modes(s.vehicle, h, s.initial.x1[kTheta1], s.initial.x1[kTheta2]);
  for (int j = 0; j < 2; ++j)
    out.hydraulic_modes[j] = {modes[j].stiffness, modes[j].mass, modes[j].omega, h.force_gain[j]};
}

}  // namespace

std::size_t sample_count(const SolverSettings& solver) {
  const double intervals = solver.duration / solver.sample_interval;
  auto n = static_cast<std::size_t>(std::floor(intervals + 1e-9));
  const bool ends_on_grid = std::abs(intervals - std::round(intervals)) < 1e-9;
  return n + 1 + (ends_on_grid ? 0 : 1);
}

tl::expected<Trajectory, SimulationError> simulate(const Scenario& scenario,
                                                   const ProgressFn& progress) {
  const auto started = std::chrono::steady_clock::now();
  const SolverSettings& cfg = scenario.solver;
  const ClosedLoop* running = nullptr;
  auto fail = [&running](std::string why, double t) { return failure(running, std::move(why), t); };
  if (std::string why = check_parameters(scenario.vehicle); !why.empty())
    return fail("vehicle: " + why, 0);
  if (std::string why = check_parameters(scenario.controller.model); !why.empty())
    return fail("controller.model: " + why, 0);
  if (!(cfg.duration > 0) || !(cfg.sample_interval > 0) || !(cfg.rtol > 0) || !(cfg.atol > 0)) {
    return fail("solver settings must be positive", 0);
  }

  ClosedLoop loop(scenario);
  running = &loop;
  State y0 = loop.initial_state();
  Trajectory out;
  if (loop.hydraulic()) record_hydraulic_modes(scenario, out);
  out.vehicle = scenario.vehicle;
  if (const PlatformPath* path = scenario.reference.path()) out.waypoints = path->waypoints;
  Events events(scenario, loop, out);
  events.start(y0);
  if (std::string fault = loop.controller.fault(); !fault.empty()) return fail(fault, 0);
  const MethodUsed method = resolve_method(scenario, loop);
  double stop = events.next_after(0.0);
  auto made = make_integrator(method, cfg, loop, y0, stop);
  if (!made) return fail(made.error(), 0);
  Integrator& integrator = **made;

  const std::size_t n = sample_count(cfg);
  out.samples.reserve(n);
  // Room for a million steps up front: untouched pages cost nothing (the kernel maps them on
  // first write), and long undamped runs are spared copying their step record as it grows.
  out.steps.reserve(static_cast<std::size_t>(std::min<long>(cfg.max_steps, 1 << 20)));
  // Where the rate 1/Δ is a whole number, t = k / rate is the correctly rounded k·Δ, so that
  // runs at different rates share their sample times exactly (0.03 rather than
  // 0.030000000000000002).
  const double rate = 1.0 / cfg.sample_interval;
  const bool whole_rate = std::abs(rate - std::round(rate)) < 1e-9 * rate;
  auto sample_time = [&](std::size_t k) {
    if (k + 1 == n) return cfg.duration;
    return whole_rate ? static_cast<double>(k) / std::round(rate)
                      : static_cast<double>(k) * cfg.sample_interval;
  };
  out.method = method;
  EnvelopeMonitor envelope(scenario.envelope, scenario.joint_ranges, scenario.vehicle,
                           scenario.chassis.given());
  bool outside = false;  // on_violation = "stop": the envelope ends the run at this sample
  auto record = [&](double ts, const State& state) {
    if (outside) return;
    const double interval = out.samples.empty() ? 0.0 : ts - out.samples.back().t;
    out.samples.push_back(make_sample(loop, ts, state));
    outside = envelope.observe(out.samples.back(), interval);
    if (!scenario.sampled() && scenario.sensors.any()) {
      MeasuredSample m{ts, state.head<6>(), state.segment<6>(6)};
      root_tangent(scenario.vehicle, m.x1, m.x2);
      out.measured.push_back(m);
    }
  };
  record(0.0, y0);

  State dense_state;
  std::size_t next = 1;
  int reported_percent = -1;
  double t = 0;
  while (next < n && !outside) {
    auto step = integrator.step();
    if (!step) {
      integrator.statistics(out.stats);
      return fail(step.error(), t);
    }
    t = step->t;
    out.steps.push_back({step->t, step->h, step->order});
    if (static_cast<long>(out.steps.size()) >= cfg.max_steps && t < cfg.duration) {
      integrator.statistics(out.stats);
      return fail("more than simulation.max_steps = " + std::to_string(cfg.max_steps) +
                      " internal steps were needed",
                  t);
    }
    if (cfg.divergence_deflection > 0) {
      if (auto d = integrator.dense(t, dense_state); !d) return fail(d.error(), t);
      if (std::string why = divergence(loop.plant().parameters(), cfg.divergence_deflection,
                                       dense_state.head<6>());
          !why.empty()) {
        integrator.statistics(out.stats);
        return fail(why, t);
      }
    }
    // At a stop the events come first: a sample at that very time shows what follows them.
    const bool at_stop = t == stop && t < cfg.duration;
    while (next < n && (sample_time(next) < t || (!at_stop && sample_time(next) <= t))) {
      const double ts = sample_time(next);
      if (auto d = integrator.dense(ts, dense_state); !d) return fail(d.error(), t);
      record(ts, dense_state);
      ++next;
    }
    if (at_stop) {
      State y;
      if (auto d = integrator.dense(t, y); !d) return fail(d.error(), t);
      const bool changed = events.handle(t, y);
      if (std::string fault = loop.controller.fault(); !fault.empty()) return fail(fault, t);
      while (next < n && sample_time(next) <= t) record(sample_time(next++), y);
      stop = events.next_after(t);
      ++out.stats.restarts;
      if (auto r = integrator.restart(stop, changed ? &y : nullptr); !r) return fail(r.error(), t);
    }
    const int percent = static_cast<int>(100 * t / cfg.duration);
    if (progress && percent != reported_percent) {
      reported_percent = percent;
      progress(t / cfg.duration);
    }
  }
  integrator.statistics(out.stats);
  out.envelope = envelope.outcome();
  out.stats.peak_applied[0] = loop.peak_applied[0];
  out.stats.peak_applied[1] = loop.peak_applied[1];
  out.stats.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

}  // namespace boomsim::sim
