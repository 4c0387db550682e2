// Tests server/outputs/report.cc: the page is self-contained, escapes what it shows, links a video
// with its first still as poster, sets several runs side by side, and shows a clamped-free run's
// sway and frequencies.
#include "server/outputs/report.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>

#include <gtest/gtest.h>

#include "render/png.h"
#include "server/outputs/manifest.h"
#include "server/outputs/metrics.h"
#include "sim/cantilever_modes.h"
#include "sim/controller.h"
#include "sim/simulate.h"
#include "tests/temp_folder.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;

using Folder = boomsim::testing::TempFolder;

ReportRun paper_run(const std::string& label, const std::function<void(Job&)>& change = {}) {
  Job job;
  job.scenario.solver.duration = 1;
  if (change) change(job);
  const auto simulated = sim::simulate(job.scenario);
  if (!simulated)
    ADD_FAILURE() << simulated.error().message << " at t = " << simulated.error().time_reached;
  const sim::Trajectory traj = simulated.value();
  RunRecord record{"(embedded paper job)",
                   "name = \"paper\"\n",
                   job,
                   {},
                   {},
                   {{"simulate", 0.001}},
                   traj.stats,
                   traj.method,
                   {},
                   {},
                   {}};
  return {label, job, compute_metrics(job, traj), manifest_header(record)};
}

TEST(Report, IsSelfContainedAndShowsTheMetrics) {
  Folder dir;
  const ReportRun run = paper_run("paper");
  const std::string html = render_report({run}, dir.path, {}).value();
  EXPECT_EQ(html.rfind("<!doctype html>", 0), 0u);
  EXPECT_NE(html.find(format_metric(run.metrics["settling_time"]["theta2"].get<double>())),
            std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_NE(html.find("No video in this run."), std::string::npos);
  EXPECT_NE(html.find("No figures were drawn"), std::string::npos);
}

TEST(Report, LinksTheVideoWithTheFirstStillAsPoster) {
  Folder dir;
  std::ofstream(dir.path / "video.mp4") << "not inspected by the report";
  const std::vector<std::uint8_t> rgb(4 * 4 * 3, 200);
  const auto png = *render::encode_png(rgb.data(), 4, 4, 72);
  for (const char* name : {"still_0.5.png", "still_0.png"}) {
    std::ofstream(dir.path / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  }
  const std::string html = render_report({paper_run("paper")}, dir.path, {}).value();
  EXPECT_NE(
      html.find(
          "<video controls preload=metadata src=\"video.mp4\" poster=\"data:image/png;base64,"),
      std::string::npos);
  EXPECT_NE(html.find("href=\"video.mp4\""), std::string::npos);
}

TEST(Report, ComparesRunsAndEscapesTheirNames) {
  Folder dir;
  const std::string html =
      render_report({paper_run("a"), paper_run("<b>&x")}, dir.path, {}).value();
  EXPECT_NE(html.find("Δ &lt;b&gt;&amp;x"), std::string::npos);
  EXPECT_EQ(html.find("<b>&x"), std::string::npos);
  EXPECT_NE(html.find("settling_time.theta2"), std::string::npos);
}

// The comparison leads with exactly the job keys that differ, then the key metrics with units
// and the change against the first run, better or worse; the rest is folded.
TEST(Report, AComparisonLeadsWithWhatDiffersAndTheKeyMetrics) {
  Folder dir;
  const std::string html =
      render_report({paper_run("base"), paper_run("heavier",
                                                  [](Job& j) {
                                                    j.name = "heavier";
                                                    j.scenario.vehicle.load = 200;
                                                    j.scenario.controller.c2 = 25;
                                                  })},
                    dir.path, {})
          .value();
  const std::size_t start = html.find("<table class=differs>");
  ASSERT_NE(start, std::string::npos);
  const std::string differs = html.substr(start, html.find("</table>", start) - start);
  std::vector<std::string> keys;
  for (std::size_t at = differs.find("<tr><td>"); at != std::string::npos;
       at = differs.find("<tr><td>", at + 1)) {
    const std::size_t from = at + 8;
    keys.push_back(differs.substr(from, differs.find("</td>", from) - from));
  }
  // Exactly the two keys changed (the controller's model is a separate key, left as it was).
  EXPECT_EQ(keys, (std::vector<std::string>{"controller.c2", "vehicle.load"}));
  EXPECT_NE(differs.find("<td>200</td>"), std::string::npos) << differs;
  EXPECT_LT(start, html.find("<table class=key>"));
  EXPECT_NE(html.find("θ₂ settling time</td><td>s</td>"), std::string::npos);
  EXPECT_TRUE(html.find(" better</td>") != std::string::npos ||
              html.find(" worse</td>") != std::string::npos);
  EXPECT_NE(html.find("<details><summary>All "), std::string::npos);
  // The same job twice: nothing differs.
  const std::string same = render_report({paper_run("a"), paper_run("b")}, dir.path, {}).value();
  EXPECT_NE(same.find("Nothing: the resolved jobs are the same"), std::string::npos);
}

TEST(Report, AFigureThatCannotBeReadIsAnErrorNamingIt) {
  Folder dir;
  // A folder where the figure should be: there, but not a file the report can inline.
  fs::create_directory(dir.path / "fig1_theta2_tracking.png");
  auto html = render_report({paper_run("paper")}, dir.path, {"fig1_theta2_tracking"});
  ASSERT_FALSE(html);
  EXPECT_NE(html.error().find("fig1_theta2_tracking.png"), std::string::npos) << html.error();
}

TEST(Report, AFigureThatIsALinkIsNotFollowed) {
  Folder dir;
  std::ofstream(dir.path / "secret") << "another user's file";
  fs::create_symlink(dir.path / "secret", dir.path / "fig2_theta2_error.png");
  auto html = render_report({paper_run("paper")}, dir.path, {"fig2_theta2_error"});
  ASSERT_FALSE(html);
  EXPECT_NE(html.error().find("fig2_theta2_error.png"), std::string::npos) << html.error();
}

TEST(Report, AFigureNotDrawnIsLeftOut) {
  Folder dir;
  auto html = render_report({paper_run("paper")}, dir.path, {"fig1_theta2_tracking"});
  ASSERT_TRUE(html) << html.error();
  EXPECT_NE(html->find("No figures were drawn"), std::string::npos);
}

// A job's values as written (0.35, not toml++'s 0.34999999999999998), and a base that is zero to
// the solver's resolution gets no relative change (it read "+1.1e+11 %"): "from ~0".
TEST(Report, AComparisonShowsValuesAsWrittenAndNoPercentOfAZeroBase) {
  Folder dir;
  ReportRun base = paper_run("base");
  ReportRun other = paper_run("other", [](Job& j) {
    j.scenario.vehicle.load = 0.35;
    j.scenario.controller.c1 = 0.1;
  });
  base.metrics["max_abs"]["theta2"] = 1e-13;  // below the noise floor (100 atol = 1e-8)
  other.metrics["max_abs"]["theta2"] = 0.011;
  const std::string html = render_report({base, other}, dir.path, {}).value();
  EXPECT_NE(html.find("<td>vehicle.load</td><td>"), std::string::npos);
  EXPECT_NE(html.find("<td>0.35</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>0.1</td>"), std::string::npos);
  EXPECT_EQ(html.find("0.34999"), std::string::npos);
  const std::size_t row = html.find("<td>θ₂ max |error|</td>");
  ASSERT_NE(row, std::string::npos);
  const std::string cells = html.substr(row, html.find("</tr>", row) - row);
  EXPECT_NE(cells.find("+0.011 (from ~0) worse"), std::string::npos) << cells;
  EXPECT_EQ(cells.find('%'), std::string::npos) << cells;
}

TEST(Report, NumbersArePrintedToFourSignificantDigits) {
  EXPECT_EQ(format_metric(0.290585), "0.2906");
  EXPECT_EQ(format_metric(4974320.36), "4.974e+06");
  EXPECT_EQ(format_metric(0), "0");
}

// With [vehicle.chassis] the cards show the smallest stability margin as metrics.json has it (in
// per cent of the total weight, when, over which line); without it there is no such card.
TEST(Report, AChassisRunShowsItsStabilityMarginAndARunWithoutOneNone) {
  Folder dir;
  const ReportRun run = paper_run("truck", [](Job& j) {
    j.scenario.chassis.mass = 6000;
    j.scenario.chassis.cog = {-0.8, -1.0};
    j.scenario.chassis.supports = {-2.2, 2.4};
  });
  const nlohmann::json& s = run.metrics["stability"];
  ASSERT_TRUE(s["applies"].get<bool>());
  const std::string html = render_report({run}, dir.path, {}).value();
  const std::string cards = html.substr(0, html.find("<h2>Tracking</h2>"));
  const std::string margin =
      "stability on the outriggers: smallest margin (of the total weight)</div><div class=v>" +
      format_metric(100 * s["min_margin"].get<double>()) +
      " % at t = " + format_metric(s["t"].get<double>()) + " s";
  EXPECT_NE(cards.find(margin), std::string::npos) << cards;
  EXPECT_NE(cards.find("tipping over the " + s["tipping_line"].get<std::string>() + " line"),
            std::string::npos);
  const ReportRun plain = paper_run("paper");
  EXPECT_FALSE(plain.metrics["stability"]["applies"].get<bool>());
  const std::string none = render_report({plain}, dir.path, {}).value();
  EXPECT_EQ(none.find("stability on the outriggers"), std::string::npos);
}

// Clamped-free booms under the paper's law, a quintic move ending at 2 s of 3: the platform
// sways. The headline cards give its peak and the residual after the move as metrics.json has
// them; pinned-pinned booms get no sway card. The frequencies section follows the manifest.
void clamped_move(Job& j) {
  j.scenario.vehicle.model = sim::ModelVariant::full;
  j.scenario.vehicle.modes = sim::ModeFamily::clamped_free;
  j.scenario.vehicle.damping = {0.01, 0.02};
  j.scenario.controller.model = j.scenario.vehicle;
  j.scenario.initial.x1.tail<4>() << 0.01, -0.001, 0.015, 0.0005;
  j.scenario.reference.set_kind(sim::ReferenceKind::quintic);
  std::get<sim::Quintic>(j.scenario.reference.form).start_time = 0.5;
  std::get<sim::Quintic>(j.scenario.reference.form).end_time = 2;
  j.scenario.solver.duration = 3;
}

TEST(Report, AClampedFreeRunHasTheSwayAmongItsCardsAndAPinnedPinnedOneNone) {
  Folder dir;
  const ReportRun run = paper_run("clamped", clamped_move);
  const nlohmann::json& sway = run.metrics["platform_sway"];
  ASSERT_TRUE(sway["applies"].get<bool>());
  ASSERT_EQ(sway["after"].size(), 1u);
  ASSERT_GT(sway["peak"].get<double>(), 1e-3);
  const std::string html = render_report({run}, dir.path, {}).value();
  const std::string cards = html.substr(0, html.find("<h2>Tracking</h2>"));
  const std::string peak =
      "peak platform sway (displacement from the rigid kinematics, static sag included)</div>"
      "<div class=v>" +
      format_metric(sway["peak"].get<double>()) + " m</div>";
  EXPECT_NE(cards.find(peak), std::string::npos) << cards;
  const nlohmann::json& after = sway["after"][0];
  const std::string residual = "platform sway after the last move (the move ends, " +
                               format_metric(after["from"].get<double>()) + " to " +
                               format_metric(after["until"].get<double>()) +
                               " s): largest distance from its mean</div><div class=v>" +
                               format_metric(after["residual"].get<double>()) + " m</div>";
  EXPECT_NE(cards.find(residual), std::string::npos) << cards;
  EXPECT_NE(html.find("<h2>Frequencies</h2>"), std::string::npos);
  const double f1 = run.provenance["frequencies"]["cantilever"]["boom1"]["f1_hz"].get<double>();
  EXPECT_NE(html.find("<td class=num>" + format_metric(f1) + "</td>"), std::string::npos);

  const std::string pinned = render_report({paper_run("paper")}, dir.path, {}).value();
  EXPECT_EQ(pinned.find("platform sway"), std::string::npos);
  EXPECT_NE(pinned.find("<h2>Frequencies</h2>"), std::string::npos);
  EXPECT_EQ(pinned.find("f₁ [Hz]"), std::string::npos);
}

// A comparison of a pinned-pinned run with a clamped-free one: its section on the sway gives the
// clamped-free run's peak, RMS, the residual after its move, its tip deflections and each boom's
// f1 as its metrics and manifest have them; for the pinned-pinned run "does not apply" with the
// reason, never a number, but its loop's lowest mode (which every run has). Two pinned-pinned
// runs get no such section.
TEST(Report, AComparisonShowsTheSwayOfAClampedFreeRunAndSaysItDoesNotApplyToAPinnedPinnedOne) {
  Folder dir;
  const ReportRun clamped = paper_run("clamped", clamped_move), pinned = paper_run("paper");
  const std::string html = render_report({pinned, clamped}, dir.path, {}).value();
  const std::size_t at = html.find("<h2>Platform sway and frequencies</h2>");
  ASSERT_NE(at, std::string::npos);
  const std::string section = html.substr(at, html.find("<details>", at) - at);
  const nlohmann::json& sway = clamped.metrics["platform_sway"];
  const nlohmann::json& f = clamped.provenance["frequencies"];
  const std::string na = "<td class=na title=\"" +
                         html_escape(pinned.metrics["platform_sway"]["why"].get<std::string>()) +
                         "\">does not apply</td>";
  const std::string na_f =
      "<td class=na title=\"" +
      html_escape(pinned.provenance["frequencies"]["cantilever"]["why"].get<std::string>()) +
      "\">does not apply</td>";
  const auto row = [&](const std::string& label, const std::string& pinned_cell, double v) {
    return "<tr><td>" + label + "</td><td>" +
           (label.find("frequency") != std::string::npos ? "Hz" : "m") + "</td>" + pinned_cell +
           "<td class=num>" + format_metric(v) + "</td></tr>";
  };
  for (const auto& [label, v] :
       {std::pair<std::string, double>{"peak platform sway (from the rigid kinematics, static sag "
                                       "included)",
                                       sway["peak"].get<double>()},
        {"RMS platform sway", sway["rms"].get<double>()},
        {"peak tip deflection, boom 1", sway["peak_tip_deflection"]["boom1"].get<double>()},
        {"peak tip deflection, boom 2", sway["peak_tip_deflection"]["boom2"].get<double>()}})
    EXPECT_NE(section.find(row(label, na, v)), std::string::npos) << label << "\n" << section;
  EXPECT_NE(section.find(row("boom 1's first cantilever frequency f₁ (tip mass m2 + load)", na_f,
                             f["cantilever"]["boom1"]["f1_hz"].get<double>())),
            std::string::npos)
      << section;
  const nlohmann::json& after = sway["after"][0];
  EXPECT_NE(section.find("title=\"the move ends, " + format_metric(after["from"].get<double>()) +
                         " to " + format_metric(after["until"].get<double>()) + " s\">" +
                         format_metric(after["residual"].get<double>()) + "</td></tr>"),
            std::string::npos)
      << section;
  const nlohmann::json& loop = pinned.provenance["frequencies"]["loop_modes"];
  ASSERT_TRUE(loop["valid"].get<bool>());
  EXPECT_NE(section.find(loop["modes"].empty()
                             ? std::string(">none lightly damped</td>")
                             : ">" + format_metric(loop["modes"][0]["frequency_hz"].get<double>()) +
                                   "</td>"),
            std::string::npos)
      << section;

  const std::string two = render_report({pinned, paper_run("again")}, dir.path, {}).value();
  EXPECT_EQ(two.find("Platform sway"), std::string::npos);
}

// Clamped-free booms with a payload step (150 -> 600 kg at 1 s): the manifest and the report
// give the cantilever frequencies from the step on, those of the new tip masses; boom 2's f1 as
// the frequency equation's root gives it, λ²/(2π l²) √(EI/ρ) with μ = 600/550.
TEST(Report, APayloadStepOnClampedFreeBoomsListsTheNewLoadsFrequencies) {
  Folder dir;
  const ReportRun run = paper_run("step", [](Job& j) {
    clamped_move(j);
    // Joints-only PD with torques and encoders at the pins (backstepping with all six forces and
    // its model at 150 kg diverges on these booms with 200 kg or more at the tip, step or not).
    sim::ControllerSettings& c = j.scenario.controller;
    c.kind = sim::ControllerKind::pd;
    c.actuation = sim::Actuation::joints;
    c.torque_map = sim::TorqueMap::pins;
    j.scenario.sensors.joint_angle = sim::JointAngle::root_tangent;
    sim::pd_gains(c, c.model, j.scenario.initial.x1.head<2>());
    j.scenario.disturbance.payload_steps = {{1.0, 600.0}};
  });
  const nlohmann::json& after =
      run.provenance["frequencies"]["cantilever"]["after_payload_steps"]["steps"];
  ASSERT_EQ(after.size(), 1u);
  const sim::VehicleParameters& p = run.job.scenario.vehicle;
  const double lambda = sim::cantilever_root(1, 600 / p.m2);
  const double f1 =
      lambda * lambda / (2 * std::numbers::pi * p.l2 * p.l2) * std::sqrt(p.EI2 / (p.m2 / p.l2));
  EXPECT_NEAR(after[0]["boom2"]["f1_hz"].get<double>(), f1, 1e-9 * f1);
  EXPECT_EQ(after[0]["boom1"]["tip_mass"].get<double>(), p.m2 + 600);
  const std::string html = render_report({run}, dir.path, {}).value();
  EXPECT_NE(html.find("<tr><td class=num>1</td><td class=num>600</td>"), std::string::npos);
  EXPECT_NE(html.find("<td class=num>" + format_metric(f1) + "</td>"), std::string::npos);
  EXPECT_EQ(render_report({paper_run("paper")}, dir.path, {}).value().find("after_payload"),
            std::string::npos);
}

// A platform path that starts on its path: the headline is the tracking of the path (no
// "not settled" cards), each waypoint's distance when due; a waypoint due after the run's end and
// a run shorter than the path's first second say that they were not measured.
TEST(Report, APathJobLeadsWithTheTrackingOfItsPath) {
  Folder dir;
  auto path_run = [](const std::string& duration) {
    const std::string text =
        "[reference]\nkind = \"platform-path\"\nwaypoints = [[4, 10], [4.5, 10.2], [5, 10.4]]\n"
        "[initial]\nplatform = [4, 10]\n[simulation]\nduration = " +
        duration + "\n";
    const Job job = parse_job(text, "job.toml").value();
    const sim::Trajectory traj = *sim::simulate(job.scenario);
    RunRecord record{"job.toml", text,        job, {}, {}, {{"simulate", 0.001}},
                     traj.stats, traj.method, {}};
    return ReportRun{"path", job, compute_metrics(job, traj), manifest_header(record)};
  };
  const ReportRun run = path_run("4");
  const nlohmann::json& pp = run.metrics["platform_path"];
  ASSERT_TRUE(pp["along_track"]["max_abs_after_first_second"].is_number());
  const std::string html = render_report({run}, dir.path, {}).value();
  const std::string cards = html.substr(0, html.find("<h2>Tracking</h2>"));
  EXPECT_EQ(cards.find("settling"), std::string::npos) << cards;
  EXPECT_EQ(cards.find("not settled"), std::string::npos) << cards;
  EXPECT_NE(
      cards.find("cross-track error (distance to the path), peak after the first "
                 "second</div><div class=v>" +
                 format_metric(pp["cross_track"]["max_abs_after_first_second"].get<double>()) +
                 " m"),
      std::string::npos)
      << cards;
  EXPECT_NE(
      cards.find(format_metric(pp["along_track"]["max_abs_after_first_second"].get<double>()) +
                 " m"),
      std::string::npos);
  ASSERT_EQ(pp["waypoints"].size(), 2u);
  ASSERT_TRUE(pp["waypoints"][0]["distance"].is_number());
  ASSERT_TRUE(pp["waypoints"][1]["distance"].is_null());  // due after 4 s
  EXPECT_NE(cards.find("(1 of 2 measured)"), std::string::npos) << cards;
  EXPECT_NE(
      cards.find("waypoint 2, due at " + format_metric(pp["waypoints"][1]["due_at"].get<double>()) +
                 " s: not measured"),
      std::string::npos)
      << cards;
  // Within the path's first second nothing after it is measured, and no waypoint is due.
  const ReportRun brief = path_run("0.5");
  EXPECT_TRUE(
      brief.metrics["platform_path"]["cross_track"]["max_abs_after_first_second"].is_null());
  const std::string short_cards = render_report({brief}, dir.path, {}).value();
  EXPECT_NE(short_cards.find("not measured: the run ends within the path's first second"),
            std::string::npos);
  EXPECT_NE(short_cards.find("not measured: the run ends before any is due"), std::string::npos);
  // A job without a path keeps its settling cards.
  const std::string paper = render_report({paper_run("paper")}, dir.path, {}).value();
  EXPECT_NE(paper.find("θ₂ settling time (2 % band)"), std::string::npos);
}

}  // namespace
}  // namespace boomsim::server
