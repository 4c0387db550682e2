// The figure catalogue's names, defined once: the job validator, the run pipeline, the report,
// the client's `fetch figures` and the drawing module all read this list.
#include "render/figure_spec.h"
#include "render/study_figure_spec.h"

#include <algorithm>

namespace boomsim::render {

const std::vector<FigureEntry>& figure_catalogue() {
  static const std::vector<FigureEntry> entries = [] {
    std::vector<FigureEntry> e = {
        {"paper", "fig1_theta2_tracking"},
        {"paper", "fig2_theta2_error"},
        {"paper", "fig3_platform_path"},
        {"paper", "fig4_platform_x_error"},
        {"paper", "fig5_q11"},
        {"paper", "fig6_Q2"},
    };
    for (const char* q : {"q11", "q12", "q21", "q22"})
      e.push_back({"modes", std::string("modes_") + q});
    for (int i = 1; i <= 6; ++i) e.push_back({"forces", "forces_Q" + std::to_string(i)});
    e.push_back({"energy", "energy_total"});
    e.push_back({"energy", "energy_lyapunov"});
    e.push_back({"energy", "energy_theta2_error_log"});
    e.push_back({"solver", "solver_step_size"});
    e.push_back({"vehicle", "vehicle_joint_torques"});
    e.push_back({"vehicle", "vehicle_wind_force"});
    e.push_back({"vehicle", "vehicle_feedback_error"});
    e.push_back({"sway", "sway_platform"});
    e.push_back({"sway", "sway_tip_deflection"});
    e.push_back({"stability", "stability_reactions"});
    for (const char* name : {"pressures", "spools", "speeds", "lengths"})
      e.push_back({"hydraulics", std::string("hydraulics_") + name});
    return e;
  }();
  return entries;
}

const std::vector<std::string>& figure_set_names() {
  static const std::vector<std::string> names = {
      "paper", "modes", "forces", "energy", "solver", "vehicle", "sway", "stability", "hydraulics"};
  return names;
}

bool draws_png(const FigureSpec& spec) {
  return std::find(spec.formats.begin(), spec.formats.end(), FigureFormat::png) !=
         spec.formats.end();
}

std::vector<std::string> figure_names(const FigureSpec& spec) {
  std::vector<std::string> out;
  for (const FigureEntry& entry : figure_catalogue()) {
    if (std::find(spec.sets.begin(), spec.sets.end(), entry.set) != spec.sets.end()) {
      out.push_back(entry.name);
    }
  }
  return out;
}

std::string study_figure_slug(const std::string& name) {
  std::string out = "study_" + name;
  std::replace(out.begin(), out.end(), '.', '-');
  return out;
}

}  // namespace boomsim::render
