// Tests server/outputs/hydraulic_metrics.cc on a trajectory made here: the fractions of samples at
// the relief, at a stroke end and with the spool saturated counted by hand, the pump's energy of a
// constant power against power × time, the speed limits against K √(p_S − p_T) / A.
#include "server/outputs/hydraulic_metrics.h"

#include <cmath>

#include <gtest/gtest.h>

namespace boomsim::server {
namespace {

TEST(HydraulicMetrics, CountTheSamplesAndIntegrateThePumpsPower) {
  Job job;
  sim::ActuatorSettings& a = job.scenario.actuators;
  a.kind = sim::ActuatorKind::hydraulic;
  a.hydraulic.cylinders[0] = {{0.8, -0.6}, {2.5, -0.35}, 0.16, 0.09, {2.4, 4.0}};
  a.hydraulic.cylinders[1] = {{-1.2, 0.4}, {1.0, 0.35}, 0.125, 0.07, {1.4, 2.6}};
  sim::Trajectory traj;
  for (int i = 0; i <= 10; ++i) {
    sim::Sample s;
    s.t = 0.1 * i;
    s.hydraulic.length = {3.0, i == 10 ? 2.6 : 2.0};       // cylinder 2 at its end once
    s.hydraulic.spool_command = {i < 4 ? 1.0 : 0.5, 0.0};  // cylinder 1 saturated 4 times
    s.hydraulic.relief_flow = {0, i % 5 == 0 ? 1e-4 : 0};  // cylinder 2 at the relief 3 times
    s.hydraulic.supply_power = {2000, 0};
    s.hydraulic.pressures << 1e7, 2e7, 2.7e7, 1e6;
    s.hydraulic.speed = {0.1, -0.2};
    traj.samples.push_back(s);
  }
  const nlohmann::json m = hydraulic_metrics(job, traj);
  ASSERT_TRUE(m["applies"].get<bool>());
  EXPECT_DOUBLE_EQ(m["cylinder1"]["fraction_spool_saturated"].get<double>(), 4.0 / 11);
  EXPECT_DOUBLE_EQ(m["cylinder2"]["fraction_at_stroke_end"].get<double>(), 1.0 / 11);
  EXPECT_DOUBLE_EQ(m["cylinder2"]["fraction_at_relief"].get<double>(), 3.0 / 11);
  EXPECT_DOUBLE_EQ(m["cylinder1"]["fraction_at_relief"].get<double>(), 0);
  EXPECT_NEAR(m["cylinder1"]["supply_energy"].get<double>(), 2000 * 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(m["cylinder2"]["peak_pressure_A"].get<double>(), 2.7e7);
  EXPECT_DOUBLE_EQ(m["cylinder2"]["peak_retracting_speed"].get<double>(), 0.2);
  const sim::HydraulicSupply& o = a.hydraulic.supply;
  const double flow = o.valve_rated_flow / std::sqrt(o.valve_rated_drop) *
                      std::sqrt(o.supply_pressure - o.tank_pressure);
  EXPECT_NEAR(m["cylinder1"]["extending_speed_limit"].get<double>(),
              flow / (std::acos(-1.0) / 4 * 0.16 * 0.16), 1e-12);
  Job torque;
  EXPECT_FALSE(hydraulic_metrics(torque, traj)["applies"].get<bool>());
}

}  // namespace
}  // namespace boomsim::server
