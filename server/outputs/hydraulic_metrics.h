// metrics.json's `hydraulics`: per cylinder, the pressures against the relief, the time at the
// relief, at a stroke end and with the spool saturated, the speed against the valve's limit,
// the hydraulic power and energy, and the hydraulic natural frequency at the initial pose.
#pragma once

#include <nlohmann/json.hpp>

#include "server/job/job.h"
#include "sim/trajectory.h"

namespace boomsim::server {

// `applies` false (with `why`) without hydraulic drives.
nlohmann::json hydraulic_metrics(const Job& job, const sim::Trajectory& trajectory);

}  // namespace boomsim::server
