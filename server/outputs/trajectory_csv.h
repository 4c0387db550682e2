// trajectory.csv: one row per sample, SI units, radians, full double precision.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "server/base/atomic_file.h"
#include "server/job/outputs.h"
#include "sim/simulate.h"
#include "sim/trajectory.h"

namespace boomsim::server {

// One column of trajectory.csv, defined once: the writer, the reader and the header use it.
// Derived columns (errors) have no `set`: they are recomputed, not read back. `unit` is SI ("N m",
// "rad/s"), empty for lyapunov (½ z1ᵀz1 + ½ z2ᵀz2 mixes rad and m).
struct CsvColumn {
  std::string name;
  std::string unit;
  std::function<double(const sim::Sample&)> get;
  std::function<void(sim::Sample&, double)> set;
  std::string meaning;  // in words, for the CSVW metadata (csv_metadata.h)
};
// The columns after the fixed ones, written only where the job has what they show, in this order:
// Q1_cmd,Q2_cmd ([actuators]: the command before the drives), wind_Fx,wind_Fy (wind: its force
// on the basket, N), load (payload steps: the plant's load, kg) and sway_x,sway_y,tip1,tip2
// (clamped-free modes: the platform's displacement from the rigid kinematics and each boom's tip
// deflection, m; x, y are then the platform's true position) and R_rear,R_front
// ([vehicle.chassis]: the support reactions, N).
enum CsvExtra : unsigned {
  kCommandColumns = 1,
  kWindColumns = 2,
  kLoadColumn = 4,
  kSwayColumns = 8,
  kSupportColumns = 16,
  kHydraulicColumns = 32
};
unsigned csv_extras(const sim::Scenario& scenario);

const std::vector<CsvColumn>& trajectory_columns(unsigned extras = 0);

// The header line, without its newline.
const std::string& trajectory_csv_header(unsigned extras = 0);

// measured.csv: what the controller saw (t and the measured x1, x2), where the job sets
// [sensors].
tl::expected<void, std::string> write_measured_csv(const sim::Trajectory& trajectory,
                                                   const std::filesystem::path& path,
                                                   Durability durability = Durability::full);

tl::expected<void, std::string> write_trajectory_csv(const sim::Trajectory& trajectory,
                                                     const std::filesystem::path& path,
                                                     unsigned extras = 0,
                                                     Durability durability = Durability::full);
// The same with any columns (trajectory_csv_derived.h: a job's, its derived ones included).
tl::expected<void, std::string> write_trajectory_csv(const sim::Trajectory& trajectory,
                                                     const std::filesystem::path& path,
                                                     const std::vector<CsvColumn>& columns,
                                                     Durability durability = Durability::full);

// steps.csv: the integrator's internal steps (t, h, order), for the solver figures.
extern const char* const kStepsCsvHeader;
tl::expected<void, std::string> write_steps_csv(const sim::Trajectory& trajectory,
                                                const std::filesystem::path& path,
                                                Durability durability = Durability::full);

// What a run's CSV files can hold, from its job's solver settings: its samples and its steps'
// budget, and so at most how many bytes each file has.
struct CsvBounds {
  std::size_t samples = 0;
  std::size_t steps = 0;

  std::size_t trajectory_bytes() const;
  std::size_t steps_bytes() const;
};
CsvBounds csv_bounds(const sim::SolverSettings& solver);

// Reads a finished run's trajectory.csv (and steps.csv beside it, where there is one) back into
// samples; derived columns (`[csv] columns`, after the others) are skipped; errors name the file
// and line. Each file must be a regular file (a link is not followed; a FIFO is refused, never
// waited on) no larger than `bounds` allow, checked before it is read.
tl::expected<sim::Trajectory, std::string> read_trajectory_csv(const std::filesystem::path& path,
                                                               const CsvBounds& bounds);

}  // namespace boomsim::server
