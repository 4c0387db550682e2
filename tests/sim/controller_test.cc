// Tests sim/controller.cc: law (6) feedback-linearises the matched plant; actuation masks Q.
#include "sim/controller.h"

#include <gtest/gtest.h>

namespace boomsim::sim {
namespace {

const Vector6 kX1 = (Vector6() << 2.1, 0.4, 0.003, -0.001, 0.002, 0.0005).finished();
const Vector6 kX2 = (Vector6() << 0.1, -0.2, 0.05, 0.01, -0.03, 0.02).finished();

TEST(Backstepping, GivesTheDesignedErrorDynamicsOnTheMatchedPlant) {
  for (ModelVariant m : {ModelVariant::paper, ModelVariant::consistent, ModelVariant::full}) {
    ControllerSettings c;
    c.c1 = 7;
    c.c2 = 3;
    c.model.model = m;
    const Reference quintic{Quintic{}};
    const ReferenceSample ref = evaluate(quintic, 4.0);
    const Vector6 Q = Controller(c).forces(kX1, kX2, ref);
    const Vector6 acc = BoomModel(c.model).accelerations(kX1, kX2, Q);
    // ż2 = ẋ2 + c1 ż1 − r̈ must equal −z1 − c2 z2.
    const TrackingErrors e = tracking_errors(c.c1, kX1, kX2, ref);
    const Vector6 z2_dot = acc + c.c1 * (kX2 - ref.r_dot) - ref.r_ddot;
    EXPECT_LT((z2_dot - (-e.z1 - c.c2 * e.z2)).norm(), 1e-9) << to_string(m);
  }
}

TEST(Backstepping, JointsActuationAppliesOnlyTheJointTorques) {
  ControllerSettings full, joints;
  joints.actuation = Actuation::joints;
  const ReferenceSample ref = evaluate(Reference{}, 1.0);
  const Vector6 a = Controller(full).forces(kX1, kX2, ref);
  const Vector6 b = Controller(joints).forces(kX1, kX2, ref);
  EXPECT_EQ(a.head<2>(), b.head<2>());
  EXPECT_EQ(b.tail<4>().norm(), 0.0);
  EXPECT_GT(a.tail<4>().norm(), 0.0);
}

TEST(Backstepping, UsesTheControllersOwnModel) {
  ControllerSettings heavy;
  heavy.model.load = 200;
  const ReferenceSample ref = evaluate(Reference{}, 1.0);
  EXPECT_NE(Controller(ControllerSettings{}).forces(kX1, kX2, ref)[0],
            Controller(heavy).forces(kX1, kX2, ref)[0]);
}

TEST(NoController, AppliesNothing) {
  ControllerSettings none;
  none.kind = ControllerKind::none;
  EXPECT_EQ(Controller(none).forces(kX1, kX2, evaluate(Reference{}, 0)).norm(), 0.0);
}

TEST(Lyapunov, IsHalfTheSquaredBacksteppingErrors) {
  const ReferenceSample ref = evaluate(Reference{}, 2.0);
  const Vector6 z1 = kX1 - ref.r;
  const Vector6 z2 = kX2 + 20 * z1 - ref.r_dot;
  EXPECT_DOUBLE_EQ(lyapunov_function(20, kX1, kX2, ref), 0.5 * (z1.dot(z1) + z2.dot(z2)));
}

}  // namespace
}  // namespace boomsim::sim
