// Tests sim/hydraulics.cc and the hydraulic runs of sim/simulate.cc against references built
// here: the cylinders' length gradient against central differences of pivots placed on the bent
// booms by boom_point and boom_slope; a held pose against the closed-form statics with moment arms
// from cross products; the shut valve's chambers against p − p0 = −β ln(V/V0) and its
// oscillation against ω_h = √(β (A_A²/V_A + A_B²/V_B) / m_eq), the energy of booms and oil
// together against its start, and with the valves open the ports' power against the energy the
// booms gain and the oil stores; a saturated spool's speed against
// K √(p_S − p_T) / A; the relief and the end stops.
#include "sim/hydraulics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "sim/model.h"
#include "sim/simulate.h"
#include "tests/sim/hydraulic_fixture.h"

namespace boomsim::sim {
namespace {

using namespace testing;

// A pivot at (s, d) on boom j placed from the model's own kinematics: the bent centre line's
// point and the normal turned by the slope (first order), as docs/VEHICLE.md defines it.
Eigen::Vector2d pivot(const VehicleParameters& p, int boom, double s, double d, const Vector6& x1) {
  const double theta = x1[boom == 1 ? 0 : 1];
  const Eigen::Vector2d e(std::cos(theta), std::sin(theta)), n(-std::sin(theta), std::cos(theta));
  return boom_point(p, boom, x1, s) + d * (n - boom_slope(p, boom, x1, s) * e);
}

double reference_length(const VehicleParameters& p, const HydraulicSettings& h, int j,
                        const Vector6& x1) {
  const Cylinder& c = h.cylinders[j];
  const Eigen::Vector2d base =
      j == 0 ? Eigen::Vector2d(c.base[0], c.base[1]) : pivot(p, 1, p.l1 + c.base[0], c.base[1], x1);
  return (pivot(p, j + 1, c.rod_end[0], c.rod_end[1], x1) - base).norm();
}

TEST(CylinderGeometry, LengthAndGradientMatchPivotsOnTheBentBoomsInBothFamilies) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> q(-0.05, 0.05), angle(-0.2, 0.2);
  const HydraulicSettings h = example_cylinders();
  for (ModeFamily modes : {ModeFamily::pinned_pinned, ModeFamily::clamped_free}) {
    const VehicleParameters p = vehicle(modes, 2e7);
    for (int trial = 0; trial < 20; ++trial) {
      Vector6 x1;
      x1 << kPoseTheta1 + angle(rng), kPoseTheta2 + angle(rng), q(rng), q(rng), q(rng), q(rng);
      for (int j = 0; j < 2; ++j) {
        const CylinderGeometry g = cylinder_geometry(p, h.cylinders[j], j + 1, x1);
        EXPECT_NEAR(g.length, reference_length(p, h, j, x1), 1e-12);
        for (int k = 0; k < 6; ++k) {
          const double step = 1e-6;
          Vector6 up = x1, down = x1;
          up[k] += step;
          down[k] -= step;
          const double difference =
              (reference_length(p, h, j, up) - reference_length(p, h, j, down)) / (2 * step);
          EXPECT_NEAR(g.gradient[k], difference, 1e-8)
              << "cylinder " << j + 1 << " coordinate " << k;
        }
      }
    }
  }
}

// |(pin → pivot) × û|: the distance of the cylinder's line from the joint's pin.
double moment_arm(const Eigen::Vector2d& pin, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d u = (b - a).normalized(), r = a - pin;
  return std::abs(r.x() * u.y() - r.y() * u.x());
}

TEST(Hydraulics, AHeldPoseMatchesTheStaticsOfGravityAboutEachJoint) {
  Scenario s = held_pose(6e8);  // the paper's booms: their sag moves the pivots by ~1e-5 m
  s.initial.x1[1] += 0.01;      // start off the pose: the loop brings it back and holds it
  s.solver.duration = 12;
  const auto run = simulate(s);
  ASSERT_TRUE(run) << run.error().message;
  const Sample& last = run->samples.back();
  EXPECT_LT(last.x2.head<2>().cwiseAbs().maxCoeff(), 1e-4);  // at rest, near enough
  const VehicleParameters& p = s.vehicle;
  const double t1 = last.x1[0], t2 = last.x1[1], g = p.g;
  // Boom 2 and the load about joint 2, then everything about joint 1.
  const double tau2 = (0.5 * p.m2 + p.load) * g * p.l2 * std::cos(t2);
  const double tau1 = (0.5 * p.m1 + p.m2 + p.load) * g * p.l1 * std::cos(t1) + tau2;
  const HydraulicSettings& h = s.actuators.hydraulic;
  const Vector6 x1 = last.x1;
  const Eigen::Vector2d joint2 = boom_point(p, 1, x1, p.l1);
  const Eigen::Vector2d base2 =
      pivot(p, 1, p.l1 + h.cylinders[1].base[0], h.cylinders[1].base[1], x1);
  const Eigen::Vector2d rod2 =
      pivot(p, 2, h.cylinders[1].rod_end[0], h.cylinders[1].rod_end[1], x1);
  const Eigen::Vector2d base1(h.cylinders[0].base[0], h.cylinders[0].base[1]);
  const Eigen::Vector2d rod1 =
      pivot(p, 1, h.cylinders[0].rod_end[0], h.cylinders[0].rod_end[1], x1);
  // Cylinder 2 acts between the booms (no moment about joint 1 from it on the whole system).
  const double F2 = tau2 / moment_arm(joint2, base2, rod2);
  const double F1 = tau1 / moment_arm(Eigen::Vector2d::Zero(), base1, rod1);
  const Eigen::Vector2d measured = pressure_forces(h, last.hydraulic.pressures);
  std::printf("held: F1 %.6g N (statics %.6g), F2 %.6g N (statics %.6g)\n", measured[0], F1,
              measured[1], F2);
  // To the truncation of the bending: the rigid statics leave out the modes' sag (~1e-5 m at
  // pivots half a metre from the line of action).
  EXPECT_NEAR(std::abs(measured[1]), std::abs(F2), 1e-3 * std::abs(F2));
  EXPECT_NEAR(std::abs(measured[0]), std::abs(F1), 1e-3 * std::abs(F1));
}

TEST(Hydraulics, ASampledInnerLoopHoldsThePoseAsTheContinuousOneDoes) {
  Scenario s = held_pose(6e8);
  s.initial.x1[1] += 0.01;
  s.solver.duration = 12;
  const auto continuous = simulate(s);
  s.controller.timing = SampledTiming{0.002, 0.001};
  s.solver.method = IntegrationMethod::erk;
  const auto sampled = simulate(s);
  ASSERT_TRUE(continuous && sampled);
  const Eigen::Vector2d a =
      pressure_forces(s.actuators.hydraulic, continuous->samples.back().hydraulic.pressures);
  const Eigen::Vector2d b =
      pressure_forces(s.actuators.hydraulic, sampled->samples.back().hydraulic.pressures);
  std::printf("held, sampled at 2 ms with 1 ms delay: F %.6g, %.6g N (continuous %.6g, %.6g)\n",
              b[0], b[1], a[0], a[1]);
  EXPECT_LT(sampled->samples.back().x2.head<2>().cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_NEAR(b[1], a[1], 1e-3 * std::abs(a[1]));
  EXPECT_NEAR(b[0], a[0], 1e-3 * std::abs(a[0]));
  EXPECT_GT(sampled->stats.controller_ticks, 5000);
}

// Both spools shut and held there (no force loop, a reference at rest), no leakage or friction:
// the chambers are closed volumes of oil.
Scenario shut_valves(double bore1) {
  // Stiff booms: joint 2 held where boom 1 is (with the paper's 6e8 N m², boom 1's bending
  // under cylinder 1's lever couples into the mode: 23.1 rad/s measured).
  Scenario s = held_pose(6e10);
  s.controller.kind = ControllerKind::none;
  s.actuators.hydraulic.cylinders[0].bore = bore1;
  s.actuators.hydraulic.force_gain = {0, 0};
  s.solver.rtol = 1e-10;
  s.solver.atol = 1e-12;
  return s;
}

TEST(Hydraulics, ShutChambersFollowTheBulkModulusExactly) {
  Scenario s = shut_valves(0.16);
  s.initial.x2[1] = 0.02;  // a push: both cylinders ring against their oil
  s.solver.duration = 2;
  const auto run = simulate(s);
  ASSERT_TRUE(run) << run.error().message;
  const HydraulicSupply& o = s.actuators.hydraulic.supply;
  double worst = 0, swing = 0;
  for (int j = 0; j < 2; ++j) {
    const Cylinder& c = s.actuators.hydraulic.cylinders[j];
    const auto volumes = [&](const Sample& x) {
      return Eigen::Vector2d(
          o.dead_volume + c.piston_area() * (x.hydraulic.length[j] - c.stroke[0]),
          o.dead_volume + c.annulus_area() * (c.stroke[1] - x.hydraulic.length[j]));
    };
    const Sample& first = run->samples.front();
    for (const Sample& x : run->samples) {
      for (int side = 0; side < 2; ++side) {
        const double p0 = first.hydraulic.pressures[2 * j + side];
        const double expected =
            p0 - o.bulk_modulus * std::log(volumes(x)[side] / volumes(first)[side]);
        worst = std::max(worst, std::abs(x.hydraulic.pressures[2 * j + side] - expected));
        swing = std::max(swing, std::abs(x.hydraulic.pressures[2 * j + side] - p0));
      }
    }
  }
  std::printf("shut chambers: worst |p - p_closed_form| %.3g Pa, pressure swing %.3g Pa\n", worst,
              swing);
  EXPECT_GT(swing, 1e5);  // the test sees the oil work
  EXPECT_LT(worst, 1e-6 * swing);
}

TEST(Hydraulics, AShutCylinderRingsAtItsHydraulicNaturalFrequency) {
  // Cylinder 1 two metres across: joint 1 is as good as locked, so that cylinder 2 rings alone,
  // with boom 2 and the load as its load (θ1 held: m_eq = M̄22 / (∂L2/∂θ2)²).
  Scenario s = shut_valves(2.0);
  s.initial.x2[1] = 1e-3;
  s.solver.duration = 3;
  s.solver.sample_interval = 1e-3;
  const auto run = simulate(s);
  ASSERT_TRUE(run) << run.error().message;
  const HydraulicSettings& h = s.actuators.hydraulic;
  const VehicleParameters& p = s.vehicle;
  const Cylinder& c = h.cylinders[1];
  const double L = run->samples.front().hydraulic.length[1];
  const double AA = c.piston_area(), AB = c.annulus_area(), V0 = h.supply.dead_volume;
  const double k = h.supply.bulk_modulus * (AA * AA / (V0 + AA * (L - c.stroke[0])) +
                                            AB * AB / (V0 + AB * (c.stroke[1] - L)));
  const Vector6 x1 = s.initial.x1;
  const double arm =
      moment_arm(boom_point(p, 1, x1, p.l1), pivot(p, 1, p.l1 + c.base[0], c.base[1], x1),
                 pivot(p, 2, c.rod_end[0], c.rod_end[1], x1));
  const double G22 = (p.m2 / 3 + p.load) * p.l2 * p.l2;  // boom 2 and the load about joint 2
  const double omega = std::sqrt(k / (G22 / (arm * arm)));
  // The period from the upward zero crossings of θ̇2, interpolated.
  std::vector<double> crossings;
  for (std::size_t i = 1; i < run->samples.size(); ++i) {
    const double a = run->samples[i - 1].x2[1], b = run->samples[i].x2[1];
    if (a < 0 && b >= 0)
      crossings.push_back(run->samples[i - 1].t +
                          (run->samples[i].t - run->samples[i - 1].t) * a / (a - b));
  }
  ASSERT_GE(crossings.size(), 3u);
  const double period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  const double measured = 2 * std::numbers::pi / period;
  const auto modes = hydraulic_modes(p, h, x1[0], x1[1]);
  std::printf("shut cylinder 2: %.6g rad/s measured, closed form %.6g, hydraulic_modes %.6g\n",
              measured, omega, modes[1].omega);
  // Left out of the closed form: gravity's stiffness and the force's own, F ∂²L/∂θ², each
  // a few tenths of a percent of β A²/V · arm² here.
  EXPECT_NEAR(measured, omega, 0.02 * omega);
  EXPECT_NEAR(modes[1].omega, omega, 1e-9 * omega);
}

TEST(Hydraulics, ShutChambersAndTheBoomsKeepTheirEnergy) {
  // No damping, friction or leakage: the plant's T + V and the oil's energy, in closed form for a
  // closed chamber (p = p0 − β ln(V/V0), so the oil has given up ∫ p dV = p0 (V − V0) −
  // β (V ln(V/V0) − V + V0) as work on the piston), sum to a constant.
  Scenario s = shut_valves(0.16);
  s.vehicle.damping = {0, 0};
  s.controller.model = s.vehicle;
  s.initial.x2[1] = 0.02;
  s.solver.duration = 1;
  const auto run = simulate(s);
  ASSERT_TRUE(run) << run.error().message;
  const HydraulicSupply& o = s.actuators.hydraulic.supply;
  const Sample& first = run->samples.front();
  auto oil = [&](const Sample& x) {
    double work = 0;
    for (int j = 0; j < 2; ++j) {
      const Cylinder& c = s.actuators.hydraulic.cylinders[j];
      const double V[2] = {c.piston_area() * (x.hydraulic.length[j] - c.stroke[0]),
                           c.annulus_area() * (c.stroke[1] - x.hydraulic.length[j])};
      const double V0[2] = {c.piston_area() * (first.hydraulic.length[j] - c.stroke[0]),
                            c.annulus_area() * (c.stroke[1] - first.hydraulic.length[j])};
      for (int side = 0; side < 2; ++side) {
        const double v = o.dead_volume + V[side], v0 = o.dead_volume + V0[side];
        const double p0 = first.hydraulic.pressures[2 * j + side];
        work += p0 * (v - v0) - o.bulk_modulus * (v * std::log(v / v0) - v + v0);
      }
    }
    return -work;  // what the oil still holds, from its energy at t = 0
  };
  double worst = 0, exchanged = 0;
  for (const Sample& x : run->samples) {
    worst = std::max(worst, std::abs(x.energy + oil(x) - first.energy));
    exchanged = std::max(exchanged, std::abs(oil(x)));
  }
  std::printf("energy: worst |ΔE_booms + ΔE_oil| %.3g J, oil's energy exchanged up to %.3g J\n",
              worst, exchanged);
  EXPECT_GT(exchanged, 10.0);
  EXPECT_LT(worst, 1e-5 * exchanged);
}

// With the valves open during a move (no damping, friction or leakage): the hydraulic power in
// at the cylinders' ports, p_A Q_A − p_B Q_B less what the reliefs pass, is the booms' energy
// gained plus what the oil stores as it is compressed, ∫ (V/β) p dp, each integrated over
// 0.1 ms samples by the trapezoid rule; the pistons' work ∫ F L̇ dt alone is the booms' energy;
// and the pump gives at least the ports' power (the metering edges lose the rest).
TEST(Hydraulics, WithTheValvesOpenThePortsPowerIsTheBoomsEnergyAndTheOilsStore) {
  Scenario s = held_pose(6e8);
  s.vehicle.damping = {0, 0};
  s.controller.model = s.vehicle;
  Quintic move;  // within both strokes, slow enough that no relief opens
  move.theta1_start = kPoseTheta1;
  move.theta1_end = kPoseTheta1 + 0.05;
  move.theta2_start = kPoseTheta2;
  move.theta2_end = kPoseTheta2 + 0.2;
  move.start_time = 0.1;
  move.end_time = 1.6;
  s.reference.form = move;
  s.solver.duration = 2;
  s.solver.sample_interval = 1e-4;
  s.solver.rtol = 1e-10;
  s.solver.atol = 1e-12;
  const auto run = simulate(s);
  ASSERT_TRUE(run) << run.error().message;
  const HydraulicSettings& h = s.actuators.hydraulic;
  const HydraulicSupply& o = h.supply;
  struct Powers {
    double ports = 0, piston = 0, supply = 0;
  };
  auto powers = [&](const Sample& x) {
    const HydraulicForces f =
        hydraulic_forces(s.vehicle, h, x.x1, x.x2, {x.hydraulic.pressures, x.hydraulic.spool});
    Powers out;
    for (int j = 0; j < 2; ++j) {
      const double pA = x.hydraulic.pressures[2 * j], pB = x.hydraulic.pressures[2 * j + 1];
      out.ports += pA * (f.valve_flow[2 * j] - f.relief_flow[2 * j]) -
                   pB * (f.valve_flow[2 * j + 1] + f.relief_flow[2 * j + 1]);
      out.piston += x.hydraulic.force[j] * x.hydraulic.speed[j];
      out.supply += x.hydraulic.supply_power[j];
    }
    return out;
  };
  auto volumes = [&](const Sample& x, int j) {
    const Cylinder& c = h.cylinders[j];
    return std::array<double, 2>{
        o.dead_volume + c.piston_area() * (x.hydraulic.length[j] - c.stroke[0]),
        o.dead_volume + c.annulus_area() * (c.stroke[1] - x.hydraulic.length[j])};
  };
  double ports = 0, piston = 0, supply = 0, stored = 0, flowed = 0, low_p = 1e300, relief = 0;
  for (std::size_t k = 0; k + 1 < run->samples.size(); ++k) {
    const Sample &a = run->samples[k], &b = run->samples[k + 1];
    const double dt = b.t - a.t;
    const Powers pa = powers(a), pb = powers(b);
    ports += 0.5 * dt * (pa.ports + pb.ports);
    piston += 0.5 * dt * (pa.piston + pb.piston);
    supply += 0.5 * dt * (pa.supply + pb.supply);
    flowed += 0.5 * dt * (std::abs(pa.ports) + std::abs(pb.ports));
    for (int j = 0; j < 2; ++j) {
      const auto va = volumes(a, j), vb = volumes(b, j);
      for (int side = 0; side < 2; ++side) {
        const double p0 = a.hydraulic.pressures[2 * j + side],
                     p1 = b.hydraulic.pressures[2 * j + side];
        stored += 0.25 * (va[side] + vb[side]) * (p0 + p1) * (p1 - p0) / o.bulk_modulus;
        low_p = std::min(low_p, p1);
      }
      relief = std::max(relief, std::abs(b.hydraulic.relief_flow[j]));
    }
  }
  const double gained = run->samples.back().energy - run->samples.front().energy;
  std::printf(
      "open valves: ports %.6g J = booms %.6g J + oil %.6g J (off by %.3g J); pistons %.6g J (off "
      "by "
      "%.3g J); pump %.6g J; |port power| integrated %.4g J; lowest pressure %.4g Pa\n",
      ports, gained, stored, ports - gained - stored, piston, piston - gained, supply, flowed,
      low_p);
  EXPECT_GT(std::abs(gained), 1e3);  // the move lifted the load: work was done
  EXPECT_GT(low_p, 1e5);             // no chamber near cavitation, where ṗ is scaled down
  EXPECT_LT(relief, 1e-12);          // and no relief open
  // The trapezoid rule on 0.1 ms samples of smooth power: measured 2e-8 and 7e-7 of `flowed`.
  EXPECT_NEAR(ports, gained + stored, 1e-6 * flowed);
  EXPECT_NEAR(piston, gained, 1e-5 * flowed);
  EXPECT_GT(supply, ports);
}

TEST(Hydraulics, ASaturatedSpoolBoundsTheSpeedAndTheReliefAndEndStopsHold) {
  Scenario s = held_pose(6e8);
  Quintic move;  // far past cylinder 2's stroke, fast: the spool saturates and the stop is hit
  move.theta1_start = move.theta1_end = kPoseTheta1;
  move.theta2_start = kPoseTheta2;
  move.theta2_end = kPoseTheta2 + 1.2;
  move.start_time = 0.2;
  move.end_time = 1.2;
  s.reference.form = move;
  s.controller.kp = {4.9e6, 2.5e6};  // ten times the held pose's: the force demand is large
  s.actuators.hydraulic.cylinders[1].stroke = {1.8, 2.3};  // L2 starts at 2.04 m
  s.solver.duration = 4;
  s.solver.sample_interval = 1e-3;
  const auto run = simulate(s);
  ASSERT_TRUE(run) << run.error().message;
  const HydraulicSettings& h = s.actuators.hydraulic;
  const HydraulicSupply& o = h.supply;
  const double flow = o.valve_coefficient() * std::sqrt(o.supply_pressure - o.tank_pressure);
  double saturated = 0, peak_p = 0, low_p = 1e300, ratio = 0;
  long checked = 0;
  const auto modes = hydraulic_modes(s.vehicle, h, kPoseTheta1, kPoseTheta2);
  for (int j = 0; j < 2; ++j) {
    const Cylinder& c = h.cylinders[j];
    const double out = flow / c.piston_area(), in = flow / c.annulus_area();
    // How far a stop may yield: the largest pressure force held by its stiffness, and a load of
    // m_eq arriving at 1.2 times the speed bound, its kinetic energy taken by the stiffness.
    const double slack = o.relief_pressure * c.piston_area() / kEndStopStiffness +
                         1.2 * std::max(out, in) * std::sqrt(modes[j].mass / kEndStopStiffness);
    for (const Sample& x : run->samples) {
      const double v = x.hydraulic.speed[j];
      ratio = std::max(ratio, v > 0 ? v / out : -v / in);
      // Where the chamber being filled is not decompressing (ṗ ≥ 0), A |L̇| is at most the
      // valve's flow into it, K |u| √(p_S − p) ≤ K √(p_S − p_T): exactly.
      const HydraulicForces f =
          hydraulic_forces(s.vehicle, h, x.x1, x.x2, {x.hydraulic.pressures, x.hydraulic.spool});
      const int filled = v > 0 ? 2 * j : 2 * j + 1;
      if (f.pressure_rate[filled] >= 0 && x.hydraulic.pressures[filled] >= o.tank_pressure) {
        ++checked;
        EXPECT_LE(std::abs(v), (v > 0 ? out : in) * (1 + 1e-9))
            << "cylinder " << j + 1 << " at t = " << x.t;
      }
      EXPECT_GE(x.hydraulic.length[j], c.stroke[0] - slack);
      EXPECT_LE(x.hydraulic.length[j], c.stroke[1] + slack);
      saturated = std::max(saturated, std::abs(x.hydraulic.spool[j]));
      for (int side = 0; side < 2; ++side) {
        peak_p = std::max(peak_p, x.hydraulic.pressures[2 * j + side]);
        low_p = std::min(low_p, x.hydraulic.pressures[2 * j + side]);
      }
    }
  }
  double at_stop = -1;
  for (const Sample& x : run->samples) {
    const Cylinder& c = h.cylinders[1];
    at_stop = std::max(
        {at_stop, x.hydraulic.length[1] - c.stroke[1], c.stroke[0] - x.hydraulic.length[1]});
  }
  std::printf(
      "saturated: %ld samples checked; spool %.4g, speed up to %.4g of K sqrt(p_S - p_T) / A, peak "
      "pressure "
      "%.6g Pa (relief %.6g), lowest %.4g Pa, past the stroke's end by %.3g m\n",
      checked, saturated, ratio, peak_p, o.relief_pressure, low_p, at_stop);
  // Beyond the bound only while the filled chamber decompresses (its oil adds (V/β)|ṗ|) or
  // cavitates under an overrunning load (the cavity is not tracked): `ratio` says how far.
  EXPECT_GT(checked, 1000);
  EXPECT_GT(saturated, 0.999);           // the spool did saturate
  EXPECT_GT(at_stop, 0);                 // the stop was reached
  EXPECT_GT(peak_p, o.supply_pressure);  // the relief was needed
  EXPECT_LE(peak_p, o.relief_pressure);  // and held
  EXPECT_GT(low_p, -1e-3);  // no negative absolute pressure (0 to the integrator's rounding)
}

}  // namespace
}  // namespace boomsim::sim
