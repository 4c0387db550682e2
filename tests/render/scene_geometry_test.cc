// Tests render/scene_geometry.cc: the bent booms as drawn (clamped-free boom 2 from boom 1's drawn
// tip, the platform at the exaggerated true position; pinned-pinned as the rigid formula draws
// them), and where drawn_joints puts the knuckle and the platform.
#include "render/scene_geometry.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sim/model.h"

namespace boomsim::render {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3f;

sim::VehicleParameters clamped_free() {
  sim::VehicleParameters p;
  p.model = sim::ModelVariant::full;
  p.modes = sim::ModeFamily::clamped_free;
  return p;
}

// Boom 1 up and to the left, boom 2 level, both tips deflected by decimetres (W1 = 0.22 m,
// W2 = 0.33 m), the second modes in too.
sim::Vector6 bent_state() {
  sim::Vector6 x1;
  x1 << 2.0, 0.15, 0.25, -0.03, 0.3, 0.03;
  return x1;
}

Vector2d axis(double theta) {
  return {std::cos(theta), std::sin(theta)};
}
Vector2d normal(double theta) {
  return {-std::sin(theta), std::cos(theta)};
}

// The centre of an end cap of the mesh (its quad's four corners, vertices 0, 1, 2 and 5).
Vector3f cap_centre(const std::vector<Vertex>& v, std::size_t first) {
  return 0.25f * (v[first].position + v[first + 1].position + v[first + 2].position +
                  v[first + 5].position);
}

// With a large tip deflection, exaggerated: boom 2's drawn root is boom 1's drawn tip, which is
// P = l1 e1 + k W1 n1 (φ(l) = 1), off the rigid l1 e1 by k W1; boom 2 ends at P + l2 e2 + k W2 n2,
// where drawn_joints puts the platform; the pin is at P.
TEST(BoomMesh, ClampedFreeBoom2StartsAtBoom1sDrawnTipAndEndsAtTheDrawnPlatform) {
  const sim::VehicleParameters p = clamped_free();
  const sim::Vector6 x1 = bent_state();
  const double W1 = x1[sim::kQ11] + x1[sim::kQ12], W2 = x1[sim::kQ21] + x1[sim::kQ22];
  for (const double k : {1.0, 4.0}) {
    BoomMesh mesh;
    mesh.reserve();
    mesh.build(p, x1, k);
    const Vector2d knuckle = p.l1 * axis(x1[0]) + k * W1 * normal(x1[0]);
    const Vector2d platform = knuckle + p.l2 * axis(x1[1]) + k * W2 * normal(x1[1]);
    ASSERT_EQ(mesh.centre_lines[0].size(), mesh.centre_lines[1].size());
    EXPECT_LT((mesh.centre_lines[1].front() - mesh.centre_lines[0].back()).norm(), 1e-9) << k;
    EXPECT_LT((mesh.centre_lines[0].front() - Vector2d::Zero()).norm(), 1e-12) << k;
    EXPECT_LT((mesh.centre_lines[0].back() - knuckle).norm(), 1e-9) << k;
    EXPECT_NEAR((knuckle - p.l1 * axis(x1[0])).norm(), k * W1, 1e-12);  // it did move
    EXPECT_LT((mesh.pin - knuckle).norm(), 1e-9) << k;
    EXPECT_LT((mesh.centre_lines[1].back() - platform).norm(), 1e-9) << k;
    const DrawnJoints drawn = drawn_joints(p, x1, k);
    EXPECT_LT((drawn.knuckle - knuckle).norm(), 1e-9) << k;
    EXPECT_LT((drawn.platform - platform).norm(), 1e-9) << k;
    // The triangles themselves: boom 1's tip cap and boom 2's root cap share their centre (in
    // float), and so do boom 2's tip cap and the drawn platform.
    const std::size_t end1 = mesh.part_ends[0], end2 = mesh.part_ends[1];
    EXPECT_LT((cap_centre(mesh.vertices, end1 - 6) - to3(knuckle)).norm(), 1e-5f) << k;
    EXPECT_LT((cap_centre(mesh.vertices, end1) - to3(knuckle)).norm(), 1e-5f) << k;
    EXPECT_LT((cap_centre(mesh.vertices, end2 - 6) - to3(platform)).norm(), 1e-5f) << k;
  }
  // Unexaggerated, the drawn platform is the true one.
  EXPECT_LT((drawn_joints(p, x1, 1).platform - sim::platform_position(p, x1)).norm(), 1e-12);
  // Drawn straight (exaggeration 0), both booms are rigid.
  const DrawnJoints straight = drawn_joints(p, x1, 0);
  EXPECT_LT((straight.knuckle - p.l1 * axis(x1[0])).norm(), 1e-12);
  EXPECT_LT((straight.platform - sim::platform_position(p, x1[0], x1[1])).norm(), 1e-12);
}

// Each boom's drawn centre line is its root plus s e + k w(s) n, root tangent along θj.
TEST(BoomMesh, ClampedFreeCentreLinesFollowTheExaggeratedDeflection) {
  const sim::VehicleParameters p = clamped_free();
  const sim::Vector6 x1 = bent_state();
  const double k = 3;
  BoomMesh mesh;
  mesh.build(p, x1, k);
  for (int j = 0; j < 2; ++j) {
    const std::vector<Vector2d>& line = mesh.centre_lines[j];
    const double l = j == 0 ? p.l1 : p.l2;
    const std::size_t last = line.size() - 1;
    for (std::size_t i = 0; i <= last; ++i) {
      const double s = l * static_cast<double>(i) / static_cast<double>(last);
      const Vector2d expected = line.front() + s * axis(x1[j]) +
                                k * sim::boom_deflection(p, j + 1, x1, s) * normal(x1[j]);
      EXPECT_LT((line[i] - expected).norm(), 1e-9) << j << " " << i;
    }
  }
}

// Pinned-pinned booms are drawn as before: boom 2 from boom 1's undeflected end l1 e1, each centre
// line start + s e + k w(s) n, the pin back from boom 2's far end along boom 2, the platform the
// rigid one; bit for bit the old formula's numbers.
TEST(BoomMesh, PinnedPinnedIsTheRigidFormulaBitForBit) {
  const sim::VehicleParameters p;
  const sim::Vector6 x1 = (sim::Vector6() << 2.0, 0.15, 0.02, -0.004, 0.015, 0.003).finished();
  const double k = 60;
  BoomMesh mesh;
  mesh.reserve();
  mesh.build(p, x1, k);
  Vector2d start(0, 0);
  for (int j = 0; j < 2; ++j) {
    const double l = j == 0 ? p.l1 : p.l2;
    const Vector2d e(std::cos(x1[j]), std::sin(x1[j])), n(-e.y(), e.x());
    const std::vector<Vector2d>& line = mesh.centre_lines[j];
    const int segments = static_cast<int>(line.size()) - 1;
    for (int i = 0; i <= segments; ++i) {
      const double s = l * i / segments;
      const double w = k * sim::boom_deflection(p, j + 1, x1, s);
      const Vector2d expected = start + s * e + w * n;
      EXPECT_EQ(line[i].x(), expected.x()) << j << " " << i;
      EXPECT_EQ(line[i].y(), expected.y()) << j << " " << i;
    }
    start = start + l * e;
  }
  const Vector2d pin = start - p.l2 * Vector2d(std::cos(x1[1]), std::sin(x1[1]));
  EXPECT_EQ(mesh.pin.x(), pin.x());
  EXPECT_EQ(mesh.pin.y(), pin.y());
  // add_pin's second quad starts at the pin's front face centre.
  EXPECT_EQ(mesh.vertices[mesh.part_ends[1] + 6].position, to3(pin) + Vector3f(0, 0, 0.3f));
  for (const double exaggeration : {0.0, 1.0, k}) {
    const DrawnJoints drawn = drawn_joints(p, x1, exaggeration);
    const Vector2d elbow(p.l1 * std::cos(x1[0]), p.l1 * std::sin(x1[0]));
    const Vector2d platform = sim::platform_position(p, x1[0], x1[1]);
    EXPECT_EQ(drawn.knuckle, elbow);
    EXPECT_EQ(drawn.platform, platform);
  }
}

}  // namespace
}  // namespace boomsim::render
