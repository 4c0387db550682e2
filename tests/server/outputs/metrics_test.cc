// Tests server/outputs/metrics.cc against values computed here: from the samples directly, and from
// the analytic solution of the paper job's error dynamics.
#include "server/outputs/metrics.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>

#include "sim/model.h"
#include "sim/simulate.h"

namespace boomsim::server {
namespace {

struct Outcome {
  Job job;
  sim::Trajectory traj;
  nlohmann::json metrics;
};

Outcome run(const Job& job) {
  auto traj = sim::simulate(job.scenario);
  if (!traj) {  // a failure, not a crash
    ADD_FAILURE() << traj.error().message;
    return {job, {}, nlohmann::json::object()};
  }
  Outcome r{job, std::move(*traj), {}};
  r.metrics = compute_metrics(r.job, r.traj);
  return r;
}

// θ2's error for c1 = c2 = 20: z1(t) = e^{−20t} (cos t · z1(0) + sin t · z2(0)).
double analytic_theta2_error(double t) {
  const double z1 = 0.52, z2 = 20 * 0.52 - std::numbers::pi / 180;
  return std::exp(-20 * t) * (std::cos(t) * z1 + std::sin(t) * z2);
}

TEST(Metrics, PaperJobSettlingTimeMatchesTheAnalyticSolution) {
  const Outcome r = run(Job{});
  double last_outside = 0;
  for (double t = 0; t < 2; t += 1e-6) {
    if (std::abs(analytic_theta2_error(t)) > 0.02 * 0.52) last_outside = t;
  }
  // Samples every 10 ms, interpolated linearly across the band.
  EXPECT_NEAR(r.metrics["settling_time"]["theta2"].get<double>(), last_outside, 2e-3);
  EXPECT_GT(last_outside, 0.2);
  EXPECT_LT(r.metrics["overshoot_percent"]["theta2"].get<double>(), 1e-6);  // analytic: ~1e-27 %
  EXPECT_TRUE(r.metrics["overshoot_percent"]["theta1"].is_null());  // no initial error to overshoot
}

TEST(Metrics, ErrorStatisticsMatchTheSamples) {
  const Outcome r = run(Job{});
  double sum2 = 0, peak = 0;
  for (const sim::Sample& s : r.traj.samples) {
    const double e = s.x1[1] - s.r[1];
    sum2 += e * e;
    peak = std::max(peak, std::abs(e));
  }
  const double settle = r.metrics["settling_time"]["theta2"].get<double>();
  double after = 0;
  for (const sim::Sample& s : r.traj.samples) {
    if (s.t >= settle) after = std::max(after, std::abs(s.x1[1] - s.r[1]));
  }
  EXPECT_NEAR(r.metrics["rms"]["theta2"].get<double>(), std::sqrt(sum2 / r.traj.samples.size()),
              1e-15);
  EXPECT_EQ(r.metrics["max_abs"]["theta2"].get<double>(), peak);
  EXPECT_EQ(r.metrics["max_abs_after_settle"]["theta2"].get<double>(), after);
  EXPECT_LE(after, 0.02 * peak);
  const sim::Sample& last = r.traj.samples.back();
  EXPECT_EQ(r.metrics["final"]["theta2"].get<double>(), last.x1[1] - last.r[1]);
  EXPECT_EQ(r.metrics["final"]["platform"].get<double>(),
            (last.platform - last.platform_ref).norm());
  EXPECT_EQ(r.metrics["initial"]["theta2"].get<double>(), 0.52);
}

TEST(Metrics, PeaksOfDeflectionAndForceAreFound) {
  Job job;
  job.scenario.initial.x1[sim::kQ11] = 0.01;
  job.scenario.initial.x1[sim::kQ12] = -0.004;
  job.scenario.solver.duration = 1;
  const Outcome r = run(job);
  // Independent: a finer search along the boom.
  double best = 0, best_s = 0;
  const sim::VehicleParameters& p = r.traj.vehicle;
  for (const sim::Sample& s : r.traj.samples) {
    for (int i = 0; i <= 4000; ++i) {
      const double along = p.l1 * i / 4000.0;
      const double w = std::abs(s.x1[sim::kQ11] * std::sin(std::numbers::pi * along / p.l1) +
                                s.x1[sim::kQ12] * std::sin(2 * std::numbers::pi * along / p.l1));
      if (w > best) best = w, best_s = along;
    }
  }
  const nlohmann::json& d = r.metrics["peak_deflection"]["boom1"];
  EXPECT_NEAR(d["value"].get<double>(), best, 2e-4 * best);
  EXPECT_NEAR(d["at_s"].get<double>(), best_s, 0.05);
  double q2 = 0;
  for (const sim::Sample& s : r.traj.samples) q2 = std::max(q2, std::abs(s.Q[1]));
  EXPECT_EQ(r.metrics["peak_abs_Q"]["Q2"].get<double>(), q2);
  EXPECT_EQ(r.metrics["peak_joint_torque"]["Q2"].get<double>(), q2);
}

// Three outcomes, never "holds" where the run cannot show it: holds (the paper job, unequal
// gains), violated (the proof applies but a loose tolerance breaks the bound numerically), not
// applicable (joints-only actuation; a run that starts on the reference, V2(0) = 0, with and
// without model mismatch: the case that read "passed" before).
TEST(Metrics, TheLyapunovCheckHoldsIsViolatedOrDoesNotApplyAndSaysWhy) {
  const Outcome paper = run(Job{});
  const nlohmann::json& p = paper.metrics["lyapunov_check"];
  EXPECT_EQ(p["rate"].get<double>(), 40.0);
  EXPECT_TRUE(p["assumptions_hold"].get<bool>());
  EXPECT_EQ(p["outcome"], "holds");
  EXPECT_TRUE(p["passed"].get<bool>());
  EXPECT_TRUE(p["bound_defined"].get<bool>());

  Job unequal;
  unequal.scenario.controller.c1 = 5;
  unequal.scenario.controller.c2 = 1;
  unequal.scenario.solver.duration = 5;
  const Outcome r = run(unequal);
  EXPECT_EQ(r.metrics["lyapunov_check"]["rate"].get<double>(), 2.0);
  EXPECT_EQ(r.metrics["lyapunov_check"]["outcome"], "holds");

  Job loose;
  loose.scenario.solver.rtol = 0.05;
  loose.scenario.solver.atol = 0.05;
  loose.scenario.solver.duration = 2;
  loose.scenario.solver.method = sim::IntegrationMethod::bdf;
  const Outcome l = run(loose);
  const nlohmann::json& lc = l.metrics["lyapunov_check"];
  EXPECT_TRUE(lc["assumptions_hold"].get<bool>());
  EXPECT_EQ(lc["outcome"], "violated") << lc.dump();
  EXPECT_FALSE(lc["passed"].get<bool>());
  EXPECT_GT(lc["worst_violation"].get<double>(), 1e-3);
  EXPECT_NE(lc["why"].get<std::string>().find("at t = "), std::string::npos);

  Job joints;
  joints.scenario.controller.actuation = sim::Actuation::joints;
  joints.scenario.initial.x1[sim::kQ11] = 0.01;
  joints.scenario.solver.duration = 1;
  const Outcome j = run(joints);
  const nlohmann::json& jc = j.metrics["lyapunov_check"];
  EXPECT_FALSE(jc["assumptions_hold"].get<bool>());
  EXPECT_EQ(jc["outcome"], "not applicable");
  EXPECT_TRUE(jc["passed"].is_null());
  EXPECT_NE(jc["why"].get<std::string>().find("joints-only"), std::string::npos);
  EXPECT_GT(jc["worst_violation"].get<double>(), 1e-3) << "reported, though it decides nothing";

  // On the reference at t = 0: z1 = z2 = 0.
  Job on_reference;
  on_reference.scenario.initial.x1 << 2 * std::numbers::pi / 3, 0, 0, 0, 0, 0;
  on_reference.scenario.initial.x2 << 0, std::numbers::pi / 180, 0, 0, 0, 0;
  on_reference.scenario.solver.duration = 2;
  const nlohmann::json z = run(on_reference).metrics["lyapunov_check"];
  EXPECT_TRUE(z["assumptions_hold"].get<bool>());
  EXPECT_EQ(z["initial"].get<double>(), 0.0);
  EXPECT_EQ(z["outcome"], "not applicable");
  EXPECT_FALSE(z["bound_defined"].get<bool>());
  EXPECT_NE(z["why"].get<std::string>().find("V2(0) = 0"), std::string::npos);

  Job mismatched = on_reference;
  mismatched.scenario.vehicle.load = 200;  // the controller keeps 150 kg
  mismatched.scenario.controller.actuation = sim::Actuation::joints;
  const nlohmann::json m = run(mismatched).metrics["lyapunov_check"];
  EXPECT_EQ(m["outcome"], "not applicable");
  EXPECT_GT(m["peak"].get<double>(), 0.0);  // V2 grew from 0: never "holds"
  EXPECT_NE(m["why"].get<std::string>().find("model differs"), std::string::npos);
}

// An error that never settles has no settling time (null and why), never the run's duration.
TEST(Metrics, AnErrorThatDoesNotSettleWithinTheRunHasNoSettlingTime) {
  Job joints;
  joints.scenario.controller.actuation = sim::Actuation::joints;
  joints.scenario.initial.x1[sim::kQ11] = 0.01;  // rings undamped through the run
  joints.scenario.solver.duration = 2;
  const Outcome j = run(joints);
  EXPECT_TRUE(j.metrics["settling_time"]["q11"].is_null()) << j.metrics["settling_time"].dump();
  EXPECT_TRUE(j.metrics["max_abs_after_settle"]["q11"].is_null());
  EXPECT_NE(why_null(j.metrics, "settling_time.q11").find("not settled within the run"),
            std::string::npos);
  // The paper job's θ2 settles in a fraction of a second: a number, no reason.
  const Outcome paper = run(Job{});
  EXPECT_LT(paper.metrics["settling_time"]["theta2"].get<double>(), 1.0);
  EXPECT_TRUE(why_null(paper.metrics, "settling_time.theta2").empty());
  // The rule: settled only with at least 10 % of the run in the band after the last exit. With
  // c1 = c2 = 1 the error decays as e^{-t}: it enters the 2 % band for good near t = 4 s.
  Job slow;
  slow.scenario.controller.c1 = 1;
  slow.scenario.controller.c2 = 1;
  slow.scenario.solver.duration = 12;
  const double settle = run(slow).metrics["settling_time"]["theta2"].get<double>();
  EXPECT_GT(settle, 2.0);
  EXPECT_LT(settle, 6.0);
  slow.scenario.solver.duration = settle / 0.95;  // 5 % of the run left after it: not settled
  EXPECT_TRUE(run(slow).metrics["settling_time"]["theta2"].is_null());
  slow.scenario.solver.duration = settle / 0.85;  // 15 % left: settled, at the same time
  EXPECT_NEAR(run(slow).metrics["settling_time"]["theta2"].get<double>(), settle, 1e-6);
}

TEST(Metrics, EnergyDriftIsMeasuredOnlyWhereTheModelConservesEnergy) {
  EXPECT_FALSE(run(Job{}).metrics["energy_drift"]["applies"].get<bool>());
  Job free;
  free.scenario.vehicle.model = sim::ModelVariant::full;
  free.scenario.controller.model = free.scenario.vehicle;
  free.scenario.controller.kind = sim::ControllerKind::none;
  free.scenario.initial.x2[sim::kQ21] = 0.05;
  free.scenario.solver.duration = 1;
  free.scenario.solver.method = sim::IntegrationMethod::adams;
  const Outcome r = run(free);
  ASSERT_TRUE(r.metrics["energy_drift"]["applies"].get<bool>());
  double worst = 0;
  const double e0 = r.traj.samples.front().energy;
  for (const sim::Sample& s : r.traj.samples) worst = std::max(worst, std::abs(s.energy - e0));
  EXPECT_DOUBLE_EQ(r.metrics["energy_drift"]["relative"].get<double>(), worst / std::abs(e0));
  EXPECT_LT(worst / std::abs(e0), 1e-6);
}

// The anchor a Markdown heading gets: lower case, punctuation dropped, spaces as '-'.
std::string heading_anchor(const std::string& heading) {
  std::string out;
  for (unsigned char c : heading) {
    if (std::isalnum(c))
      out += static_cast<char>(std::tolower(c));
    else if (c == ' ' || c == '-')
      out += '-';
    else if (c >= 0x80)
      out += static_cast<char>(c);  // keep non-ASCII letters
  }
  return out;
}

// Every "doc" a check carries names a file of this repository and one of its headings.
TEST(Metrics, ChecksLinkToSectionsThatExistInTheRepository) {
  const auto metrics = run(Job{}).metrics;
  for (const char* check : {"lyapunov_check", "energy_drift"}) {
    const std::string doc = metrics[check]["doc"].get<std::string>();
    const std::size_t hash = doc.find('#');
    ASSERT_NE(hash, std::string::npos) << doc;
    std::ifstream in(std::string(BOOMSIM_SOURCE_DIR) + "/" + doc.substr(0, hash));
    ASSERT_TRUE(in) << doc << " is not in the repository";
    bool found = false;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("#", 0) == 0) {
        found |= heading_anchor(line.substr(line.find(' ') + 1)) == doc.substr(hash + 1);
      }
    }
    EXPECT_TRUE(found) << doc << ": no such heading";
  }
}

TEST(Metrics, FlattenGivesDottedPaths) {
  const auto flat = flatten_metrics(run(Job{}).metrics);
  ASSERT_TRUE(flat.count("settling_time.theta2"));
  ASSERT_TRUE(flat.count("lyapunov_check.passed"));
  ASSERT_TRUE(flat.count("peak_deflection.boom2.value"));
  EXPECT_TRUE(flat.at("lyapunov_check.passed").is_boolean());
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

TEST(Metrics, AnActiveLimitMakesTheLyapunovCheckNotApplicableAndSaysWhere) {
  Job job;
  job.scenario.solver.duration = 2;
  job.scenario.actuators.torque_limit = {1e9, 1e9};  // never reached: the proof still applies
  EXPECT_EQ(run(job).metrics["lyapunov_check"]["outcome"], "holds");
  job.scenario.actuators.torque_limit = {1e9, 2e5};  // the start asks for 5e6 N m on Q2
  // which bends boom 2 past 10 % of its length (the modal forces are not limited): off.
  job.scenario.solver.divergence_deflection = 0;
  const Outcome r = run(job);
  const nlohmann::json& ly = r.metrics["lyapunov_check"];
  EXPECT_EQ(ly["outcome"], "not applicable");
  EXPECT_EQ(ly["assumptions_hold"], false);
  const std::string why = ly["why"];
  EXPECT_NE(why.find("the torque limit was active from t = 0 s"), std::string::npos) << why;
  // The fraction it names is the metric's, from the samples.
  const nlohmann::json& q2 = r.metrics["actuators"]["Q2"];
  std::size_t saturated = 0;
  for (const sim::Sample& s : r.traj.samples) saturated += std::abs(s.Q_cmd[1]) > 2e5;
  EXPECT_DOUBLE_EQ(q2["saturated_fraction"].get<double>(),
                   static_cast<double>(saturated) / r.traj.samples.size());
  EXPECT_EQ(q2["peak_applied"].get<double>(), 2e5);
  EXPECT_GT(q2["peak_commanded"].get<double>(), 2e5);
  EXPECT_EQ(r.metrics["actuators"]["Q1"]["saturated_fraction"].get<double>(), 0.0);
}

TEST(Metrics, APayloadStepsResponseHasItsPeakOffsetAndRecoveryTime) {
  Job job;
  job.scenario.solver.duration = 6;
  job.scenario.disturbance.payload_steps = {{2.0, 260.0}};
  const Outcome r = run(job);
  const nlohmann::json& e = r.metrics["disturbance_response"]["payload_step_1"];
  // Measured here from the samples: the platform error less its value at the step.
  double peak = 0, final_value = 0;
  Eigen::Vector2d at_step = Eigen::Vector2d::Zero();
  bool started = false;
  for (const sim::Sample& s : r.traj.samples) {
    if (s.t < 2.0) continue;
    const Eigen::Vector2d err = s.platform - s.platform_ref;
    if (!started) at_step = err, started = true;
    peak = std::max(peak, (err - at_step).norm());
    final_value = (err - at_step).norm();
  }
  EXPECT_DOUBLE_EQ(e["peak_excursion"].get<double>(), peak);
  EXPECT_DOUBLE_EQ(e["final_offset"].get<double>(), final_value);
  EXPECT_GT(peak, 1e-3);
  ASSERT_TRUE(e["recovery_time"].is_number()) << e.dump();
  // The law's error dynamics settle in about 0.3 s (c1 = c2 = 20).
  EXPECT_GT(e["recovery_time"].get<double>(), 0.05);
  EXPECT_LT(e["recovery_time"].get<double>(), 1.0);
  EXPECT_EQ(r.metrics["lyapunov_check"]["outcome"], "not applicable");
}

}  // namespace
}  // namespace boomsim::server

namespace boomsim::server {
namespace {

// The sway metrics of a trajectory whose sway is known in closed form: a static sag of 0.1 m and,
// after a quintic move ends at t = 2 s, a ring of 0.01 m at 1 Hz (whole periods to t = 6 s), so
// that the residual after the move is the ring's amplitude (its mean is the sag) and the peak
// the sag and ring together; pinned-pinned booms say the platform does not sway.
TEST(Metrics, PlatformSwayIsItsPeakRmsAndTheResidualAfterEachMove) {
  Job job;
  job.scenario.vehicle.model = sim::ModelVariant::full;
  job.scenario.vehicle.modes = sim::ModeFamily::clamped_free;
  job.scenario.reference.set_kind(sim::ReferenceKind::quintic);
  std::get<sim::Quintic>(job.scenario.reference.form).end_time = 2;
  sim::Trajectory traj;
  for (int k = 0; k <= 6000; ++k) {
    sim::Sample x;
    x.t = k * 1e-3;
    x.sway = {x.t >= 2 ? 0.01 * std::cos(2 * std::numbers::pi * x.t) : 0, -0.1};
    x.tip = {0.02, -0.1};
    traj.samples.push_back(x);
  }
  const nlohmann::json m = compute_metrics(job, traj)["platform_sway"];
  ASSERT_TRUE(m["applies"].get<bool>()) << m.dump();
  EXPECT_NEAR(m["peak"].get<double>(), std::hypot(0.01, 0.1), 1e-12);
  EXPECT_NEAR(m["peak_tip_deflection"]["boom2"].get<double>(), 0.1, 1e-15);
  ASSERT_EQ(m["after"].size(), 1u);
  EXPECT_EQ(m["after"][0]["event"], "the move ends");
  EXPECT_NEAR(m["after"][0]["residual"].get<double>(), 0.01, 2e-5);  // the mean over 4 periods
  EXPECT_NEAR(m["after"][0]["mean"][1].get<double>(), -0.1, 1e-12);
  job.scenario.vehicle.modes = sim::ModeFamily::pinned_pinned;
  EXPECT_FALSE(compute_metrics(job, traj)["platform_sway"]["applies"].get<bool>());
}

}  // namespace
}  // namespace boomsim::server
