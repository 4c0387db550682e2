// trajectory.csv: one row per sample, SI units, radians, full double precision.
#pragma once

#include <filesystem>
#include <string>

#include <tl/expected.hpp>

#include "server/outputs/atomic_file.h"
#include "sim/trajectory.h"

namespace boomsim::server {

// The header line, without its newline.
extern const char* const kTrajectoryCsvHeader;

tl::expected<void, std::string> write_trajectory_csv(const sim::Trajectory& trajectory,
                                                     const std::filesystem::path& path,
                                                     Durability durability = Durability::full);

// steps.csv: the integrator's internal steps (t, h, order), for the solver figures.
extern const char* const kStepsCsvHeader;
tl::expected<void, std::string> write_steps_csv(const sim::Trajectory& trajectory,
                                                const std::filesystem::path& path,
                                                Durability durability = Durability::full);

// Reads a finished run's trajectory.csv (and steps.csv beside it, where there is one) back into
// samples; errors name the file and line.
tl::expected<sim::Trajectory, std::string> read_trajectory_csv(const std::filesystem::path& path);

}  // namespace boomsim::server
