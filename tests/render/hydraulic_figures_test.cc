// Tests render/hydraulic_figures.cc: the hydraulics set's four figures of a hydraulic run, each
// spanning its data and its limits (the relief, full opening, the valve's speeds K √(p_S − p_T) / A
// worked out here, the stroke); a run without cylinders says so in every title and draws no curve;
// a run without cylinders beside one with them is named in the titles.
#include "render/hydraulic_figures.h"

#include <cmath>
#include <map>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "render/figures.h"

namespace boomsim::render {
namespace {

// A hand-made hydraulic run: pressures, spools, speeds and lengths as sines of known extremes.
struct HydraulicRun {
  sim::Trajectory trajectory;
  sim::ActuatorSettings actuators;
  HydraulicRun() {
    actuators.kind = sim::ActuatorKind::hydraulic;
    actuators.hydraulic.cylinders[0] = {{0.8, -0.6}, {2.5, -0.35}, 0.16, 0.09, {2.4, 4.0}};
    actuators.hydraulic.cylinders[1] = {{-1.2, 0.4}, {1.0, 0.35}, 0.125, 0.07, {1.4, 2.6}};
    for (int i = 0; i <= 200; ++i) {
      sim::Sample s;
      s.t = 0.05 * i;
      const double w = std::sin(0.6 * s.t);
      s.hydraulic.pressures << 12e6 + 6e6 * w, 8e6 - 5e6 * w, 15e6 + 3e6 * w, 5e6 + 2e6 * w;
      s.hydraulic.spool = {0.8 * w, -0.3 * w};
      s.hydraulic.speed = {0.02 * w, 0.05 * w};
      s.hydraulic.length = {3.0 + 0.5 * w, 2.0 - 0.3 * w};
      trajectory.samples.push_back(s);
    }
  }
  FigureRun run(const std::string& label) const {
    FigureRun r{label, &trajectory, 20, 20};
    r.actuators = &actuators;
    return r;
  }
};

struct Drawn {
  std::map<std::string, std::string> files;
  std::map<std::string, PlotArea> areas;
};

Drawn draw(const std::vector<FigureRun>& runs) {
  FigureSpec spec;
  spec.sets = {"hydraulics"};
  Drawn out;
  auto sink = [&](const std::string& name,
                  std::span<const std::uint8_t> bytes) -> tl::expected<void, std::string> {
    out.files[name].assign(bytes.begin(), bytes.end());
    return {};
  };
  auto figures = draw_figures(runs, spec, sink);
  EXPECT_TRUE(figures) << figures.error();
  if (figures)
    for (const DrawnFigure& f : *figures) out.areas[f.name] = f.area;
  return out;
}

const std::vector<std::string> kNames = {"hydraulics_pressures", "hydraulics_spools",
                                         "hydraulics_speeds", "hydraulics_lengths"};

TEST(HydraulicFigures, FourFiguresSpanTheirDataAndTheLimits) {
  FigureSpec spec;
  spec.sets = {"hydraulics"};
  EXPECT_EQ(figure_names(spec), kNames);
  const HydraulicRun h;
  const Drawn d = draw({h.run("hyd")});
  for (const std::string& name : kNames) {
    ASSERT_TRUE(d.files.count(name + ".png")) << name;
    ASSERT_TRUE(d.files.count(name + ".svg")) << name;
    const std::string& png = d.files.at(name + ".png");
    const cv::Mat img =
        cv::imdecode(std::vector<std::uint8_t>(png.begin(), png.end()), cv::IMREAD_COLOR);
    EXPECT_EQ(img.cols, 1600) << name;
    EXPECT_EQ(d.files.at(name + ".svg").find("no cylinders"), std::string::npos) << name;
  }
  const PlotArea& p = d.areas.at("hydraulics_pressures");  // MPa: 3 to 18 MPa, the relief 28
  EXPECT_LE(p.y_min, 3.0);
  EXPECT_GE(p.y_max, 28.0);
  EXPECT_LT(p.y_max, 40.0);
  const PlotArea& u = d.areas.at("hydraulics_spools");
  EXPECT_LE(u.y_min, -1.0);
  EXPECT_GE(u.y_max, 1.0);
  // Q_n / √Δp_n · √(p_S − p_T) over the cap side (extending) and the annulus (retracting).
  const double flow = 1.6667e-3 / std::sqrt(3.5e6) * std::sqrt(25e6);
  const double cap2 = std::numbers::pi / 4 * 0.125 * 0.125;
  const double annulus1 = std::numbers::pi / 4 * (0.16 * 0.16 - 0.09 * 0.09);
  const PlotArea& v = d.areas.at("hydraulics_speeds");
  EXPECT_GE(v.y_max, flow / cap2);  // 0.363 m/s, cylinder 2 extending
  EXPECT_LE(v.y_min, -flow / annulus1);
  const PlotArea& l = d.areas.at("hydraulics_lengths");
  EXPECT_LE(l.y_min, 1.4);
  EXPECT_GE(l.y_max, 4.0);
  const std::string svg = d.files.at("hydraulics_pressures.svg");
  for (const char* text : {"p_{1A}", "p_{2B}", "relief 28 MPa", "time t [s]"})
    EXPECT_NE(svg.find(text), std::string::npos) << text;
}

TEST(HydraulicFigures, ARunWithoutCylindersSaysSoAndIsNamedBesideOneWithThem) {
  const HydraulicRun h;
  sim::ActuatorSettings torque;
  FigureRun plain{"plain", &h.trajectory, 20, 20};
  plain.actuators = &torque;
  const Drawn alone = draw({plain});
  const Drawn mixed = draw({h.run("hyd"), plain});
  for (const std::string& name : kNames) {
    EXPECT_NE(alone.files.at(name + ".svg").find("no cylinders in this run"), std::string::npos)
        << name;
    EXPECT_NE(mixed.files.at(name + ".svg").find("(no cylinders: plain)"), std::string::npos)
        << name;
  }
  // The empty figure spans the run's time, with no curve to set its limits.
  EXPECT_GE(alone.areas.at("hydraulics_pressures").x_max, 10.0);
}

}  // namespace
}  // namespace boomsim::render
