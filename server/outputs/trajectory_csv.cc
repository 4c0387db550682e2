// Writes the trajectory as CSV through an AtomicFile, shortest round-trip number formatting.
#include "server/outputs/trajectory_csv.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <optional>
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
constexpr std::array<const char*, 6> kCoordinateMeanings = {"boom 1's angle from the horizontal",
                                                            "boom 2's angle from the horizontal",
                                                            "modal coordinate q11",
                                                            "modal coordinate q12",
                                                            "modal coordinate q21",
                                                            "modal coordinate q22"};

// The cylinders: L1, L2, L1_dot, L2_dot, p1A, p1B, p2A, p2B, u1, u2, F1, F2.
void add_hydraulic_columns(std::vector<CsvColumn>& c) {
  using sim::Sample;
  using Pair = Eigen::Vector2d sim::HydraulicSample::*;
  auto pair = [&](const char* name, const char* suffix, const char* unit, Pair member,
                  const char* meaning) {
    for (int i = 0; i < 2; ++i) {
      c.push_back({joined(name, std::to_string(i + 1)) + suffix, unit,
                   [i, member](const Sample& s) { return (s.hydraulic.*member)[i]; },
                   [i, member](Sample& s, double v) { (s.hydraulic.*member)[i] = v; },
                   std::string(meaning) + ", cylinder " + std::to_string(i + 1)});
    }
  };
  pair("L", "", "m", &sim::HydraulicSample::length, "length pin to pin");
  pair("L", "_dot", "m/s", &sim::HydraulicSample::speed, "rate of length");
  constexpr std::array<const char*, 4> kChambers = {"p1A", "p1B", "p2A", "p2B"};
  for (int i = 0; i < 4; ++i) {
    c.push_back({kChambers[i], "Pa", [i](const Sample& s) { return s.hydraulic.pressures[i]; },
                 [i](Sample& s, double v) { s.hydraulic.pressures[i] = v; },
                 joined("chamber pressure ", kChambers[i] + 1)});
  }
  pair("u", "", "1", &sim::HydraulicSample::spool,
       "valve spool, a fraction of full opening, -1 to 1");
  pair("F", "", "N", &sim::HydraulicSample::force, "force along the cylinder");
}

std::vector<CsvColumn> columns_with(unsigned extras) {
  {
    using sim::Sample;
    std::vector<CsvColumn> c;
    c.push_back({"t", "s", [](const Sample& s) { return s.t; },
                 [](Sample& s, double v) { s.t = v; }, "time"});
    for (int i = 0; i < 6; ++i) {
      c.push_back({sim::kCoordinateNames[i], kCoordinateUnits[i],
                   [i](const Sample& s) { return s.x1[i]; },
                   [i](Sample& s, double v) { s.x1[i] = v; }, kCoordinateMeanings[i]});
    }
    for (int i = 0; i < 6; ++i) {
      c.push_back({joined(sim::kCoordinateNames[i], "_dot"), kRateUnits[i],
                   [i](const Sample& s) { return s.x2[i]; },
                   [i](Sample& s, double v) { s.x2[i] = v; },
                   joined("rate of ", kCoordinateMeanings[i])});
    }
    for (int i = 0; i < 6; ++i) {
      c.push_back({joined("Q", std::to_string(i + 1)), kForceUnits[i],
                   [i](const Sample& s) { return s.Q[i]; },
                   [i](Sample& s, double v) { s.Q[i] = v; },
                   joined("generalized force applied on ", sim::kCoordinateNames[i])});
    }
    for (int i = 0; i < 6; ++i) {
      c.push_back({joined("r", std::to_string(i + 1)), kCoordinateUnits[i],
                   [i](const Sample& s) { return s.r[i]; },
                   [i](Sample& s, double v) { s.r[i] = v; },
                   joined("reference of ", sim::kCoordinateNames[i])});
    }
    // Derived columns: written for the reader's convenience, recomputed rather than read back.
    for (int i = 0; i < 2; ++i) {
      c.push_back({joined("e_", sim::kCoordinateNames[i]), kCoordinateUnits[i],
                   [i](const Sample& s) { return s.x1[i] - s.r[i]; }, nullptr,
                   joined(sim::kCoordinateNames[i], " less its reference")});
    }
    c.push_back({"x", "m", [](const Sample& s) { return s.platform.x(); },
                 [](Sample& s, double v) { s.platform.x() = v; }, "work platform x, with bending"});
    c.push_back({"y", "m", [](const Sample& s) { return s.platform.y(); },
                 [](Sample& s, double v) { s.platform.y() = v; }, "work platform y, with bending"});
    c.push_back({"x_ref", "m", [](const Sample& s) { return s.platform_ref.x(); },
                 [](Sample& s, double v) { s.platform_ref.x() = v; },
                 "platform x of the reference"});
    c.push_back({"y_ref", "m", [](const Sample& s) { return s.platform_ref.y(); },
                 [](Sample& s, double v) { s.platform_ref.y() = v; },
                 "platform y of the reference"});
    c.push_back({"e_x", "m", [](const Sample& s) { return s.platform.x() - s.platform_ref.x(); },
                 nullptr, "x less x_ref"});
    c.push_back({"e_y", "m", [](const Sample& s) { return s.platform.y() - s.platform_ref.y(); },
                 nullptr, "y less y_ref"});
    c.push_back({"energy", "J", [](const Sample& s) { return s.energy; },
                 [](Sample& s, double v) { s.energy = v; },
                 "the plant's kinetic + potential energy"});
    c.push_back({"lyapunov", "", [](const Sample& s) { return s.lyapunov; },
                 [](Sample& s, double v) { s.lyapunov = v; },
                 "V2 = 1/2 z1'z1 + 1/2 z2'z2 (mixes rad and m: no single unit)"});
    if (extras & kCommandColumns) {
      for (int i = 0; i < 2; ++i) {
        c.push_back({joined("Q", std::to_string(i + 1)) + "_cmd", "N m",
                     [i](const Sample& s) { return s.Q_cmd[i]; },
                     [i](Sample& s, double v) { s.Q_cmd[i] = v; },
                     joined(i ? "Q2" : "Q1", " as commanded, before the drives")});
      }
    }
    if (extras & kWindColumns) {
      c.push_back({"wind_Fx", "N", [](const Sample& s) { return s.wind_force.x(); },
                   [](Sample& s, double v) { s.wind_force.x() = v; },
                   "the wind's force on the basket, x"});
      c.push_back({"wind_Fy", "N", [](const Sample& s) { return s.wind_force.y(); },
                   [](Sample& s, double v) { s.wind_force.y() = v; },
                   "the wind's force on the basket, y"});
    }
    if (extras & kLoadColumn) {
      c.push_back({"load", "kg", [](const Sample& s) { return s.load; },
                   [](Sample& s, double v) { s.load = v; }, "the plant's load"});
    }
    if (extras & kSwayColumns) {
      for (int i = 0; i < 2; ++i) {
        c.push_back(
            {i ? "sway_y" : "sway_x", "m", [i](const Sample& s) { return s.sway[i]; },
             [i](Sample& s, double v) { s.sway[i] = v; },
             joined("the platform's displacement from the rigid kinematics, ", i ? "y" : "x")});
      }
      for (int i = 0; i < 2; ++i) {
        c.push_back({joined("tip", std::to_string(i + 1)), "m",
                     [i](const Sample& s) { return s.tip[i]; },
                     [i](Sample& s, double v) { s.tip[i] = v; },
                     joined("tip deflection of boom ", std::to_string(i + 1))});
      }
    }
    if (extras & kSupportColumns) {
      for (int i = 0; i < 2; ++i) {
        c.push_back({i ? "R_front" : "R_rear", "N", [i](const Sample& s) { return s.supports[i]; },
                     [i](Sample& s, double v) { s.supports[i] = v; },
                     joined(i ? "front" : "rear", " support reaction, upward")});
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
  return write_trajectory_csv(trajectory, path, trajectory_columns(extras), durability);
}

tl::expected<void, std::string> write_trajectory_csv(const sim::Trajectory& trajectory,
                                                     const std::filesystem::path& path,
                                                     const std::vector<CsvColumn>& columns,
                                                     Durability durability) {
  AtomicFile file(path, durability);
  std::string header;
  for (const CsvColumn& c : columns) header += (header.empty() ? "" : ",") + c.name;
  file.write(header);
  file.write("\n");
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

// The columns a job may add ([csv] columns), by name.
constexpr auto& kDerivedNames = EnumNames<DerivedColumn>::names;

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

// The header (with every extra and derived column) and its newline, then the rows.
std::size_t CsvBounds::trajectory_bytes() const {
  std::size_t header = trajectory_csv_header(kAllExtras).size() + 1;
  for (const auto& [column, name] : kDerivedNames) header += std::string_view(name).size() + 1;
  return header +
         samples * (trajectory_columns(kAllExtras).size() + kDerivedNames.size()) * kFieldBytes;
}

std::size_t CsvBounds::steps_bytes() const {
  return std::string_view(kStepsCsvHeader).size() + 1 + steps * 3 * kFieldBytes;
}

namespace {

// The columns of a header boomsim writes: one of trajectory_columns' and, after it, distinct
// derived names (their cells are not read back); nullopt for any other header.
std::optional<std::vector<CsvColumn>> known_columns(std::string_view header) {
  for (unsigned extras = 0; extras <= kAllExtras; ++extras) {
    const std::string& own = trajectory_csv_header(extras);
    if (!header.starts_with(own) || (header.size() > own.size() && header[own.size()] != ','))
      continue;
    std::vector<CsvColumn> columns = trajectory_columns(extras);
    std::string_view rest = header.substr(own.size());
    bool ours = true;
    while (ours && !rest.empty()) {
      rest.remove_prefix(1);  // the comma
      const std::string_view name = rest.substr(0, rest.find(','));
      rest.remove_prefix(name.size());
      const bool derived = std::any_of(kDerivedNames.begin(), kDerivedNames.end(),
                                       [&](const auto& d) { return name == d.second; });
      const bool twice = std::any_of(columns.begin(), columns.end(),
                                     [&](const CsvColumn& c) { return c.name == name; });
      ours = derived && !twice;
      columns.push_back({std::string(name), "", nullptr, nullptr, ""});
    }
    if (ours) return columns;
  }
  return std::nullopt;
}

}  // namespace

CsvBounds csv_bounds(const sim::SolverSettings& solver) {
  return {sim::sample_count(solver), static_cast<std::size_t>(std::max(solver.max_steps, 0L))};
}

tl::expected<sim::Trajectory, std::string> read_trajectory_csv(const std::filesystem::path& path,
                                                               const CsvBounds& bounds) {
  auto text = read_whole_file(path, /*follow_links=*/false, bounds.trajectory_bytes());
  if (!text) return tl::unexpected(text.error());
  Lines lines(*text);
  std::string line;
  lines.next(line);
  auto columns = known_columns(line);
  if (!columns) {
    return tl::unexpected(path.string() + ":1: not a boomsim trajectory.csv (header differs)");
  }
  sim::Trajectory traj;
  std::vector<double> v;
  for (std::size_t number = 2; lines.next(line); ++number) {
    if (!parse_numbers(line, v) || v.size() != columns->size()) {
      return tl::unexpected(path.string() + ":" + std::to_string(number) + ": expected " +
                            std::to_string(columns->size()) + " numbers separated by commas");
    }
    sim::Sample s;
    for (std::size_t i = 0; i < columns->size(); ++i) {
      if ((*columns)[i].set) (*columns)[i].set(s, v[i]);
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
