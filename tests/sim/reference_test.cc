// Tests sim/reference.cc: each kind's ṙ and r̈ are the derivatives of its r.
#include "sim/reference.h"

#include <gtest/gtest.h>

namespace boomsim::sim {
namespace {

void expect_consistent_derivatives(const Reference& ref, double t) {
  const double h = 1e-5;
  const ReferenceSample a = evaluate(ref, t - h), b = evaluate(ref, t + h), c = evaluate(ref, t);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(c.r_dot[i], (b.r[i] - a.r[i]) / (2 * h), 1e-7)
        << to_string(ref.kind()) << " t=" << t;
    EXPECT_NEAR(c.r_ddot[i], (b.r_dot[i] - a.r_dot[i]) / (2 * h), 1e-6)
        << to_string(ref.kind()) << " t=" << t;
  }
}

TEST(Reference, PaperRampIsThePapersReference) {
  const ReferenceSample s = evaluate(Reference{}, 30.0);
  EXPECT_DOUBLE_EQ(s.r[0], 2 * std::numbers::pi / 3);
  EXPECT_DOUBLE_EQ(s.r[1], std::numbers::pi / 6);  // π·30/180
  EXPECT_DOUBLE_EQ(s.r_dot[1], std::numbers::pi / 180);
  EXPECT_EQ(s.r.tail<4>().norm() + s.r_dot.tail<4>().norm() + s.r_ddot.norm(), 0.0);
}

TEST(Reference, DerivativesMatchFiniteDifferences) {
  const Reference ramp{Ramp{.theta1_rate = -0.02}};
  const Reference quintic{Quintic{.start_time = 1.0, .end_time = 4.0}};
  for (const Reference& ref : {Reference{}, ramp, quintic}) {
    for (double t : {0.5, 1.7, 2.5, 3.9, 6.0}) expect_consistent_derivatives(ref, t);
  }
}

TEST(Reference, QuinticMovesRestToRest) {
  const Reference q{
      Quintic{.theta2_start = 0.2, .theta2_end = 0.9, .start_time = 2, .end_time = 6}};
  const ReferenceSample before = evaluate(q, 1.0), after = evaluate(q, 7.0), mid = evaluate(q, 4.0);
  EXPECT_DOUBLE_EQ(before.r[1], 0.2);
  EXPECT_DOUBLE_EQ(after.r[1], 0.9);
  EXPECT_NEAR(mid.r[1], 0.55, 1e-15);  // symmetric about the middle
  EXPECT_EQ(before.r_dot[1], 0.0);
  EXPECT_EQ(after.r_dot[1], 0.0);
  EXPECT_NEAR(evaluate(q, 6.0).r_ddot[1], 0.0, 1e-12);
}

// The job reader names the kind before its keys: a kind other than the present one starts from
// its defaults, and the same kind keeps what it has.
TEST(Reference, AKindSetStartsFromItsDefaults) {
  Reference ref{Quintic{.theta2_end = 1.1, .shaping = {.shaper = Shaper::zv}}};
  EXPECT_EQ(ref.kind(), ReferenceKind::quintic);
  ref.set_kind(ReferenceKind::quintic);
  EXPECT_EQ(std::get<Quintic>(ref.form).theta2_end, 1.1);
  ref.set_kind(ReferenceKind::ramp);
  EXPECT_EQ(ref.kind(), ReferenceKind::ramp);
  EXPECT_EQ(std::get<Ramp>(ref.form), Ramp{});
  EXPECT_EQ(ref.shaping(), nullptr);
  EXPECT_EQ(ref.path(), nullptr);
  ref.set_kind(ReferenceKind::quintic);
  EXPECT_EQ(std::get<Quintic>(ref.form), Quintic{});
  ref.set_kind(ReferenceKind::platform_path);
  ASSERT_NE(ref.path(), nullptr);
  EXPECT_EQ(*ref.path(), PlatformPath{});
  EXPECT_EQ(*ref.shaping(), Shaping{});
  EXPECT_EQ(Reference{}.kind(), ReferenceKind::paper_ramp);
}

}  // namespace
}  // namespace boomsim::sim
