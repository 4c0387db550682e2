// trajectory.csv's derived columns (a job's `[csv] columns`): each a function of one sample and
// the scenario (its path for cross- and along-track), from the model's values at that sample
// (the true platform position, velocity and acceleration), never from differences of samples.
#pragma once

#include <vector>

#include "server/job/outputs.h"
#include "server/outputs/trajectory_csv.h"
#include "sim/simulate.h"

namespace boomsim::server {

// The column `which` for a run of `scenario`: cross_track and along_track need its reference to
// be a platform path (the job parser refuses them otherwise; here they would be NaN).
CsvColumn derived_column(DerivedColumn which, const sim::Scenario& scenario);

// Every column of a run's trajectory.csv: trajectory_columns(csv_extras(scenario)), then those of
// `derived` it does not hold already (sway_x, sway_y are there with clamped-free booms), in the
// job's order.
std::vector<CsvColumn> trajectory_csv_columns(const sim::Scenario& scenario,
                                              const std::vector<DerivedColumn>& derived);

}  // namespace boomsim::server
