// The figure set `hydraulics`: each cylinder's chamber pressures against the relief, its spool,
// its speed against the valve's limits and its length against the stroke, from a hydraulic run's
// samples (the trajectory.csv columns L1..F2 read back give the same figures).
#pragma once

#include <map>
#include <string>

#include "render/figure_curves.h"

namespace boomsim::render {

// The set's builders by file stem (hydraulics_pressures, hydraulics_spools, hydraulics_speeds,
// hydraulics_lengths). A run without cylinders (actuators.kind = "torque") is left out of each
// and named in the title; with none, each figure is an empty time axis whose title says so.
std::map<std::string, FigureBuilder> hydraulic_figure_builders();

}  // namespace boomsim::render
