// The cylinders' figures over the samples of a hydraulic run (hydraulic_metrics.h).
#include "server/outputs/hydraulic_metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "sim/hydraulics.h"

namespace boomsim::server {

using nlohmann::json;

json hydraulic_metrics(const Job& job, const sim::Trajectory& traj) {
  const sim::ActuatorSettings& a = job.scenario.actuators;
  if (!a.hydraulic_drive() || traj.samples.empty())
    return {{"applies", false}, {"why", "no hydraulic drives (actuators.kind = \"torque\")"}};
  const sim::HydraulicSupply& o = a.hydraulic.supply;
  const double full_flow = o.valve_coefficient() * std::sqrt(o.supply_pressure - o.tank_pressure);
  json out = {{"applies", true},
              {"relief_pressure", o.relief_pressure},
              {"relief_cracks_at", sim::kReliefCrackFraction * o.relief_pressure},
              {"units",
               {{"pressure", "Pa"},
                {"speed", "m/s"},
                {"power", "W"},
                {"energy", "J"},
                {"omega_h", "rad/s"}}}};
  const double n = static_cast<double>(traj.samples.size());
  for (int j = 0; j < 2; ++j) {
    const sim::Cylinder& c = a.hydraulic.cylinders[j];
    double peak_A = 0, peak_B = 0, peak_out = 0, peak_in = 0, peak_power = 0, energy = 0;
    std::size_t at_relief = 0, at_stop = 0, saturated = 0;
    for (std::size_t i = 0; i < traj.samples.size(); ++i) {
      const sim::HydraulicSample& h = traj.samples[i].hydraulic;
      peak_A = std::max(peak_A, h.pressures[2 * j]);
      peak_B = std::max(peak_B, h.pressures[2 * j + 1]);
      peak_out = std::max(peak_out, h.speed[j]);
      peak_in = std::max(peak_in, -h.speed[j]);
      peak_power = std::max(peak_power, h.supply_power[j]);
      if (h.relief_flow[j] > 0) ++at_relief;
      if (h.length[j] <= c.stroke[0] || h.length[j] >= c.stroke[1]) ++at_stop;
      if (std::abs(h.spool_command[j]) >= 1) ++saturated;
      if (i > 0) {  // the pump's work, by the trapezoid rule over the samples
        const sim::Sample& before = traj.samples[i - 1];
        energy += 0.5 * (h.supply_power[j] + before.hydraulic.supply_power[j]) *
                  (traj.samples[i].t - before.t);
      }
    }
    const sim::HydraulicModeAtStart& m = traj.hydraulic_modes[j];
    out["cylinder" + std::to_string(j + 1)] = {
        {"peak_pressure_A", peak_A},
        {"peak_pressure_B", peak_B},
        {"peak_pressure_over_relief", std::max(peak_A, peak_B) / o.relief_pressure},
        {"fraction_at_relief", at_relief / n},
        {"fraction_at_stroke_end", at_stop / n},
        {"fraction_spool_saturated", saturated / n},
        {"peak_extending_speed", peak_out},
        {"extending_speed_limit", full_flow / c.piston_area()},
        {"peak_retracting_speed", peak_in},
        {"retracting_speed_limit", full_flow / c.annulus_area()},
        {"peak_supply_power", peak_power},
        {"supply_energy", energy},
        {"omega_h", m.omega},
        {"f_h_hz", m.omega / (2 * std::numbers::pi)},
        {"force_gain", m.force_gain}};
  }
  return out;
}

}  // namespace boomsim::server
