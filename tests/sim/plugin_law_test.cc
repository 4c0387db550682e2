// Tests sim/plugin_law.cc: opening real plug-ins (the examples' PD, the faulty laws of
// tests/sim/plugins/test_law.c) and what a run makes of each fault: an error, NaN, a step past
// its timeout, a continuous law that keeps state; a wrong ABI or a missing symbol refused by name.
#include "sim/plugin_law.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "sim/controller.h"
#include "sim/simulate.h"
#include "tests/sim/hydraulic_fixture.h"

namespace boomsim::sim {
namespace {

std::string test_law(const std::string& fault) {
  return std::string(BOOMSIM_TEST_PLUGINS) + "/test_law_" + fault + ".so";
}

// The paper's job with the plug-in at `library` as its law, for 0.3 s.
Scenario plugin_scenario(const std::string& library, bool sampled = false) {
  Scenario s;
  s.controller.kind = ControllerKind::plugin;
  s.controller.actuation = Actuation::joints;
  auto opened = open_plugin(library);
  EXPECT_TRUE(opened.has_value()) << opened.error();
  if (opened) s.controller.plugin.opened = *opened;
  s.controller.plugin.library = library;
  s.controller.plugin.step_timeout = 0.2;
  if (sampled) s.controller.timing = SampledTiming{0.01};
  s.solver.duration = 0.3;
  return s;
}

TEST(PluginLaw, OpensALibraryAndRecordsTheHashOfItsBytes) {
  auto opened = open_plugin(BOOMSIM_PAPER_PD);
  ASSERT_TRUE(opened.has_value()) << opened.error();
  EXPECT_EQ((*opened)->path(), BOOMSIM_PAPER_PD);
  ASSERT_EQ((*opened)->sha256().size(), 64u);
  // The same hash again is accepted, another one refused, naming both.
  EXPECT_TRUE(open_plugin(BOOMSIM_PAPER_PD, (*opened)->sha256()).has_value());
  const std::string other(64, '0');
  auto refused = open_plugin(BOOMSIM_PAPER_PD, other);
  ASSERT_FALSE(refused.has_value());
  EXPECT_NE(refused.error().find((*opened)->sha256()), std::string::npos) << refused.error();
  EXPECT_NE(refused.error().find("changed since"), std::string::npos) << refused.error();
}

TEST(PluginLaw, RefusesAnotherAbiAMissingSymbolAndAMissingFileByName) {
  auto abi = open_plugin(test_law("abi"));
  ASSERT_FALSE(abi.has_value());
  EXPECT_NE(abi.error().find(test_law("abi")), std::string::npos) << abi.error();
  EXPECT_NE(abi.error().find("boomsim_controller_abi() is 2, this boomsim's is 1"),
            std::string::npos)
      << abi.error();
  auto symbol = open_plugin(test_law("no_destroy"));
  ASSERT_FALSE(symbol.has_value());
  EXPECT_NE(symbol.error().find("no symbol boomsim_controller_destroy"), std::string::npos)
      << symbol.error();
  auto missing = open_plugin("/nonexistent/law.so");
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().find("/nonexistent/law.so: cannot open it"), std::string::npos);
}

TEST(PluginLaw, CreateHandsTheParametersAndItsRefusalIsTheMessage) {
  PluginSettings settings;
  settings.opened = *open_plugin(test_law("refuse"));
  settings.parameters = {{"a", 1}, {"b", 2}};
  auto made = PluginInstance::create(settings);
  ASSERT_FALSE(made.has_value());
  EXPECT_NE(made.error().find("refused 2 parameters: gain must be positive"), std::string::npos)
      << made.error();
  settings.opened = *open_plugin(BOOMSIM_PAPER_PD);
  EXPECT_FALSE(PluginInstance::create(settings).has_value());  // kp1 ... missing
  settings.parameters = {{"kd1", 1}, {"kd2", 2}, {"kp1", 3}, {"kp2", 4}};
  auto good = PluginInstance::create(settings);
  EXPECT_TRUE(good.has_value()) << good.error();
}

// Each fault fails the run with the plug-in's own words, at the time it happened.
void expect_failure(const Scenario& s, const std::string& words) {
  auto run = simulate(s);
  ASSERT_FALSE(run.has_value());
  EXPECT_NE(run.error().message.find("controller plug-in "), std::string::npos)
      << run.error().message;
  EXPECT_NE(run.error().message.find(words), std::string::npos) << run.error().message;
  EXPECT_GE(run.error().time_reached, 0.09);
  EXPECT_LE(run.error().time_reached, 0.11);
}

TEST(PluginLaw, AnErrorNanOrATimeoutFailsTheRunWithItsMessage) {
  for (bool sampled : {false, true}) {
    SCOPED_TRACE(sampled ? "sampled" : "continuous");
    expect_failure(plugin_scenario(test_law("error"), sampled), "its step returned 7 at t = 0.1");
    expect_failure(plugin_scenario(test_law("error"), sampled), "sensor fusion lost lock");
    expect_failure(plugin_scenario(test_law("nan"), sampled), "wrote Q[1] = nan");
    expect_failure(plugin_scenario(test_law("slow"), sampled),
                   "longer than controller.step_timeout = 0.2");
  }
}

TEST(PluginLaw, AContinuousLawThatKeepsStateIsRefusedASampledOneMayKeepIt) {
  auto continuous = simulate(plugin_scenario(test_law("impure")));
  ASSERT_FALSE(continuous.has_value());
  EXPECT_NE(continuous.error().message.find("two steps with the same inputs"), std::string::npos)
      << continuous.error().message;
  auto sampled = simulate(plugin_scenario(test_law("impure"), true));
  EXPECT_TRUE(sampled.has_value()) << sampled.error().message;
}

TEST(PluginLaw, EachCopyOfTheControllerHasItsOwnState) {
  // The impure law's Q[0] counts its calls: a copy starts counting again.
  ControllerSettings c = plugin_scenario(test_law("impure"), true).controller;
  Controller first(c);
  const ReferenceSample ref;
  const Vector6 zero = Vector6::Zero();
  EXPECT_EQ(first.forces(zero, zero, ref)[0], 1);
  EXPECT_EQ(first.forces(zero, zero, ref)[0], 2);
  const Controller copy(first);
  EXPECT_EQ(copy.forces(zero, zero, ref)[0], 1);
  EXPECT_EQ(first.forces(zero, zero, ref)[0], 3);
}

// A host law (what the Python package's controller= hands in) in the plug-in's place: its Q
// applied as a C plug-in's (the same run as the examples' PD plug-in, to the bit), its error, a
// NaN and a step past the timeout failing the run in its own name.
// A plug-in's joint commands go through the cylinders' inner force loop as a built-in law's do:
// the examples' PD plug-in, given the held-pose scenario's gains and vehicle, against the built-in
// PD with gravity compensation (the same expressions), θ2 brought back from 0.01 rad off. The
// runs agree to rounding: 1e-9 rad and 1e-9 of the pressures (a gain 1 % off moves θ2 by 1e-5).
TEST(PluginLaw, APlugInDrivesHydraulicCylindersAsTheBuiltInLawDoes) {
  Scenario builtin = testing::held_pose(6e8);
  builtin.initial.x1[kTheta2] += 0.01;
  builtin.solver.duration = 2;
  Scenario plugin = builtin;
  plugin.controller.kind = ControllerKind::plugin;
  auto opened = open_plugin(BOOMSIM_PAPER_PD);
  ASSERT_TRUE(opened.has_value()) << opened.error();
  plugin.controller.plugin.opened = *opened;
  plugin.controller.plugin.library = BOOMSIM_PAPER_PD;
  const VehicleParameters& v = builtin.vehicle;
  const ControllerSettings& c = builtin.controller;
  plugin.controller.plugin.parameters = {
      {"g", v.g},   {"kd1", c.kd[0]}, {"kd2", c.kd[1]}, {"kp1", c.kp[0]}, {"kp2", c.kp[1]},
      {"l1", v.l1}, {"l2", v.l2},     {"load", v.load}, {"m1", v.m1},     {"m2", v.m2}};
  auto a = simulate(builtin), b = simulate(plugin);
  ASSERT_TRUE(a.has_value()) << a.error().message;
  ASSERT_TRUE(b.has_value()) << b.error().message;
  ASSERT_EQ(a->samples.size(), b->samples.size());
  double angle = 0, pressure = 0;
  for (std::size_t i = 0; i < a->samples.size(); ++i) {
    const Sample &x = a->samples[i], &y = b->samples[i];
    angle = std::max(angle, (x.x1.head<2>() - y.x1.head<2>()).cwiseAbs().maxCoeff());
    pressure = std::max(pressure, ((x.hydraulic.pressures - y.hydraulic.pressures).array() /
                                   x.hydraulic.pressures.array())
                                      .abs()
                                      .maxCoeff());
  }
  EXPECT_LT(angle, 1e-9);
  EXPECT_LT(pressure, 1e-9);
  // The loop moved: θ2 came most of the way back.
  EXPECT_LT(std::abs(a->samples.back().x1[kTheta2] - testing::kPoseTheta2), 0.005);
}

TEST(PluginLaw, AHostLawStepsWhereAPlugInDoesWithTheSameChecks) {
  Scenario by_plugin = plugin_scenario(BOOMSIM_PAPER_PD, true);
  by_plugin.controller.plugin.parameters = {{"kd1", 2e6}, {"kd2", 1e6}, {"kp1", 2e7}, {"kp2", 1e7}};
  // paper_pd.c's law: PD on θ1, θ2 with its default vehicle's gravity torques.
  const double g1 = (650.0 / 2 + 550 + 150) * 9.8 * 7.5, g2 = (550.0 / 2 + 150) * 9.8 * 8.5;
  auto law = std::make_shared<HostLaw>();
  law->name = "the test's law";
  std::string fault;  // what the law says, from `fail_at` on
  double fail_at = 1e9;
  law->step = [&](double t, const double* m, const double* r, double* Q, std::string& error) {
    const double kp[2] = {2e7, 1e7}, kd[2] = {2e6, 1e6};
    for (int j = 0; j < 2; ++j) Q[j] = kp[j] * (r[j] - m[j]) + kd[j] * (r[6 + j] - m[6 + j]);
    Q[0] += g1 * std::cos(m[0]);
    Q[1] += g2 * std::cos(m[1]);
    for (int k = 2; k < 6; ++k) Q[k] = 0;
    if (t < fail_at) return 0;
    if (fault == "nan") Q[1] = std::nan("");
    if (fault == "slow") std::this_thread::sleep_for(std::chrono::milliseconds(600));
    if (fault == "error") error = "it raised KeyError: 'gain'";
    return fault == "error" ? 1 : 0;
  };
  Scenario by_host = by_plugin;
  by_host.controller.plugin = PluginSettings{};
  by_host.controller.plugin.host = law;
  by_host.controller.plugin.step_timeout = 0.2;
  auto expected = simulate(by_plugin), got = simulate(by_host);
  ASSERT_TRUE(expected.has_value()) << expected.error().message;
  ASSERT_TRUE(got.has_value()) << got.error().message;
  ASSERT_EQ(got->samples.size(), expected->samples.size());
  for (std::size_t i = 0; i < got->samples.size(); ++i)
    ASSERT_EQ(got->samples[i].x1, expected->samples[i].x1) << "sample " << i;
  fail_at = 0.1;
  for (const char* kind : {"error", "nan", "slow"}) {
    SCOPED_TRACE(kind);
    fault = kind;
    auto run = simulate(by_host);
    ASSERT_FALSE(run.has_value());
    const std::string& message = run.error().message;
    EXPECT_NE(message.find("the test's law: "), std::string::npos) << message;
    EXPECT_EQ(message.find("controller plug-in"), std::string::npos) << message;
    const std::string words = fault == "error" ? "it raised KeyError: 'gain'"
                              : fault == "nan" ? "wrote Q[1] = nan"
                                               : "longer than controller.step_timeout = 0.2";
    EXPECT_NE(message.find(words), std::string::npos) << message;
    EXPECT_NEAR(run.error().time_reached, 0.1, 1e-9);
  }
}

}  // namespace
}  // namespace boomsim::sim
