// Tests server/study/study_labels.cc: a varied key's title from its job key row, a metric
// path's words and unit.
#include "server/study/study_labels.h"

#include <gtest/gtest.h>

namespace boomsim::server {
namespace {

TEST(StudyLabels, AKeysTitleIsItsRowsMeaningAndUnit) {
  EXPECT_EQ(key_title("vehicle.load"), "vehicle.load: platform and load at the tip [kg]");
  EXPECT_EQ(key_title("controller.c1"), "controller.c1: backstepping gains [1/s]");
  EXPECT_EQ(key_title("disturbance.wind_speed"),
            "disturbance.wind_speed: horizontal wind in the boom plane, + along x [m/s]");
  EXPECT_EQ(key_title("nothing.here"), "nothing.here");
  EXPECT_EQ(key_title("plain"), "plain");
}

TEST(StudyLabels, AMetricPathIsNamedInWordsWithItsUnit) {
  EXPECT_EQ(metric_label("platform_path.cross_track.max_abs_after_first_second").with_unit(),
            "platform path cross-track, max |·| after the first second [m]");
  EXPECT_EQ(metric_label("settling_time.theta2").with_unit(), "θ2, settling time [s]");
  EXPECT_EQ(metric_label("max_abs_after_settle.platform").with_unit(),
            "platform distance, max |error| after settling [m]");
  EXPECT_EQ(metric_label("rms.theta1").with_unit(), "θ1, RMS error [rad]");
  EXPECT_EQ(metric_label("overshoot_percent.x").with_unit(), "platform x overshoot [%]");
  EXPECT_EQ(metric_label("peak_joint_torque.Q2").with_unit(), "peak joint torque Q2 [N·m]");
  EXPECT_EQ(metric_label("peak_abs_Q.Q4").with_unit(), "peak |Q4| [N]");
  EXPECT_EQ(metric_label("peak_deflection.boom2.value").with_unit(),
            "peak deflection of boom2 [m]");
  // A path it does not know: its words, no unit.
  EXPECT_EQ(metric_label("lyapunov_check.worst_violation").with_unit(),
            "lyapunov check.worst violation");
}

}  // namespace
}  // namespace boomsim::server
