// Writes the trajectory as CSV through an AtomicFile, shortest round-trip number formatting.
#include "server/outputs/trajectory_csv.h"

#include <charconv>
#include <fstream>

#include "server/job/number_format.h"
#include "server/outputs/atomic_file.h"

namespace boomsim::server {

const char* const kTrajectoryCsvHeader =
    "t,theta1,theta2,q11,q12,q21,q22,theta1_dot,theta2_dot,q11_dot,q12_dot,q21_dot,q22_dot,"
    "Q1,Q2,Q3,Q4,Q5,Q6,r1,r2,r3,r4,r5,r6,e_theta1,e_theta2,x,y,x_ref,y_ref,e_x,e_y,energy,"
    "lyapunov";

tl::expected<void, std::string> write_trajectory_csv(const sim::Trajectory& trajectory,
                                                     const std::filesystem::path& path,
                                                     Durability durability) {
  AtomicFile file(path, durability);
  file.write(kTrajectoryCsvHeader);
  file.write("\n");
  std::string row;
  row.reserve(1024);
  char buf[32];
  auto put = [&](double v) {
    row.append(buf, write_number(buf, v));
    row.push_back(',');
  };
  for (const sim::Sample& s : trajectory.samples) {
    row.clear();
    put(s.t);
    for (const auto* v : {&s.x1, &s.x2, &s.Q, &s.r}) {
      for (int i = 0; i < 6; ++i) put((*v)[i]);
    }
    put(s.x1[0] - s.r[0]);
    put(s.x1[1] - s.r[1]);
    put(s.platform.x());
    put(s.platform.y());
    put(s.platform_ref.x());
    put(s.platform_ref.y());
    put(s.platform.x() - s.platform_ref.x());
    put(s.platform.y() - s.platform_ref.y());
    put(s.energy);
    put(s.lyapunov);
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
    row.append(buf, write_number(buf, s.t));
    row.push_back(',');
    row.append(buf, write_number(buf, s.h));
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

tl::expected<sim::Trajectory, std::string> read_trajectory_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return tl::unexpected("cannot read " + path.string());
  std::string line;
  if (!std::getline(in, line) || line != kTrajectoryCsvHeader) {
    return tl::unexpected(path.string() + ":1: not a boomsim trajectory.csv (header differs)");
  }
  sim::Trajectory traj;
  std::vector<double> v;
  for (std::size_t number = 2; std::getline(in, line); ++number) {
    if (!parse_numbers(line, v) || v.size() != 35) {
      return tl::unexpected(path.string() + ":" + std::to_string(number) +
                            ": expected 35 numbers separated by commas");
    }
    sim::Sample s;
    s.t = v[0];
    for (int i = 0; i < 6; ++i) {
      s.x1[i] = v[1 + i];
      s.x2[i] = v[7 + i];
      s.Q[i] = v[13 + i];
      s.r[i] = v[19 + i];
    }
    s.platform = {v[27], v[28]};
    s.platform_ref = {v[29], v[30]};
    s.energy = v[33];
    s.lyapunov = v[34];
    traj.samples.push_back(s);
  }
  // steps.csv is optional (older runs lack it), but one that is there must be readable and ours.
  const std::filesystem::path steps = path.parent_path() / "steps.csv";
  std::error_code ec;
  if (std::filesystem::symlink_status(steps, ec).type() == std::filesystem::file_type::not_found) {
    return traj;
  }
  std::ifstream step_in(steps);
  if (!step_in) return tl::unexpected("cannot read " + steps.string());
  if (!std::getline(step_in, line) || line != kStepsCsvHeader) {
    return tl::unexpected(steps.string() + ":1: not a boomsim steps.csv (expected the header " +
                          kStepsCsvHeader + ")");
  }
  {
    for (std::size_t number = 2; std::getline(step_in, line); ++number) {
      if (!parse_numbers(line, v) || v.size() != 3) {
        return tl::unexpected(steps.string() + ":" + std::to_string(number) +
                              ": expected t,h,order");
      }
      traj.steps.push_back({v[0], v[1], static_cast<int>(v[2])});
    }
  }
  return traj;
}

}  // namespace boomsim::server
