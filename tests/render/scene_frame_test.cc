// Tests render/scene_frame.cc: the frame state's platform (true with bending, as drawn with the
// exaggeration, the reference rigid) and the follow camera aimed at the platform as drawn.
#include "render/scene_frame.h"

#include <gtest/gtest.h>

#include "render/scene_geometry.h"
#include "sim/model.h"

namespace boomsim::render {
namespace {

using Eigen::Vector2d;

// Two samples 0.1 s apart of a bent state at rest, the reference its rigid pose.
sim::Trajectory still_trajectory(sim::ModeFamily modes, const sim::Vector6& x1) {
  sim::Trajectory t;
  t.vehicle.model = sim::ModelVariant::full;
  t.vehicle.modes = modes;
  for (const double at : {0.0, 0.1}) {
    sim::Sample s;
    s.t = at;
    s.x1 = x1;
    s.r << x1[sim::kTheta1], x1[sim::kTheta2], 0, 0, 0, 0;
    s.platform = sim::platform_position(t.vehicle, x1[sim::kTheta1], x1[sim::kTheta2]);
    s.platform_ref = s.platform;
    t.samples.push_back(s);
  }
  return t;
}

sim::Vector6 bent_state() {
  sim::Vector6 x1;
  x1 << 2.0, 0.15, 0.25, -0.03, 0.3, 0.03;
  return x1;
}

TEST(StateAt, ClampedFreePlatformIsTheTrueOneAndDrawnWhereTheBoomsEnd) {
  const sim::Trajectory t = still_trajectory(sim::ModeFamily::clamped_free, bent_state());
  const sim::VehicleParameters& p = t.vehicle;
  for (const double k : {1.0, 5.0}) {
    const FrameState f = state_at(t, 0.05, k);
    EXPECT_LT((f.platform - sim::platform_position(p, bent_state())).norm(), 1e-12);
    EXPECT_LT((f.platform_ref - sim::platform_position(p, 2.0, 0.15)).norm(), 1e-12);
    EXPECT_LT((f.platform_drawn - drawn_joints(p, f.x1, k).platform).norm(), 1e-12) << k;
    EXPECT_LT((drawn_platform(p, f.x1, f.platform, k) - f.platform_drawn).norm(), 1e-12) << k;
  }
  // The bending moves the platform by decimetres, exaggerated by metres.
  EXPECT_GT((state_at(t, 0.05).platform - state_at(t, 0.05).platform_ref).norm(), 0.3);
  EXPECT_LT((state_at(t, 0.05, 1).platform_drawn - state_at(t, 0.05).platform).norm(), 1e-12);
  EXPECT_GT((state_at(t, 0.05, 5).platform_drawn - state_at(t, 0.05).platform).norm(), 1.2);
}

// Pinned-pinned modes vanish at the ends: true, drawn and recorded platform are the rigid one.
TEST(StateAt, PinnedPinnedPlatformIsTheRigidOneWhateverTheExaggeration) {
  sim::Vector6 x1;
  x1 << 2.0, 0.15, 0.02, -0.004, 0.015, 0.003;
  const sim::Trajectory t = still_trajectory(sim::ModeFamily::pinned_pinned, x1);
  const Vector2d rigid = sim::platform_position(t.vehicle, 2.0, 0.15);
  for (const double k : {0.0, 1.0, 60.0}) {
    const FrameState f = state_at(t, 0.05, k);
    EXPECT_EQ(f.platform, rigid);
    EXPECT_EQ(f.platform_drawn, rigid);
    EXPECT_EQ(drawn_platform(t.vehicle, x1, t.samples[0].platform, k), t.samples[0].platform);
  }
}

// The follow camera puts the platform as drawn at the centre of the picture.
TEST(SceneCamera, FollowAimsAtThePlatformAsDrawn) {
  const sim::Trajectory t = still_trajectory(sim::ModeFamily::clamped_free, bent_state());
  VideoSpec spec;
  spec.camera = CameraKind::follow;
  const FrameState f = state_at(t, 0, 5);
  const Eigen::AlignedBox3f bounds(Eigen::Vector3f(-20, -5, -3), Eigen::Vector3f(20, 20, 3));
  const Camera c = scene_camera(spec, bounds, bounds.center(), f);
  const Vector2d centre = c.project({f.platform_drawn.x(), f.platform_drawn.y(), 0});
  EXPECT_NEAR(centre.x(), spec.width / 2.0, 1e-3);
  EXPECT_NEAR(centre.y(), spec.height / 2.0, 1e-3);
}

}  // namespace
}  // namespace boomsim::render
