// Tests server/outputs/report_hydraulics.cc: a card per cylinder from metrics.json's hydraulics
// section, its numbers as the metrics give them (in MPa, %, kW and kJ, converted by hand here),
// "bad" where the relief or a stroke end was reached, "ok" where nothing bound; no card for a run
// without cylinders.
#include "server/outputs/report_hydraulics.h"

#include <gtest/gtest.h>

namespace boomsim::server {
namespace {

using nlohmann::json;

json cylinder(double at_relief, double at_stop, double saturated) {
  return {{"peak_pressure_A", 14.16e6},
          {"peak_pressure_B", 18.58e6},
          {"peak_pressure_over_relief", 18.58e6 / 28e6},
          {"fraction_at_relief", at_relief},
          {"fraction_at_stroke_end", at_stop},
          {"fraction_spool_saturated", saturated},
          {"peak_extending_speed", 0.0104},
          {"extending_speed_limit", 0.2215},
          {"peak_retracting_speed", 0.0263},
          {"retracting_speed_limit", 0.3241},
          {"peak_supply_power", 9009.0},
          {"supply_energy", 71700.0},
          {"omega_h", 8.734},
          {"f_h_hz", 1.39},
          {"force_gain", 1.57e-6}};
}

json metrics(const json& c1, const json& c2) {
  return {{"hydraulics",
           {{"applies", true}, {"relief_pressure", 28e6}, {"cylinder1", c1}, {"cylinder2", c2}}}};
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(ReportHydraulics, ACardPerCylinderWithItsPressuresTimesSpeedsAndEnergy) {
  const std::string html = hydraulic_cards(metrics(cylinder(0, 0, 0), cylinder(0, 0, 0.25)));
  EXPECT_EQ(count(html, "class=\"card "), 2);
  EXPECT_EQ(count(html, "chamber pressure against the relief"), 2);
  EXPECT_NE(html.find("cylinder 1 (turntable to boom 1)"), std::string::npos);
  EXPECT_NE(html.find("cylinder 2 (boom 1 to boom 2)"), std::string::npos);
  EXPECT_NE(html.find("18.58 MPa peak"), std::string::npos) << html;  // B, the larger
  EXPECT_NE(html.find("66.36 % of the relief (28 MPa)"), std::string::npos) << html;
  EXPECT_NE(html.find("chamber A peak 14.16 MPa"), std::string::npos) << html;
  EXPECT_NE(html.find("spool command saturated: 25 %"), std::string::npos) << html;
  EXPECT_NE(html.find("extending 0.0104 m/s of the valve's 0.2215 m/s"), std::string::npos) << html;
  EXPECT_NE(html.find("peak 9.009 kW, 71.7 kJ over the run"), std::string::npos) << html;
  EXPECT_NE(html.find("8.734 rad/s (1.39 Hz)"), std::string::npos) << html;
  // Nothing bound on cylinder 1: ok; cylinder 2's spool saturated: neither ok nor bad.
  EXPECT_EQ(count(html, "class=\"card ok\""), 1);
  EXPECT_EQ(count(html, "class=\"card bad\""), 0);
}

TEST(ReportHydraulics, TheReliefOrAStrokeEndMakesTheCardBad) {
  const std::string html = hydraulic_cards(metrics(cylinder(0.01, 0, 0), cylinder(0, 0.2, 0)));
  EXPECT_EQ(count(html, "class=\"card bad\""), 2);
  EXPECT_NE(html.find("samples at the relief (relief valve passing oil): 1 %"), std::string::npos)
      << html;
  EXPECT_NE(html.find("at a stroke end: 20 %"), std::string::npos) << html;
}

TEST(ReportHydraulics, NoCardWithoutCylinders) {
  EXPECT_EQ(hydraulic_cards(json::object()), "");
  EXPECT_EQ(hydraulic_cards({{"hydraulics", {{"applies", false}, {"why", "torque"}}}}), "");
}

}  // namespace
}  // namespace boomsim::server
