// Writes the trajectory as CSV through an AtomicFile, shortest round-trip number formatting.
#include "server/outputs/trajectory_csv.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <string_view>

#include "server/base/atomic_file.h"
#include "server/base/number_format.h"

namespace boomsim::server {

namespace {

// Appended, not `"a" + std::string`: g++ 12 warns (-Wrestrict) on that inlined operator+.
std::string joined(std::string_view a, std::string_view b) {
  std::string out(a);
  out.append(b);
  return out;
}

}  // namespace

unsigned csv_extras(const sim::Scenario& scenario) {
  unsigned extras = 0;
  if (scenario.actuators.any() || scenario.actuators.hydraulic_drive()) extras |= kCommandColumns;
  if (scenario.disturbance.windy()) extras |= kWindColumns;
  if (!scenario.disturbance.payload_steps.empty()) extras |= kLoadColumn;
  if (scenario.vehicle.modes == sim::ModeFamily::clamped_free) extras |= kSwayColumns;
  if (scenario.chassis.given()) extras |= kSupportColumns;
  if (scenario.actuators.hydraulic_drive()) extras |= kHydraulicColumns;
  return extras;
}

namespace {

// The units of x1's coordinates, of their rates and of the generalized forces on them.
constexpr std::array<const char*, 6> kCoordinateUnits = {"rad", "rad", "m", "m", "m", "m"};
constexpr std::array<const char*, 6> kRateUnits = {"rad/s", "rad/s", "m/s", "m/s", "m/s", "m/s"};
constexpr std::array<const char*, 6> kForceUnits = {"N m", "N m", "N", "N", "N", "N"};

// The cylinders: L1, L2, L1_dot, L2_dot, p1A, p1B, p2A, p2B, u1, u2, F1, F2.
void add_hydraulic_columns(std::vector<CsvColumn>& c) {
  using sim::Sample;
  using Pair = Eigen::Vector2d sim::HydraulicSample::*;
  auto pair = [&](const char* name, const char* suffix, const char* unit, Pair member) {
    for (int i = 0; i < 2; ++i) {
      c.push_back({joined(name, std::to_string(i + 1)) + suffix, unit,
                   [i, member](const Sample& s) { return (s.hydraulic.*member)[i]; },
                   [i, member](Sample& s, double v) { (s.hydraulic.*member)[i] = v; }});
    }
  };
  pair("L", "", "m", &sim::HydraulicSample::length);
  pair("L", "_dot", "m/s", &sim::HydraulicSample::speed);
  constexpr std::array<const char*, 4> kChambers = {"p1A", "p1B", "p2A", "p2B"};
  for (int i = 0; i < 4; ++i) {
    c.push_back({kChambers[i], "Pa", [i](const Sample& s) { return s.hydraulic.pressures[i]; },
                 [i](Sample& s, double v) { s.hydraulic.pressures[i] = v; }});
  }
  pair("u", "", "1", &sim::HydraulicSample::spool);  // a fraction of full opening, −1 to 1
  pair("F", "", "N", &sim::HydraulicSample::force);
}

std::vector<CsvColumn> columns_with(unsigned extras) {
  {
    using sim::Sample;
    std::vector<CsvColumn> c;
    c.push_back(
        {"t", "s", [](const Sample& s) { return s.t; }, [](Sample& s, double v) { s.t = v; }});
    for (int i = 0; i < 6; ++i) {
      c.push_back({sim::kCoordinateNames[i], kCoordinateUnits[i],
                   [i](const Sample& s) { return s.x1[i]; },
                   [i](Sample& s, double v) { s.x1[i] = v; }});
    }
    for (int i = 0; i < 6; ++i) {
      c.push_back({joined(sim::kCoordinateNames[i], "_dot"), kRateUnits[i],
                   [i](const Sample& s) { return s.x2[i]; },
                   [i](Sample& s, double v) { s.x2[i] = v; }});
    }
    for (int i = 0; i < 6; ++i) {
      c.push_back({joined("Q", std::to_string(i + 1)), kForceUnits[i],
                   [i](const Sample& s) { return s.Q[i]; },
                   [i](Sample& s, double v) { s.Q[i] = v; }});
    }
    for (int i = 0; i < 6; ++i) {
      c.push_back({joined("r", std::to_string(i + 1)), kCoordinateUnits[i],
                   [i](const Sample& s) { return s.r[i]; },
                   [i](Sample& s, double v) { s.r[i] = v; }});
    }
    // Derived columns: written for the reader's convenience, recomputed rather than read back.
    for (int i = 0; i < 2; ++i) {
      c.push_back({joined("e_", sim::kCoordinateNames[i]), kCoordinateUnits[i],
                   [i](const Sample& s) { return s.x1[i] - s.r[i]; }, nullptr});
    }
    c.push_back({"x", "m", [](const Sample& s) { return s.platform.x(); },
                 [](Sample& s, double v) { s.platform.x() = v; }});
    c.push_back({"y", "m", [](const Sample& s) { return s.platform.y(); },
                 [](Sample& s, double v) { s.platform.y() = v; }});
    c.push_back({"x_ref", "m", [](const Sample& s) { return s.platform_ref.x(); },
                 [](Sample& s, double v) { s.platform_ref.x() = v; }});
    c.push_back({"y_ref", "m", [](const Sample& s) { return s.platform_ref.y(); },
                 [](Sample& s, double v) { s.platform_ref.y() = v; }});
    c.push_back(
        {"e_x", "m", [](const Sample& s) { return s.platform.x() - s.platform_ref.x(); }, nullptr});
    c.push_back(
        {"e_y", "m", [](const Sample& s) { return s.platform.y() - s.platform_ref.y(); }, nullptr});
    c.push_back({"energy", "J", [](const Sample& s) { return s.energy; },
                 [](Sample& s, double v) { s.energy = v; }});
    c.push_back({"lyapunov", "", [](const Sample& s) { return s.lyapunov; },
                 [](Sample& s, double v) { s.lyapunov = v; }});
    if (extras & kCommandColumns) {
      for (int i = 0; i < 2; ++i) {
        c.push_back({joined("Q", std::to_string(i + 1)) + "_cmd", "N m",
                     [i](const Sample& s) { return s.Q_cmd[i]; },
                     [i](Sample& s, double v) { s.Q_cmd[i] = v; }});
      }
    }
    if (extras & kWindColumns) {
      c.push_back({"wind_Fx", "N", [](const Sample& s) { return s.wind_force.x(); },
                   [](Sample& s, double v) { s.wind_force.x() = v; }});
      c.push_back({"wind_Fy", "N", [](const Sample& s) { return s.wind_force.y(); },
                   [](Sample& s, double v) { s.wind_force.y() = v; }});
    }
    if (extras & kLoadColumn) {
      c.push_back({"load", "kg", [](const Sample& s) { return s.load; },
                   [](Sample& s, double v) { s.load = v; }});
    }
    if (extras & kSwayColumns) {
      for (int i = 0; i < 2; ++i) {
        c.push_back({i ? "sway_y" : "sway_x", "m", [i](const Sample& s) { return s.sway[i]; },
                     [i](Sample& s, double v) { s.sway[i] = v; }});
      }
      for (int i = 0; i < 2; ++i) {
        c.push_back({joined("tip", std::to_string(i + 1)), "m",
                     [i](const Sample& s) { return s.tip[i]; },
                     [i](Sample& s, double v) { s.tip[i] = v; }});
      }
    }
    if (extras & kSupportColumns) {
      for (int i = 0; i < 2; ++i) {
        c.push_back({i ? "R_front" : "R_rear", "N", [i](const Sample& s) { return s.supports[i]; },
                     [i](Sample& s, double v) { s.supports[i] = v; }});
      }
    }
    if (extras & kHydraulicColumns) add_hydraulic_columns(c);
    return c;
  }
}

constexpr unsigned kAllExtras = kCommandColumns | kWindColumns | kLoadColumn | kSwayColumns |
                                kSupportColumns | kHydraulicColumns;

}  // namespace

const std::vector<CsvColumn>& trajectory_columns(unsigned extras) {
  static const std::array<std::vector<CsvColumn>, kAllExtras + 1> columns = [] {
    std::array<std::vector<CsvColumn>, kAllExtras + 1> all;
    for (unsigned e = 0; e <= kAllExtras; ++e) all[e] = columns_with(e);
    return all;
  }();
  return columns[extras & kAllExtras];
}

const std::string& trajectory_csv_header(unsigned extras) {
  static const std::array<std::string, kAllExtras + 1> headers = [] {
    std::array<std::string, kAllExtras + 1> all;
    for (unsigned e = 0; e <= kAllExtras; ++e) {
      for (const CsvColumn& c : trajectory_columns(e)) {
        if (!all[e].empty()) all[e] += ',';
        all[e] += c.name;
      }
    }
    return all;
  }();
  return headers[extras & kAllExtras];
}

tl::expected<void, std::string> write_measured_csv(const sim::Trajectory& trajectory,
                                                   const std::filesystem::path& path,
                                                   Durability durability) {
  AtomicFile file(path, durability);
  std::string row = "t";
  for (const char* name : sim::kCoordinateNames) row += joined(",", name);
  for (const char* name : sim::kCoordinateNames) row += joined(",", name) + "_dot";
  row += "\n";
  file.write(row);
  char buf[32];
  for (const sim::MeasuredSample& m : trajectory.measured) {
    row.clear();
    row.append(buf, write_csv_number(buf, m.t));
    for (int i = 0; i < 12; ++i) {
      row.push_back(',');
      row.append(buf, write_csv_number(buf, i < 6 ? m.x1[i] : m.x2[i - 6]));
    }
    row.push_back('\n');
    file.write(row);
  }
  return file.commit();
}

tl::expected<void, std::string> write_trajectory_csv(const sim::Trajectory& trajectory,
                                                     const std::filesystem::path& path,
                                                     unsigned extras, Durability durability) {
  AtomicFile file(path, durability);
  file.write(trajectory_csv_header(extras));
  file.write("\n");
  const std::vector<CsvColumn>& columns = trajectory_columns(extras);
  std::string row;
  row.reserve(1024);
  char buf[32];
  for (const sim::Sample& s : trajectory.samples) {
    row.clear();
    for (const CsvColumn& c : columns) {
      row.append(buf, write_csv_number(buf, c.get(s)));
      row.push_back(',');
    }
    row.back() = '\n';
    file.write(row);
  }
  return file.commit();
}

const char* const kStepsCsvHeader = "t,h,order";

tl::expected<void, std::string> write_steps_csv(const sim::Trajectory& trajectory,
                                                const std::filesystem::path& path,
                                                Durability durability) {
  AtomicFile file(path, durability);
  file.write(kStepsCsvHeader);
  file.write("\n");
  std::string row;
  char buf[32];
  for (const sim::StepRecord& s : trajectory.steps) {
    row.clear();
    row.append(buf, write_csv_number(buf, s.t));
    row.push_back(',');
    row.append(buf, write_csv_number(buf, s.h));
    row.push_back(',');
    row += std::to_string(s.order);
    row.push_back('\n');
    file.write(row);
  }
  return file.commit();
}

namespace {

// Splits one CSV line of numbers into `out`; false when a cell is not a number.
bool parse_numbers(const std::string& line, std::vector<double>& out) {
  out.clear();
  const char* p = line.data();
  const char* end = p + line.size();
  while (p <= end) {
    double v = 0;
    auto [next, ec] = std::from_chars(p, end, v);
    if (ec != std::errc()) return false;
    out.push_back(v);
    if (next == end) break;
    if (*next != ',') return false;
    p = next + 1;
  }
  return true;
}

}  // namespace

namespace {

// The longest number a field holds (the shortest round trip of a double:
// "-2.2250738585072014e-308") and its comma.
constexpr std::size_t kFieldBytes = 25;

// Each line of `text` in turn (without its newline); false at the end.
class Lines {
 public:
  explicit Lines(std::string_view text) : rest_(text) {}
  bool next(std::string& line) {
    if (rest_.empty()) return false;
    const std::size_t end = rest_.find('\n');
    line.assign(rest_.substr(0, end));
    rest_ = end == std::string_view::npos ? std::string_view{} : rest_.substr(end + 1);
    return true;
  }

 private:
  std::string_view rest_;
};

}  // namespace

// The header (with every extra column) and its newline, then the rows.
std::size_t CsvBounds::trajectory_bytes() const {
  return trajectory_csv_header(kAllExtras).size() + 1 +
         samples * trajectory_columns(kAllExtras).size() * kFieldBytes;
}

std::size_t CsvBounds::steps_bytes() const {
  return std::string_view(kStepsCsvHeader).size() + 1 + steps * 3 * kFieldBytes;
}

CsvBounds csv_bounds(const sim::SolverSettings& solver) {
  return {sim::sample_count(solver), static_cast<std::size_t>(std::max(solver.max_steps, 0L))};
}

tl::expected<sim::Trajectory, std::string> read_trajectory_csv(const std::filesystem::path& path,
                                                               const CsvBounds& bounds) {
  auto text = read_whole_file(path, /*follow_links=*/false, bounds.trajectory_bytes());
  if (!text) return tl::unexpected(text.error());
  Lines lines(*text);
  std::string line;
  unsigned extras = 0;
  bool known = false;
  if (lines.next(line)) {
    for (; extras <= kAllExtras && !(known = line == trajectory_csv_header(extras)); ++extras) {
    }
  }
  if (!known) {
    return tl::unexpected(path.string() + ":1: not a boomsim trajectory.csv (header differs)");
  }
  const std::vector<CsvColumn>& columns = trajectory_columns(extras);
  sim::Trajectory traj;
  std::vector<double> v;
  for (std::size_t number = 2; lines.next(line); ++number) {
    if (!parse_numbers(line, v) || v.size() != columns.size()) {
      return tl::unexpected(path.string() + ":" + std::to_string(number) + ": expected " +
                            std::to_string(columns.size()) + " numbers separated by commas");
    }
    sim::Sample s;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i].set) columns[i].set(s, v[i]);
    }
    traj.samples.push_back(s);
  }
  // steps.csv is optional (older runs lack it), but one that is there must be readable and ours.
  const std::filesystem::path steps = path.parent_path() / "steps.csv";
  std::error_code ec;
  if (std::filesystem::symlink_status(steps, ec).type() == std::filesystem::file_type::not_found) {
    return traj;
  }
  auto step_text = read_whole_file(steps, /*follow_links=*/false, bounds.steps_bytes());
  if (!step_text) return tl::unexpected(step_text.error());
  Lines step_lines(*step_text);
  if (!step_lines.next(line) || line != kStepsCsvHeader) {
    return tl::unexpected(steps.string() + ":1: not a boomsim steps.csv (expected the header " +
                          kStepsCsvHeader + ")");
  }
  for (std::size_t number = 2; step_lines.next(line); ++number) {
    if (!parse_numbers(line, v) || v.size() != 3) {
      return tl::unexpected(steps.string() + ":" + std::to_string(number) + ": expected t,h,order");
    }
    traj.steps.push_back({v[0], v[1], static_cast<int>(v[2])});
  }
  return traj;
}

}  // namespace boomsim::server
