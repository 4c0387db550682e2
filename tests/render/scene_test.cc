// Tests render/scene.cc, render/overlay.cc and render/offscreen_gl.cc on a real OSMesa context:
// interpolation between samples, the platform drawn where the camera projects it, the booms bowed
// by their modal coordinates and straight without, clamped-free booms bent with the basket at
// their tip, every camera, the overlay present.
#include "render/scene.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "render/meshes.h"
#include "render/offscreen_gl.h"
#include "render/scene_geometry.h"
#include "sim/model.h"
#include "sim/simulate.h"

namespace boomsim::render {
namespace {

constexpr double kPi = std::numbers::pi;

sim::Trajectory run(double duration, const sim::Vector6& x1) {
  sim::Scenario s;
  s.solver.duration = duration;
  s.initial.x1 = x1;
  return *sim::simulate(s);
}

sim::Vector6 start(double theta1, double theta2, double q11 = 0) {
  sim::Vector6 x1 = sim::Vector6::Zero();
  x1 << theta1, theta2, q11, 0, 0, 0;
  return x1;
}

VideoSpec small_spec() {
  VideoSpec spec;
  spec.width = 480;
  spec.height = 320;
  spec.stills.clear();
  return spec;
}

std::unique_ptr<SceneRenderer> scene(const sim::Trajectory& t, const VideoSpec& spec) {
  auto s = SceneRenderer::create(t, spec, "test", asset_folder().string());
  EXPECT_TRUE(s) << (s ? "" : s.error());
  return s ? std::move(*s) : nullptr;
}

// The basket's colour (1.0, 0.45, 0.0) under any of the scene's lighting: red strong, green
// about half of it, blue small.
bool basket_colored(const cv::Vec3b& bgr) {
  const double b = bgr[0], g = bgr[1], r = bgr[2];
  return r > 120 && g > 0.25 * r && g < 0.7 * r && b < 0.35 * r;
}

TEST(OffscreenGl, GivesACoreContextOfAtLeast33) {
  auto gl = OffscreenGl::create(64, 64);
  ASSERT_TRUE(gl) << gl.error();
  int major = 0, minor = 0;
  ASSERT_EQ(std::sscanf((*gl)->version().c_str(), "%d.%d", &major, &minor), 2);
  EXPECT_GE(major * 10 + minor, 33) << (*gl)->version();
  EXPECT_NE((*gl)->version().find("Core"), std::string::npos) << (*gl)->version();
  EXPECT_NE((*gl)->renderer().find("llvmpipe"), std::string::npos) << (*gl)->renderer();
}

// Cubic Hermite with the rates as derivatives reproduces a cubic exactly; check it against
// samples made from one, between and at the sample times.
TEST(StateAt, InterpolatesCubicsExactlyAndHitsSamples) {
  sim::Trajectory t;
  auto f = [](double x) { return 0.3 + 0.2 * x - 0.5 * x * x + 0.7 * x * x * x; };
  auto df = [](double x) { return 0.2 - x + 2.1 * x * x; };
  for (int k = 0; k <= 10; ++k) {
    sim::Sample s;
    s.t = 0.1 * k;
    s.x1.setConstant(f(s.t));
    s.x2.setConstant(df(s.t));
    s.r.setConstant(2 * s.t);
    t.samples.push_back(s);
  }
  for (double x : {0.0, 0.03, 0.1, 0.4567, 0.99, 1.0}) {
    const FrameState st = state_at(t, x);
    EXPECT_NEAR(st.x1[0], f(x), 1e-12) << x;
    EXPECT_NEAR(st.r[0], 2 * x, 1e-12) << x;
    EXPECT_LE(t.samples[st.sample].t, x + 1e-12);
  }
  EXPECT_EQ(state_at(t, 5.0).x1[0], t.samples.back().x1[0]);  // held after the end
}

TEST(Exaggeration, AutoDrawsTheLargestDeflectionAsFourPercentOfItsBoom) {
  const sim::Trajectory t = run(0.2, start(2 * kPi / 3, 0.52, 0.01));
  VideoSpec spec;
  const double k = exaggeration_for(t, spec);
  double largest = 0;
  for (const sim::Sample& s : t.samples) {
    for (int i = 1; i < 200; ++i) {
      largest = std::max(largest,
                         std::abs(sim::boom_deflection(t.vehicle, 1, s.x1, 7.5 * i / 200)) / 7.5);
      largest = std::max(largest,
                         std::abs(sim::boom_deflection(t.vehicle, 2, s.x1, 8.5 * i / 200)) / 8.5);
    }
  }
  EXPECT_NEAR(k * largest, kAutoDeflectionFraction, 2e-3 * kAutoDeflectionFraction);
  spec.exaggeration = 7.0;
  EXPECT_EQ(exaggeration_for(t, spec), 7.0);
}

TEST(Scene, DrawsThePlatformWhereTheCameraProjectsIt) {
  for (CameraKind camera : {CameraKind::side, CameraKind::three_quarter, CameraKind::follow}) {
    for (const auto& [theta1, theta2] : {std::pair{2 * kPi / 3, 0.0}, {1.2, -0.3}, {2.0, 0.7}}) {
      VideoSpec spec = small_spec();
      spec.camera = camera;
      const sim::Trajectory t = run(0.02, start(theta1, theta2));
      auto s = scene(t, spec);
      ASSERT_TRUE(s);
      cv::Mat frame;
      s->render(0, frame);
      ASSERT_EQ(frame.size(), cv::Size(480, 320));
      const Eigen::Vector2d p = sim::platform_position(t.vehicle, theta1, theta2);
      const Eigen::Vector2d pixel = s->camera_at(0).project({p.x(), p.y(), 0});
      ASSERT_TRUE(cv::Rect(0, 0, 480, 320).contains({int(pixel.x()), int(pixel.y())}))
          << to_string(camera) << " " << pixel.transpose();
      EXPECT_TRUE(basket_colored(frame.at<cv::Vec3b>(int(pixel.y()), int(pixel.x()))))
          << to_string(camera) << " theta " << theta1 << ", " << theta2 << ": pixel "
          << pixel.transpose() << " is " << frame.at<cv::Vec3b>(int(pixel.y()), int(pixel.x()));
      // And it is not drawn somewhere else: a point 3 m away holds no basket colour.
      const Eigen::Vector2d away = s->camera_at(0).project({p.x(), p.y() - 3.5, 0});
      if (cv::Rect(0, 0, 480, 320).contains({int(away.x()), int(away.y())})) {
        EXPECT_FALSE(basket_colored(frame.at<cv::Vec3b>(int(away.y()), int(away.x()))));
      }
    }
  }
}

// The paths behind the basket show through it ([video] basket_opacity). On a 20 s paper ramp
// from the reference, the reference ribbon (blue) runs from the platform back down its arc; a
// point of it that the opaque basket covers (basket-coloured at opacity 1) takes the paths'
// colours at 0.3 (the blue reference, or the crimson platform path drawn over it).
TEST(Scene, ThePathsShowThroughTheBasket) {
  const sim::Trajectory t = run(20, start(2 * kPi / 3, 0.0));
  cv::Mat frames[2];
  Camera camera;
  int i = 0;
  for (double opacity : {1.0, 0.3}) {
    VideoSpec spec = small_spec();
    spec.insets = false;
    spec.basket_opacity = opacity;
    auto s = scene(t, spec);
    ASSERT_TRUE(s);
    s->render(20.0, frames[i++]);
    camera = s->camera_at(20.0);
  }
  int covered = 0;
  for (double degrees = 0; degrees < 20; degrees += 0.25) {
    const Eigen::Vector2d p = sim::platform_position(t.vehicle, 2 * kPi / 3, degrees * kPi / 180);
    const Eigen::Vector2d px = camera.project({p.x(), p.y(), 0});
    const cv::Vec3b opaque = frames[0].at<cv::Vec3b>(int(px.y()), int(px.x()));
    if (!basket_colored(opaque)) continue;
    ++covered;
    const cv::Vec3b faded = frames[1].at<cv::Vec3b>(int(px.y()), int(px.x()));
    const int change = std::abs(faded[0] - opaque[0]) + std::abs(faded[1] - opaque[1]) +
                       std::abs(faded[2] - opaque[2]);
    EXPECT_GT(change, 40) << degrees << " deg: opaque " << opaque << ", faded " << faded;
  }
  EXPECT_GE(covered, 2) << "the basket should cover part of the path";
}

// Boom 1 bowed by q11: its drawn centre line at mid-span is off the chord by the exaggerated
// deflection; with q = 0 the chord's midpoint is on the boom and the bowed point is not.
TEST(Scene, BowsTheBoomByItsModalCoordinates) {
  const double theta1 = 2 * kPi / 3, theta2 = 0.0, q11 = 0.02, k = 60;  // 1.2 m drawn
  VideoSpec spec = small_spec();
  spec.width = 960;
  spec.height = 640;
  spec.insets = false;
  spec.exaggeration = k;
  const sim::VehicleParameters p;
  const Eigen::Vector2d e(std::cos(theta1), std::sin(theta1)), n(-e.y(), e.x());
  const Eigen::Vector2d chord_mid = 0.5 * p.l1 * e, bowed_mid = chord_mid + k * q11 * n;
  // The pixel colour at a world point, for the still at t = 0 of a run starting at q11.
  auto colour_at = [&](double q, const Eigen::Vector2d& w) {
    const sim::Trajectory t = run(0.02, start(theta1, theta2, q));
    auto s = scene(t, spec);
    cv::Mat frame;
    s->render(0, frame);
    const Eigen::Vector2d px = s->camera_at(0).project({w.x(), w.y(), 0.2});
    return frame.at<cv::Vec3b>(int(px.y()), int(px.x()));
  };
  const cv::Vec3b straight_at_chord = colour_at(0, chord_mid);
  const cv::Vec3b straight_at_bow = colour_at(0, bowed_mid);
  const cv::Vec3b bowed_at_chord = colour_at(q11, chord_mid);
  const cv::Vec3b bowed_at_bow = colour_at(q11, bowed_mid);
  // The boom's front face is lit the same wherever it is; the sky behind is 40+ levels brighter.
  auto distance = [](const cv::Vec3b& a, const cv::Vec3b& b) {
    return cv::norm(a, b, cv::NORM_L2);
  };
  EXPECT_LT(distance(bowed_at_bow, straight_at_chord), 12) << bowed_at_bow << straight_at_chord;
  EXPECT_GT(distance(straight_at_bow, straight_at_chord), 40) << straight_at_bow;
  EXPECT_GT(distance(bowed_at_chord, straight_at_chord), 40) << bowed_at_chord;
}

// Clamped-free booms with decimetres of tip deflection, drawn 8 times: the basket is at the end of
// the bent booms (the true platform, exaggerated), no longer at the rigid pose's platform, and the
// knuckle pin sits at boom 1's drawn tip.
TEST(Scene, DrawsClampedFreeBoomsBentWithTheBasketAtTheirTip) {
  sim::Vector6 bent;
  bent << 2.0, 0.15, 0.25, -0.03, 0.3, 0.03;
  const sim::Vector6 rigid = start(bent[0], bent[1]);
  VideoSpec spec = small_spec();
  spec.width = 960;
  spec.height = 640;
  spec.insets = false;
  spec.exaggeration = 8.0;
  struct Drawn {
    cv::Mat frame;
    Camera camera;
    Eigen::Vector2d knuckle, platform;
  };
  auto draw = [&](const sim::Vector6& x1) {
    sim::Trajectory t;
    t.vehicle.model = sim::ModelVariant::full;
    t.vehicle.modes = sim::ModeFamily::clamped_free;
    for (const double at : {0.0, 0.1}) {
      sim::Sample s;
      s.t = at;
      s.x1 = x1;
      s.r = rigid;
      s.platform = sim::platform_position(t.vehicle, x1);
      s.platform_ref = sim::platform_position(t.vehicle, rigid[0], rigid[1]);
      t.samples.push_back(s);
    }
    Drawn d;
    auto s = scene(t, spec);
    s->render_scene(0, d.frame);  // no overlay panel over the knuckle
    d.camera = s->camera_at(0);
    const DrawnJoints joints = drawn_joints(t.vehicle, x1, 8.0);
    d.knuckle = joints.knuckle;
    d.platform = joints.platform;
    return d;
  };
  const Drawn b = draw(bent), r = draw(rigid);
  ASSERT_GT((b.platform - r.platform).norm(), 2.5);  // the bending moves the basket metres
  ASSERT_GT((b.knuckle - r.knuckle).norm(), 1.5);
  auto pixel = [](const Drawn& d, const Eigen::Vector2d& w, double z = 0) {
    const Eigen::Vector2d px = d.camera.project({w.x(), w.y(), z});
    return d.frame.at<cv::Vec3b>(int(px.y()), int(px.x()));
  };
  // The basket's body hangs below and beyond the platform point (its bracket).
  const Eigen::Vector2d body(0.45, -0.6);
  EXPECT_TRUE(basket_colored(pixel(r, r.platform + body))) << pixel(r, r.platform + body);
  EXPECT_TRUE(basket_colored(pixel(b, b.platform + body))) << pixel(b, b.platform + body);
  EXPECT_FALSE(basket_colored(pixel(b, r.platform + body))) << pixel(b, r.platform + body);
  // The pin's front face (z = 0.3 m, dark grey) at the drawn knuckle, in either pose.
  auto dark = [](const cv::Vec3b& c) { return c[0] < 110 && c[1] < 110 && c[2] < 110; };
  EXPECT_TRUE(dark(pixel(r, r.knuckle, 0.3))) << pixel(r, r.knuckle, 0.3);
  EXPECT_TRUE(dark(pixel(b, b.knuckle, 0.3))) << pixel(b, b.knuckle, 0.3);
  EXPECT_FALSE(dark(pixel(b, r.knuckle, 0.3))) << pixel(b, r.knuckle, 0.3);
  EXPECT_GT(cv::norm(b.frame, r.frame, cv::NORM_L1), 1e5);
}

TEST(Scene, OverlayAndInsetsAreDrawn) {
  const sim::Trajectory t = run(0.5, start(2 * kPi / 3, 0.52));
  VideoSpec spec = small_spec();
  auto with = scene(t, spec);
  spec.insets = false;
  auto without = scene(t, spec);
  cv::Mat a, b, bare;
  with->render(0.25, a);
  without->render(0.25, b);
  without->render_scene(0.25, bare);
  // The text panel (top left) changes the picture; the insets (bottom right) only with insets.
  const cv::Rect panel(0, 0, 200, 80), insets(300, 200, 180, 120);
  EXPECT_GT(cv::norm(b(panel), bare(panel), cv::NORM_L1), 1e5);
  EXPECT_GT(cv::norm(a(insets), b(insets), cv::NORM_L1), 1e5);
  EXPECT_EQ(cv::norm(a(panel), b(panel), cv::NORM_L1), 0);
}

// With a fixed camera a frame is drawn by repainting only what moved since the previous frame
// and reading back only those pixels: after a run of moving frames, after a step back in time (a
// still drawn after the video) and after a jump ahead, the picture must be the one a fresh
// renderer draws whole at that instant.
TEST(Scene, AnIncrementalFrameIsTheFrameDrawnFromScratch) {
  const sim::Trajectory t = run(0.5, start(2 * kPi / 3, 0.52));
  for (Antialias aa : {Antialias::fxaa, Antialias::none}) {
    VideoSpec spec = small_spec();
    spec.antialias = aa;
    auto running = scene(t, spec);
    cv::Mat frame, fresh, before;
    scene(t, spec)->render(0, before);
    for (int k = 0; k <= 12; ++k) running->render(0.03 * k, frame);
    for (double at : {0.36, 0.0, 0.3}) {
      if (at != 0.36) running->render(at, frame);
      scene(t, spec)->render(at, fresh);
      // The booms swung and the path changed since the frame compared before: not still frames.
      ASSERT_GT(cv::norm(before, fresh, cv::NORM_L1), 1e5) << to_string(aa) << " at " << at;
      EXPECT_EQ(cv::norm(frame, fresh, cv::NORM_INF), 0) << to_string(aa) << " at " << at;
      before = fresh.clone();
    }
  }
}

TEST(Scene, MissingMeshesAreAClearError) {
  const sim::Trajectory t = run(0.02, start(2 * kPi / 3, 0.52));
  auto s = SceneRenderer::create(t, small_spec(), "test", "/nonexistent/assets");
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().find("/nonexistent/assets/meshes/truck.obj"), std::string::npos) << s.error();
  EXPECT_NE(s.error().find("missing"), std::string::npos) << s.error();
}

}  // namespace
}  // namespace boomsim::render

namespace boomsim::render {
namespace {

TEST(Exaggeration, AutoDrawsSolverNoiseStraightAndCapsWhatItMagnifies) {
  // The paper job's deflections stay near 1e-10 m: below the floor, drawn straight.
  sim::Scenario paper;
  paper.solver.duration = 1;
  paper.controller.model = paper.vehicle;
  const sim::Trajectory quiet = *sim::simulate(paper);
  VideoSpec spec;
  spec.deflection_floor = std::max(1e-6, 100 * paper.solver.atol);
  EXPECT_EQ(exaggeration_for(quiet, spec), 0.0);
  // Just above the floor the factor is capped, not the 4 % rule's 3e5.
  sim::Trajectory small = quiet;
  for (sim::Sample& s : small.samples) s.x1[sim::kQ21] = 2e-6;
  EXPECT_EQ(exaggeration_for(small, spec), kMaxAutoExaggeration);
  // A visible bow keeps the 4 % rule.
  for (sim::Sample& s : small.samples) s.x1[sim::kQ21] = 0.02;
  EXPECT_NEAR(exaggeration_for(small, spec), kAutoDeflectionFraction * 8.5 / 0.02, 1e-9);
}

}  // namespace
}  // namespace boomsim::render
