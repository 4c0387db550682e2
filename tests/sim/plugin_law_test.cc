// Tests sim/plugin_law.cc: opening real plug-ins (the examples' PD, the faulty laws of
// tests/sim/plugins/test_law.c) and what a run makes of each fault: an error, NaN, a step past
// its timeout, a continuous law that keeps state; a wrong ABI or a missing symbol refused by name.
#include "sim/plugin_law.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "sim/controller.h"
#include "sim/simulate.h"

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
  s.controller.plugin.step_timeout = 0.02;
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
                   "longer than controller.step_timeout = 0.02");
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

}  // namespace
}  // namespace boomsim::sim
