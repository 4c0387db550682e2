// Tests render/figures.cc and render/plot.cc: every figure in every format, decodable, of the
// requested size, not blank; curves where the data say; byte-identical PNGs on redraw, drawn by
// one call or by several at once.
#include "render/figures.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <tinyxml2.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/plot.h"
#include "render/png.h"
#include "sim/simulate.h"

namespace boomsim::render {
namespace {

using Files = std::map<std::string, std::vector<std::uint8_t>>;

const sim::Trajectory& paper_trajectory() {
  static const sim::Trajectory traj = *sim::simulate(sim::Scenario{});
  return traj;
}

struct Drawn {
  Files files;
  std::vector<DrawnFigure> figures;
};

Drawn draw(const std::vector<FigureRun>& runs, const FigureSpec& spec) {
  Drawn out;
  auto sink = [&](const std::string& name,
                  std::span<const std::uint8_t> bytes) -> tl::expected<void, std::string> {
    out.files[name].assign(bytes.begin(), bytes.end());
    return {};
  };
  auto figures = draw_figures(runs, spec, sink);
  EXPECT_TRUE(figures) << figures.error();
  if (figures) out.figures = *figures;
  return out;
}

Drawn draw_paper(const FigureSpec& spec = {}) {
  return draw({{"paper", &paper_trajectory(), 20, 20}}, spec);
}

cv::Mat decode(const std::vector<std::uint8_t>& png) {
  return cv::imdecode(png, cv::IMREAD_COLOR);
}

// Pixels within `radius` of (col, row) whose colour is within 60 of `bgr` (anti-aliasing blends).
int pixels_near(const cv::Mat& img, double col, double row, int radius, cv::Vec3b bgr) {
  int n = 0;
  for (int r = static_cast<int>(row) - radius; r <= static_cast<int>(row) + radius; ++r) {
    for (int c = static_cast<int>(col) - radius; c <= static_cast<int>(col) + radius; ++c) {
      if (r < 0 || c < 0 || r >= img.rows || c >= img.cols) continue;
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      if (std::abs(p[0] - bgr[0]) + std::abs(p[1] - bgr[1]) + std::abs(p[2] - bgr[2]) < 60) ++n;
    }
  }
  return n;
}

const cv::Vec3b kRunBlue(0xb2, 0x72, 0x00);  // palette()[0] = 0072b2, as BGR
const cv::Vec3b kBlack(0, 0, 0);

TEST(Figures, ThePaperSetHasSixFiguresInBothFormats) {
  const FigureSpec spec;
  const std::vector<std::string> names = figure_names(spec);
  ASSERT_EQ(names, (std::vector<std::string>{"fig1_theta2_tracking", "fig2_theta2_error",
                                             "fig3_platform_path", "fig4_platform_x_error",
                                             "fig5_q11", "fig6_Q2"}));
  const Drawn d = draw_paper(spec);
  for (const std::string& name : names) {
    ASSERT_TRUE(d.files.count(name + ".png")) << name;
    ASSERT_TRUE(d.files.count(name + ".svg")) << name;
    const cv::Mat img = decode(d.files.at(name + ".png"));
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_EQ(img.cols, 1600);
    EXPECT_EQ(img.rows, 1000);
    EXPECT_EQ(png_dpi(d.files.at(name + ".png")), 200);
    cv::Mat gray, ink;
    cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
    cv::threshold(gray, ink, 128, 255, cv::THRESH_BINARY_INV);
    const double inked = cv::countNonZero(ink) / static_cast<double>(img.total());
    EXPECT_GT(inked, 0.005) << name << " is blank";
    EXPECT_LT(inked, 0.5) << name << " is mostly ink";
    EXPECT_GT(pixels_near(img, img.cols / 2.0, img.rows / 2.0, 800, kRunBlue), 200)
        << name << ": the run's curve is missing";
  }
}

TEST(Figures, SvgIsXmlWithTheAxisLabels) {
  const Drawn d = draw_paper();
  const std::map<std::string, std::vector<std::string>> expected = {
      {"fig1_theta2_tracking", {"time t [s]", "\\theta_2 [rad]", "r_2 (reference)"}},
      {"fig3_platform_path", {"x [m]", "y [m]"}},
      {"fig6_Q2", {"Q_2 [N m]"}},
  };
  for (const auto& [name, labels] : expected) {
    const auto& bytes = d.files.at(name + ".svg");
    tinyxml2::XMLDocument doc;
    ASSERT_EQ(doc.Parse(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
              tinyxml2::XML_SUCCESS)
        << name;
    const tinyxml2::XMLElement* svg = doc.FirstChildElement("svg");
    ASSERT_NE(svg, nullptr);
    EXPECT_STREQ(svg->Attribute("width"), "1600");
    EXPECT_STREQ(svg->Attribute("height"), "1000");
    ASSERT_NE(svg->FirstChildElement("desc"), nullptr);
    const std::string desc = svg->FirstChildElement("desc")->GetText();
    for (const std::string& label : labels) {
      EXPECT_NE(desc.find(label), std::string::npos) << name << ": " << desc;
    }
    EXPECT_NE(svg->FirstChildElement("g"), nullptr) << name << " draws nothing";
  }
}

// The plot area and limits say where data go; the curve's pixels must be there.
TEST(Figures, CurvesAreWhereTheDataSay) {
  const Drawn d = draw_paper();
  const DrawnFigure& fig1 = d.figures.at(0);
  ASSERT_EQ(fig1.name, "fig1_theta2_tracking");
  const PlotArea& a = fig1.area;
  const cv::Mat img = decode(d.files.at("fig1_theta2_tracking.png"));
  auto col = [&](double t) {
    return a.left + (t - a.x_min) / (a.x_max - a.x_min) * (a.right - a.left);
  };
  auto row = [&](double y) {
    return a.bottom - (y - a.y_min) / (a.y_max - a.y_min) * (a.bottom - a.top);
  };
  // The reference ramp ends at t = 20 s, r2 = 20π/180; at 10 s it is at 10π/180.
  for (double t : {20.0, 10.0, 5.0}) {
    const double r2 = std::numbers::pi * t / 180;
    EXPECT_GT(pixels_near(img, col(t) - (t == 20 ? 3 : 0), row(r2), 4, kRunBlue) +
                  pixels_near(img, col(t) - (t == 20 ? 3 : 0), row(r2), 4, kBlack),
              4)
        << "t = " << t;
    // Well away from the curve there is none of it.
    EXPECT_EQ(pixels_near(img, col(t), row(r2 + 0.15), 4, kRunBlue), 0) << "t = " << t;
  }
  // θ2 starts at 0.52 rad.
  EXPECT_GT(pixels_near(img, col(0) + 3, row(0.52), 5, kRunBlue), 2);
  EXPECT_NEAR(a.x_min, 0.0, 1e-12);
  EXPECT_NEAR(a.x_max, 20.0, 1e-12);
}

// Legends cover no data: for every curve of the paper figures and of V2, no sample lands in the
// legend's box (Fig. 1's plateau and energy_lyapunov were covered when legends sat top right).
TEST(Figures, LegendsCoverNoData) {
  FigureSpec spec;
  spec.sets = {"paper", "energy"};
  const Drawn d = draw_paper(spec);
  const sim::Trajectory& traj = paper_trajectory();
  using Value = std::function<double(const sim::Sample&)>;
  const std::map<std::string, std::vector<Value>> curves = {
      {"fig1_theta2_tracking",
       {[](const sim::Sample& x) { return x.x1[1]; }, [](const sim::Sample& x) { return x.r[1]; }}},
      {"fig2_theta2_error", {[](const sim::Sample& x) { return x.x1[1] - x.r[1]; }}},
      {"fig4_platform_x_error",
       {[](const sim::Sample& x) { return x.platform.x() - x.platform_ref.x(); }}},
      {"energy_lyapunov",
       {[](const sim::Sample& x) { return x.lyapunov; },
        [&](const sim::Sample& x) { return traj.samples.front().lyapunov * std::exp(-40 * x.t); }}},
  };
  int checked = 0;
  for (const DrawnFigure& f : d.figures) {
    const auto it = curves.find(f.name);
    if (it == curves.end()) continue;
    const PlotArea& a = f.area;
    const bool log = f.name == "energy_lyapunov";
    const auto [l, r, t, b] = a.legend;
    if (r <= l) continue;  // no legend (a single curve)
    ++checked;
    for (const Value& value : it->second) {
      for (const sim::Sample& x : traj.samples) {
        const double y = value(x);
        if (log && !(y > a.y_min)) continue;  // below the axis: not drawn
        const double col = a.left + (x.t - a.x_min) / (a.x_max - a.x_min) * (a.right - a.left);
        const double fy = log ? std::log10(y / a.y_min) / std::log10(a.y_max / a.y_min)
                              : (y - a.y_min) / (a.y_max - a.y_min);
        const double row = a.bottom - fy * (a.bottom - a.top);
        ASSERT_FALSE(col >= l && col <= r && row >= t && row <= b)
            << f.name << ": the legend covers the curve at t = " << x.t;
      }
    }
  }
  EXPECT_EQ(checked, 2);  // fig1 (θ2 and r2) and energy_lyapunov (V2 and its bound)
}

TEST(Figures, ThePathFigureHasEqualScales) {
  const Drawn d = draw_paper();
  const PlotArea& a = d.figures.at(2).area;
  const double metres_per_px_x = (a.x_max - a.x_min) / (a.right - a.left);
  const double metres_per_px_y = (a.y_max - a.y_min) / (a.bottom - a.top);
  EXPECT_NEAR(metres_per_px_x / metres_per_px_y, 1.0, 0.01);
}

// Log axes both ways (the work-precision diagram): the curve's pixels are where the decades say,
// and an automatic legend takes a corner the curves leave free, never the one they cross.
TEST(Plotter, LogAxesAndAnAutomaticLegendThatCoversNoCurve) {
  PlotSpec spec;
  spec.x = {"wall time [ms]", true};
  spec.y = {"error", true};
  Curve a{{1, 10, 100, 1000}, {1e-2, 1e-4, 1e-6, 1e-8}, "a", palette()[0]};
  Curve b{{2, 20, 200, 2000}, {1e-2, 1e-4, 1e-6, 1e-8}, "b", palette()[1]};
  spec.curves = {a, b};
  // Both run from top left to bottom right: top right and bottom left are free; the first free
  // in the order tried is top right.
  Plotter plotter(Canvas{1600, 1000, 200});
  PlotArea area = plotter.draw(spec);
  auto png = plotter.png();
  ASSERT_TRUE(png);
  const cv::Mat img = decode(*png);
  const auto col = [&](double x) {
    return area.left + std::log10(x / area.x_min) / std::log10(area.x_max / area.x_min) *
                           (area.right - area.left);
  };
  const auto row = [&](double y) {
    return area.bottom - std::log10(y / area.y_min) / std::log10(area.y_max / area.y_min) *
                             (area.bottom - area.top);
  };
  EXPECT_EQ(area.x_min, 1);
  EXPECT_EQ(area.x_max, 1e4);  // whole decades
  EXPECT_GT(pixels_near(img, col(10), row(1e-4), 4, kRunBlue), 2);
  EXPECT_GT(pixels_near(img, col(std::sqrt(10.0 * 100)), row(1e-5), 4, kRunBlue), 2);
  const auto [l, r, t, bottom] = area.legend;
  EXPECT_GT(r, l);
  EXPECT_GT(l, 0.5 * (area.left + area.right));       // the right half
  EXPECT_LT(bottom, 0.5 * (area.top + area.bottom));  // the top half
  // Nothing of either curve inside the legend's box.
  for (const Curve* c : {&a, &b}) {
    for (std::size_t i = 0; i + 1 < c->x.size(); ++i) {
      for (int k = 0; k <= 16; ++k) {
        const double x = c->x[i] * std::pow(c->x[i + 1] / c->x[i], k / 16.0);
        const double y = c->y[i] * std::pow(c->y[i + 1] / c->y[i], k / 16.0);
        EXPECT_FALSE(col(x) >= l && col(x) <= r && row(y) >= t && row(y) <= bottom)
            << c->label << " at " << x;
      }
    }
  }
  // A curve through the top right sends the legend elsewhere (top left is tried next).
  spec.curves.push_back({{100, 10000}, {1e-2, 1e-3}, "c", palette()[2]});
  area = plotter.draw(spec);
  EXPECT_LT(area.legend[1], 0.5 * (area.left + area.right));
  // Curves through all four corners: the y range grows by decades below the data, and the legend
  // sits there, over none of them.
  spec.curves = {{{1, 1e4}, {1e-8, 1e-2}, "up", palette()[0]},
                 {{1, 1e4}, {1e-2, 1e-8}, "down", palette()[1]}};
  area = plotter.draw(spec);
  EXPECT_LT(area.y_min, 1e-8);
  const double box_top = area.legend[2];
  EXPECT_GT(box_top, row(1e-8));  // the whole box is below the lowest data (rows grow downwards)
}

TEST(Figures, RedrawingGivesIdenticalBytes) {
  const Drawn a = draw_paper(), b = draw_paper();
  ASSERT_EQ(a.files.size(), b.files.size());
  for (const auto& [name, bytes] : a.files) EXPECT_TRUE(bytes == b.files.at(name)) << name;
}

// MathGL keeps process-wide state between its graphs (render/plot.h): calls drawing at once on
// several threads (a study's workers do) take turns in it and give the bytes of one call alone,
// each figure in the catalogue's order. Without the turn, 4 threads of 3 rounds gave an empty SVG
// or differing PNG bytes in most runs of this test.
TEST(Figures, CallsDrawingAtOnceGiveTheBytesOfOneCallAlone) {
  FigureSpec spec;
  spec.sets = {"paper", "energy", "solver"};
  const Drawn alone = draw({{"paper", &paper_trajectory(), 20, 20}}, spec);
  constexpr int kThreads = 4, kRounds = 3;
  std::vector<Drawn> at_once(kThreads * kRounds);
  {
    std::vector<std::jthread> threads;
    for (int t = 0; t < kThreads; ++t) {
      threads.emplace_back([&, t] {
        for (int round = 0; round < kRounds; ++round)
          at_once[t * kRounds + round] = draw({{"paper", &paper_trajectory(), 20, 20}}, spec);
      });
    }
  }
  for (std::size_t k = 0; k < at_once.size(); ++k) {
    const Drawn& several = at_once[k];
    ASSERT_EQ(several.files.size(), alone.files.size()) << "call " << k;
    for (const auto& [name, bytes] : alone.files)
      EXPECT_TRUE(bytes == several.files.at(name)) << name << ", call " << k;
    ASSERT_EQ(several.figures.size(), alone.figures.size());
    for (std::size_t i = 0; i < alone.figures.size(); ++i)
      EXPECT_EQ(several.figures[i].name, alone.figures[i].name);  // in the catalogue's order
  }
}

TEST(Figures, SizeFormatsAndSetsFollowTheSpec) {
  FigureSpec spec;
  spec.canvas = {800, 600, 100};
  spec.formats = {FigureFormat::png};
  spec.sets = {"energy", "solver"};
  const Drawn d = draw_paper(spec);
  EXPECT_EQ(d.files.size(),
            4u);  // energy_total, energy_lyapunov, energy_theta2_error_log, step size
  const cv::Mat img = decode(d.files.at("solver_step_size.png"));
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 600);
  EXPECT_EQ(png_dpi(d.files.at("solver_step_size.png")), 100);
}

TEST(Figures, SeveralRunsAreOverlaidInTheirOwnColours) {
  sim::Scenario joints;
  joints.controller.actuation = sim::Actuation::joints;
  joints.solver.duration = 2;
  const sim::Trajectory other = *sim::simulate(joints);
  FigureSpec spec;
  spec.formats = {FigureFormat::png};
  const Drawn d = draw({{"full", &paper_trajectory(), 20, 20}, {"joints", &other, 20, 20}}, spec);
  const cv::Mat img = decode(d.files.at("fig5_q11.png"));
  const cv::Vec3b second(0x00, 0x5e, 0xd5);  // palette()[1] = d55e00
  EXPECT_GT(pixels_near(img, img.cols / 2.0, img.rows / 2.0, 800, second), 100);
}

// Two identical runs: the second's long dashes leave gaps where the first shows through, so
// both colours are on the curve (with solid lines the second would hide the first).
TEST(Figures, IdenticalRunsStayVisibleByTheirLineStyles) {
  FigureSpec spec;
  spec.formats = {FigureFormat::png};
  const Drawn d =
      draw({{"a", &paper_trajectory(), 20, 20}, {"b", &paper_trajectory(), 20, 20}}, spec);
  const cv::Mat img = decode(d.files.at("fig1_theta2_tracking.png"));
  const DrawnFigure& fig1 = d.figures.at(0);
  const PlotArea& a = fig1.area;
  const cv::Vec3b second(0x00, 0x5e, 0xd5);  // palette()[1] = d55e00
  int first_seen = 0, second_seen = 0;
  for (double t = 5; t <= 15; t += 0.25) {  // along the ramp, away from the legend
    const double col = a.left + (t - a.x_min) / (a.x_max - a.x_min) * (a.right - a.left);
    const double r2 = std::numbers::pi * t / 180;
    const double row = a.bottom - (r2 - a.y_min) / (a.y_max - a.y_min) * (a.bottom - a.top);
    first_seen += pixels_near(img, col, row, 3, kRunBlue) > 0;
    second_seen += pixels_near(img, col, row, 3, second) > 0;
  }
  EXPECT_GT(first_seen, 5);
  EXPECT_GT(second_seen, 5);
  EXPECT_NE(run_style(0), run_style(1));
}

TEST(Figures, ARunWithoutSamplesIsAnError) {
  const sim::Trajectory empty;
  auto result = draw_figures(
      {{"empty", &empty, 20, 20}}, FigureSpec{},
      [](const std::string&, std::span<const std::uint8_t>) -> tl::expected<void, std::string> {
        return {};
      });
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().find("empty"), std::string::npos);
}

// The sink is called from the Plotter's storing thread: what it throws is the call's error,
// naming the figure, and the process goes on (an exception leaving a thread ends it).
TEST(Figures, ASinkThatThrowsIsTheCallsError) {
  FigureSpec spec;
  spec.canvas = {400, 300, 100};
  spec.formats = {FigureFormat::png};
  int calls = 0;
  auto result = draw_figures(
      {{"paper", &paper_trajectory(), 20, 20}}, spec,
      [&](const std::string&, std::span<const std::uint8_t>) -> tl::expected<void, std::string> {
        ++calls;
        throw std::runtime_error("disk on fire");
      });
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().find("disk on fire"), std::string::npos) << result.error();
  EXPECT_NE(result.error().find("fig1_theta2_tracking"), std::string::npos) << result.error();
  EXPECT_EQ(calls, 1) << "nothing is stored after the first error";
}

// A process forked while another thread holds MathGL's turn (the Python package forks a study's
// plug-in variants from its workers, and they draw) can draw: fork waits for the turn, and both
// sides have it free after. Without that the child would wait for ever on a turn nobody holds.
TEST(Plotter, AProcessForkedWhileAnotherThreadDrawsCanDraw) {
  std::atomic<bool> held{false};
  std::jthread holder([&] {
    const auto turn = mathgl_turn();
    held = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  });
  while (!held) std::this_thread::yield();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    Plotter plotter(Canvas{400, 300, 100});
    PlotSpec spec;
    spec.curves = {{{0, 1}, {0, 1}, "line", palette()[0]}};
    plotter.draw(spec);
    _exit(plotter.png() ? 0 : 1);
  }
  int status = 0;
  pid_t done = 0;
  for (int i = 0; i < 300 && (done = waitpid(pid, &status, WNOHANG)) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  EXPECT_EQ(done, pid) << "the child still waited after 30 s";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
}

}  // namespace
}  // namespace boomsim::render

namespace boomsim::render {
namespace {

// The paper job's θ2 error settles in 0.3 s of 20: its figure gets a zoomed inset of the
// transient, in a corner the curve and legend leave free, and the inset shows the decay the
// main axes squeeze into a few pixels.
TEST(Figures, AShortTransientGetsAZoomedInsetThatShowsIt) {
  const Drawn d = draw_paper();
  const DrawnFigure* fig2 = nullptr;
  for (const DrawnFigure& f : d.figures)
    if (f.name == "fig2_theta2_error") fig2 = &f;
  ASSERT_NE(fig2, nullptr);
  const auto [l, r, t, b] = fig2->area.inset;
  ASSERT_GT(r - l, 100);
  ASSERT_GT(b - t, 100);
  EXPECT_GT(l, fig2->area.left);
  EXPECT_LT(r, fig2->area.right);
  // The inset's own curve: many run-blue pixels inside its box, away from its frame; where the
  // main curve runs (flat at 0, along the bottom) there is no inset.
  const cv::Mat img = decode(d.files.at("fig2_theta2_error.png"));
  int blue = 0;
  for (int row = static_cast<int>(t) + 10; row < static_cast<int>(b) - 10; ++row)
    for (int col = static_cast<int>(l) + 10; col < static_cast<int>(r) - 10; ++col)
      blue += pixels_near(img, col, row, 0, kRunBlue) > 0;
  EXPECT_GT(blue, 300);
  EXPECT_LT(b, fig2->area.bottom - 0.05 * (fig2->area.bottom - fig2->area.top));
  // A run whose transient fills the run gets none.
  PlotSpec spec;
  spec.x.label = "time t [s]";
  spec.curves = {{{0, 1, 2}, {0, 1, 0}, "", palette()[0]}};
  Plotter plotter(Canvas{800, 500, 100});
  EXPECT_EQ(plotter.draw(spec).inset[1], 0.0);
}

}  // namespace
}  // namespace boomsim::render

namespace boomsim::render {
namespace {

// Fig. 5 of the paper job: q11 stays near 1e-10 m, below what the solver resolves, and the
// figure says so rather than drawing the noise as a signal; a real deflection is not flagged.
TEST(Figures, Fig5SaysWhenTheDeflectionIsBelowTheSolversResolution) {
  const Drawn quiet = draw_paper();
  const auto& svg = quiet.files.at("fig5_q11.svg");
  const std::string text(svg.begin(), svg.end());
  EXPECT_NE(text.find("below 1e-06 m throughout"), std::string::npos);
  sim::Trajectory bowed = paper_trajectory();
  for (sim::Sample& s : bowed.samples) s.x1[sim::kQ11] = 1e-3;
  const Drawn loud = draw({{"bowed", &bowed, 20, 20}}, {});
  const auto& svg2 = loud.files.at("fig5_q11.svg");
  EXPECT_EQ(std::string(svg2.begin(), svg2.end()).find("below 1e-06"), std::string::npos);
}

// A force nothing applies was drawn as an empty figure over 0..1 s whatever the run's length: it
// spans the run's time axis, as the others do.
TEST(Figures, AnEmptyNotAppliedForceFigureSpansTheRunsTimeAxis) {
  sim::Trajectory unforced = paper_trajectory();
  for (sim::Sample& s : unforced.samples) s.Q.setZero();
  FigureSpec spec;
  spec.sets = {"forces"};
  spec.formats = {FigureFormat::svg};
  const Drawn d = draw({{"unforced", &unforced, 20, 20}}, spec);
  ASSERT_EQ(d.figures.size(), 6u);
  for (const DrawnFigure& f : d.figures) {
    const auto& svg = d.files.at(f.name + ".svg");
    EXPECT_NE(std::string(svg.begin(), svg.end()).find("not applied"), std::string::npos) << f.name;
    EXPECT_NEAR(f.area.x_min, unforced.samples.front().t, 1e-9) << f.name;
    EXPECT_NEAR(f.area.x_max, unforced.samples.back().t, 1e-9) << f.name;
  }
  EXPECT_GT(unforced.samples.back().t, 10);  // the paper's run: 20 s, not 1
}

}  // namespace
}  // namespace boomsim::render

namespace boomsim::render {
namespace {

// Clamped-free booms under the paper's law with a quintic move, bent at the start: the platform
// sways (sway_x, sway_y) and both tips deflect, some centimetres.
const sim::Trajectory& clamped_free_trajectory() {
  static const sim::Trajectory traj = [] {
    sim::Scenario s;
    s.vehicle.model = sim::ModelVariant::full;
    s.vehicle.modes = sim::ModeFamily::clamped_free;
    s.vehicle.damping = {0.01, 0.02};
    s.controller.model = s.vehicle;
    s.initial.x1.tail<4>() << 0.01, -0.001, 0.015, 0.0005;
    s.reference.set_kind(sim::ReferenceKind::quintic);
    std::get<sim::Quintic>(s.reference.form).start_time = 0.5;
    std::get<sim::Quintic>(s.reference.form).end_time = 2;
    s.solver.duration = 3;
    return *sim::simulate(s);
  }();
  return traj;
}

std::string svg_text(const Drawn& d, const std::string& name) {
  const auto& bytes = d.files.at(name + ".svg");
  return {bytes.begin(), bytes.end()};
}

// The sway set: two figures against time, each two curves with a legend and units on the axes,
// the run's colours where its samples say; the figure's y range holds what the samples hold.
TEST(Figures, TheSwaySetDrawsThePlatformsSwayAndTheTipDeflections) {
  const sim::Trajectory& traj = clamped_free_trajectory();
  double sway = 0, tip = 0;
  for (const sim::Sample& x : traj.samples) {
    sway = std::max(sway, x.sway.cwiseAbs().maxCoeff());
    tip = std::max(tip, x.tip.cwiseAbs().maxCoeff());
  }
  ASSERT_GT(sway, 1e-3);  // the run sways: a real signal to draw
  ASSERT_GT(tip, 1e-3);
  FigureSpec spec;
  spec.sets = {"sway"};
  EXPECT_EQ(figure_names(spec), (std::vector<std::string>{"sway_platform", "sway_tip_deflection"}));
  const Drawn d = draw({{"clamped", &traj, 20, 20}}, spec);
  ASSERT_EQ(d.figures.size(), 2u);
  const std::map<std::string, std::vector<std::string>> labels = {
      {"sway_platform", {"time t [s]", "sway [m]", "sway_x", "sway_y"}},
      {"sway_tip_deflection", {"time t [s]", "w_j(l_j) [m]", "tip_1", "tip_2"}}};
  for (const DrawnFigure& f : d.figures) {
    const cv::Mat img = decode(d.files.at(f.name + ".png"));
    ASSERT_FALSE(img.empty()) << f.name;
    EXPECT_EQ(img.cols, 1600);
    EXPECT_EQ(img.rows, 1000);
    cv::Mat gray, ink;
    cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
    cv::threshold(gray, ink, 128, 255, cv::THRESH_BINARY_INV);
    const double inked = cv::countNonZero(ink) / static_cast<double>(img.total());
    EXPECT_GT(inked, 0.005) << f.name << " is blank";
    EXPECT_LT(inked, 0.5) << f.name;
    const cv::Vec3b second(0x00, 0x5e, 0xd5);  // palette()[1] = d55e00: the y / tip 2 curve
    EXPECT_GT(pixels_near(img, img.cols / 2.0, img.rows / 2.0, 800, kRunBlue), 200) << f.name;
    EXPECT_GT(pixels_near(img, img.cols / 2.0, img.rows / 2.0, 800, second), 200) << f.name;
    EXPECT_GT(f.area.legend[1] - f.area.legend[0], 0) << f.name << ": no legend";
    const std::string svg = svg_text(d, f.name);
    for (const std::string& label : labels.at(f.name))
      EXPECT_NE(svg.find(label), std::string::npos) << f.name << ": " << label;
    EXPECT_EQ(svg.find("pinned-pinned"), std::string::npos) << f.name;
  }
  // Where the data are: the y axis spans each figure's extremes (both of its curves).
  const PlotArea& tips = d.figures[1].area;
  double lo = 0, hi = 0;
  for (const sim::Sample& x : traj.samples) {
    lo = std::min({lo, x.tip[0], x.tip[1]});
    hi = std::max({hi, x.tip[0], x.tip[1]});
  }
  EXPECT_LE(tips.y_min, lo);
  EXPECT_GE(tips.y_max, hi);
}

// Pinned-pinned booms do not move the platform: the sway figures say so in their titles and
// draw no curve (not zeros as if measured).
TEST(Figures, TheSwaySetSaysPinnedPinnedBoomsDoNotSway) {
  FigureSpec spec;
  spec.sets = {"sway"};
  const Drawn d = draw_paper(spec);
  for (const char* name : {"sway_platform", "sway_tip_deflection"}) {
    const std::string svg = svg_text(d, name);
    EXPECT_NE(svg.find("none, pinned-pinned modes vanish at the boom ends"), std::string::npos)
        << name;
    const cv::Mat img = decode(d.files.at(std::string(name) + ".png"));
    EXPECT_EQ(pixels_near(img, img.cols / 2.0, img.rows / 2.0, 800, kRunBlue), 0) << name;
  }
}

}  // namespace
}  // namespace boomsim::render
