// trajectory.csv: one row per sample, SI units, radians, full double precision.
#pragma once

#include <filesystem>
#include <string>

#include <tl/expected.hpp>

#include "sim/trajectory.h"

namespace boomsim::server {

// The header line, without its newline.
extern const char* const kTrajectoryCsvHeader;

tl::expected<void, std::string> write_trajectory_csv(const sim::Trajectory& trajectory,
                                                     const std::filesystem::path& path);

}  // namespace boomsim::server
