// Tests render/scene_cylinders.cc and the cylinders in render/scene.cc: the drawn pivots at scale 1
// are the model's (their distance is sim::cylinder_geometry's length, both mode families, bent
// states); a hydraulic run's frame differs from the same run's without cylinders only around the
// cylinders, with the barrel's colour where the barrel is; a run without cylinders builds the
// mesh and draws the frame it drew before cylinders existed.
#include "render/scene_cylinders.h"

#include <cstdint>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "render/meshes.h"
#include "render/scene.h"
#include "render/scene_geometry.h"
#include "sim/model.h"

namespace boomsim::render {
namespace {

// The cylinders of assets/jobs/hydraulic.toml.
std::array<sim::Cylinder, 2> example_cylinders() {
  return {sim::Cylinder{{0.8, -0.6}, {2.5, -0.35}, 0.16, 0.09, {2.4, 4.0}},
          sim::Cylinder{{-1.2, 0.4}, {1.0, 0.35}, 0.125, 0.07, {1.4, 2.6}}};
}

sim::VehicleParameters vehicle(sim::ModeFamily modes) {
  sim::VehicleParameters p;
  p.model = sim::ModelVariant::full;
  p.modes = modes;
  return p;
}

TEST(CylinderPivots, AtScaleOneTheyAreTheModelsPivots) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> angle(0.6, 1.6), bend(-0.05, 0.05);
  const auto cylinders = example_cylinders();
  for (sim::ModeFamily modes : {sim::ModeFamily::pinned_pinned, sim::ModeFamily::clamped_free}) {
    const sim::VehicleParameters p = vehicle(modes);
    for (int k = 0; k < 40; ++k) {
      sim::Vector6 x1;
      x1 << angle(random), angle(random) - 0.8, bend(random), bend(random), bend(random),
          bend(random);
      const auto pivots = drawn_cylinder_pivots(p, cylinders, x1, 1.0);
      for (int j = 0; j < 2; ++j) {
        const double model = sim::cylinder_geometry(p, cylinders[j], j + 1, x1).length;
        EXPECT_NEAR((pivots[j].rod_end - pivots[j].base).norm(), model, 1e-12)
            << "cylinder " << j + 1 << ", state " << x1.transpose();
      }
    }
  }
}

TEST(CylinderPivots, WithoutCylindersTheBoomMeshIsTheBoomsAndThePinAlone) {
  BoomMesh mesh;
  mesh.reserve();
  sim::Vector6 x1;
  x1 << 1.2, 0.3, 0.01, 0, 0.02, 0;
  const sim::VehicleParameters p = vehicle(sim::ModeFamily::clamped_free);
  mesh.build(p, x1, 5.0);
  // Two booms of 48 segments (4 faces of 6 vertices each) and two caps, the pin's 16 sides twice.
  const std::size_t booms_and_pin = 2 * (48 * 4 * 6 + 2 * 6) + 16 * 2 * 6;
  EXPECT_EQ(mesh.vertices.size(), booms_and_pin);
  EXPECT_EQ(mesh.part_ends[3], booms_and_pin);
  EXPECT_EQ(mesh.part_ends[4], booms_and_pin);
  const auto cylinders = example_cylinders();
  mesh.build(p, x1, 5.0, &cylinders);
  EXPECT_EQ(mesh.part_ends[2], booms_and_pin);
  EXPECT_EQ(mesh.vertices.size(), booms_and_pin + 2 * kCylinderVertices);
  EXPECT_LE(mesh.vertices.size(), mesh.vertices.capacity());  // within the GL buffer made
}

// A vehicle at rest at the example's start, with or without its cylinders.
sim::Trajectory at_rest(bool hydraulic) {
  sim::Trajectory t;
  t.vehicle = vehicle(sim::ModeFamily::clamped_free);
  sim::Vector6 x1;
  x1 << 1.19, 0.35, -0.016, 0, -0.149, 0;
  for (const double at : {0.0, 0.1}) {
    sim::Sample s;
    s.t = at;
    s.x1 = x1;
    s.r = x1;
    s.platform = sim::platform_position(t.vehicle, x1);
    s.platform_ref = s.platform;
    t.samples.push_back(s);
  }
  t.hydraulic = hydraulic;
  t.cylinders = example_cylinders();
  return t;
}

VideoSpec spec() {
  VideoSpec v;
  v.width = 960;
  v.height = 640;
  v.stills.clear();
  v.exaggeration = 1.0;
  return v;
}

struct Frame {
  cv::Mat image;
  Camera camera;
};
Frame frame(const sim::Trajectory& t) {
  auto s = SceneRenderer::create(t, spec(), "test", asset_folder().string());
  EXPECT_TRUE(s) << (s ? "" : s.error());
  Frame f;
  (*s)->render_scene(0, f.image);
  f.camera = (*s)->camera_at(0);
  return f;
}

TEST(SceneCylinders, TheCylindersChangeOnlyThePixelsAroundThem) {
  const sim::Trajectory plain = at_rest(false), hydraulic = at_rest(true);
  const Frame without = frame(plain), with = frame(hydraulic);
  const auto pivots =
      drawn_cylinder_pivots(plain.vehicle, plain.cylinders, plain.samples[0].x1, 1.0);
  // The box around both cylinders and their pins (0.3 m beyond the pivots in x and y, from behind
  // the middle plane to beyond the cylinders' front).
  cv::Rect around;
  for (const CylinderPivots& c : pivots) {
    for (const Eigen::Vector2d& q : {c.base, c.rod_end}) {
      for (double dx : {-0.3, 0.3})
        for (double dy : {-0.3, 0.3})
          for (double dz : {-0.3, 0.7}) {
            const Eigen::Vector2d px = without.camera.project({q.x() + dx, q.y() + dy, dz});
            const cv::Rect r(static_cast<int>(px.x()) - 3, static_cast<int>(px.y()) - 3, 7, 7);
            around = around.empty() ? r : (around | r);
          }
    }
  }
  cv::Mat differs;
  cv::compare(with.image.reshape(1), without.image.reshape(1), differs, cv::CMP_NE);
  differs = differs.reshape(3);
  int inside = 0, outside = 0;
  for (int row = 0; row < differs.rows; ++row) {
    for (int col = 0; col < differs.cols; ++col) {
      const cv::Vec3b d = differs.at<cv::Vec3b>(row, col);
      if (!(d[0] || d[1] || d[2])) continue;
      (around.contains({col, row}) ? inside : outside) += 1;
    }
  }
  EXPECT_EQ(outside, 0);
  EXPECT_GT(inside, 500);
  // The middle of cylinder 1's barrel, on its front face (toward the side camera, in front of the
  // booms), is the barrel's dark steel; the same pixel without cylinders is not.
  const sim::Cylinder& c1 = plain.cylinders[0];
  const Eigen::Vector2d span = pivots[0].rod_end - pivots[0].base;
  const Eigen::Vector2d mid = pivots[0].base + 0.45 * c1.stroke[0] / span.norm() * span;
  const Eigen::Vector2d px =
      with.camera.project({mid.x(), mid.y(), cylinder_plane(c1) + barrel_radius(c1)});
  const cv::Vec3b barrel = with.image.at<cv::Vec3b>(int(px.y()), int(px.x()));
  const cv::Vec3b behind = without.image.at<cv::Vec3b>(int(px.y()), int(px.x()));
  EXPECT_LT(barrel[2], 150) << barrel;
  EXPECT_GE(barrel[0] + 10, barrel[2]) << barrel;  // bluish grey: blue at least red
  EXPECT_GT(cv::norm(cv::Vec3d(barrel) - cv::Vec3d(behind)), 30) << barrel << behind;
}

// FNV-1a over the frame's bytes.
std::uint64_t digest(const cv::Mat& m) {
  std::uint64_t h = 1469598103934665603ull;
  for (int row = 0; row < m.rows; ++row) {
    const std::uint8_t* p = m.ptr<std::uint8_t>(row);
    for (std::size_t i = 0; i < m.cols * m.elemSize(); ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  return h;
}

// A clamped-free run without cylinders, its frame with the overlay, as the code before the
// cylinders drew it: the digest was recorded by the build that added them, whose stills and video
// of the paper job and of a clamped-free job (vehicle-clamped.toml, 4 s) are byte for byte those
// of the build before (3a2b6df). llvmpipe of another Mesa may round differently: the digest holds
// for the GL it was recorded with. A deliberate change of the scene (meshes, shaders, overlay)
// records a new one.
constexpr const char* kRecordedGl = "4.5 (Core Profile) Mesa 22.3.6";
constexpr std::uint64_t kRecordedDigest = 577655294032463120ull;
TEST(SceneCylinders, ARunWithoutCylindersDrawsTheFramesItDrewBefore) {
  const sim::Trajectory plain = at_rest(false);
  VideoSpec v = spec();
  v.width = 480;
  v.height = 320;
  v.exaggeration = 4.0;
  auto s = SceneRenderer::create(plain, v, "test", asset_folder().string());
  ASSERT_TRUE(s) << s.error();
  if ((*s)->gl_version() != kRecordedGl)
    GTEST_SKIP() << "recorded with " << kRecordedGl << ", this is " << (*s)->gl_version();
  cv::Mat image;
  (*s)->render(0.05, image);
  EXPECT_EQ(digest(image), kRecordedDigest);
}

}  // namespace
}  // namespace boomsim::render
