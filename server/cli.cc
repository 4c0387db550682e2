// `boomsim run` and `boomsim validate`: job file → validated job → simulation → output files.
#include "server/cli.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "server/atomic_file.h"
#include "server/job.h"
#include "server/trajectory_csv.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: boomsim run [JOB] [--out DIR] [--only LIST]\n"
    "       boomsim validate JOB\n"
    "       boomsim --version\n"
    "\n"
    "run       simulate JOB (default: the paper's Section IV job, embedded) and write its\n"
    "          outputs into DIR (default ./boomsim-out/<name>/). --only takes a comma list of\n"
    "          outputs: csv. job.resolved.toml is always written.\n"
    "validate  check JOB and print its problems (file:line:column: key: what is accepted).\n"
    "\n"
    "exit codes: 0 success, 1 other error, 2 invalid job, 3 simulation failed\n";

const std::set<std::string> kOutputs = {"csv"};

struct UsageError {
  std::string message;
};

struct RunOptions {
  std::optional<std::string> job_path;
  std::optional<std::string> out_dir;
  std::set<std::string> outputs = kOutputs;
};

std::set<std::string> parse_only(const std::string& list) {
  std::set<std::string> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!kOutputs.count(item)) {
      std::string accepted;
      for (const auto& o : kOutputs) accepted += (accepted.empty() ? "" : ", ") + o;
      throw UsageError{"--only: unknown output '" + item + "'; accepted: " + accepted};
    }
    out.insert(item);
  }
  if (out.empty()) throw UsageError{"--only needs a comma list of outputs, e.g. --only csv"};
  return out;
}

RunOptions parse_run_options(const std::vector<std::string>& args) {
  RunOptions opts;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw UsageError{a + " needs a value"};
      return args[++i];
    };
    if (a == "--out") {
      opts.out_dir = value();
    } else if (a == "--only") {
      opts.outputs = parse_only(value());
    } else if (a.starts_with("-")) {
      throw UsageError{"unknown option " + a};
    } else if (!opts.job_path) {
      opts.job_path = a;
    } else {
      throw UsageError{"only one job file may be given, got '" + *opts.job_path + "' and '" + a +
                       "'"};
    }
  }
  return opts;
}

// Reads and validates a job file (or the embedded default); prints problems and returns nullopt.
std::optional<Job> load_job(const std::optional<std::string>& path) {
  std::string text(default_job_text());
  std::string source = "(embedded paper job)";
  if (path) {
    source = *path;
    std::error_code ec;
    if (fs::is_directory(*path, ec)) {
      std::cerr << "boomsim: " << *path << ": is a folder, expected a job file (TOML)\n";
      return std::nullopt;
    }
    std::ifstream in(*path, std::ios::binary);
    if (!in) {
      std::cerr << "boomsim: cannot read job file " << *path << ": " << std::strerror(errno)
                << "\n";
      return std::nullopt;
    }
    std::ostringstream buf;
    buf << in.rdbuf();
    text = buf.str();
  }
  auto job = parse_job(text, source);
  if (!job) {
    std::cerr << job.error().message();
    std::cerr << "boomsim: " << source << ": invalid job (" << job.error().problems.size()
              << (job.error().problems.size() == 1 ? " problem)\n" : " problems)\n");
    return std::nullopt;
  }
  return *job;
}

class ProgressLine {
 public:
  ProgressLine() : tty_(isatty(STDERR_FILENO) == 1) {}
  void update(const char* stage, double fraction) {
    if (!tty_) return;
    std::fprintf(stderr, "\r%-10s %3d%%", stage, static_cast<int>(100 * fraction));
    std::fflush(stderr);
  }
  void done(const char* stage, const std::string& summary) {
    if (tty_) std::fprintf(stderr, "\r");
    std::fprintf(stderr, "%-10s %s\n", stage, summary.c_str());
  }

 private:
  bool tty_;
};

std::string statistics_line(const sim::SolverStatistics& st, std::size_t samples) {
  std::ostringstream out;
  out.precision(3);
  out << "done in " << st.wall_seconds * 1e3 << " ms: " << samples << " samples, " << st.steps
      << " steps, " << st.rhs_evals << " rhs evals (+" << st.jacobian_rhs_evals
      << " for Jacobians), " << st.jacobian_evals << " Jacobian evals, " << st.error_test_fails
      << " error-test failures, " << st.nonlinear_conv_fails << " nonlinear failures";
  return out.str();
}

int command_run(const std::vector<std::string>& args) {
  const RunOptions opts = parse_run_options(args);
  const std::optional<Job> job = load_job(opts.job_path);
  if (!job) return kExitInvalidJob;

  const fs::path out_dir =
      opts.out_dir ? fs::path(*opts.out_dir) : fs::path("boomsim-out") / job->name;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::cerr << "boomsim: cannot create output folder " << out_dir << ": " << ec.message() << "\n";
    return kExitOther;
  }
  if (auto w = write_file_atomically(out_dir / "job.resolved.toml", resolved_job_toml(*job)); !w) {
    std::cerr << "boomsim: " << w.error() << "\n";
    return kExitOther;
  }

  ProgressLine progress;
  auto trajectory = sim::simulate(job->scenario, [&](double f) { progress.update("simulate", f); });
  if (!trajectory) {
    progress.done("simulate", "failed");
    std::cerr << "boomsim: simulation failed at t = " << trajectory.error().time_reached
              << " s: " << trajectory.error().message << "\n";
    return kExitSimulationFailed;
  }
  progress.done("simulate", statistics_line(trajectory->stats, trajectory->samples.size()));

  if (opts.outputs.count("csv")) {
    if (auto w = write_trajectory_csv(*trajectory, out_dir / "trajectory.csv"); !w) {
      std::cerr << "boomsim: " << w.error() << "\n";
      return kExitOther;
    }
  }
  std::cout << (out_dir / "trajectory.csv").string() << "\n";
  return kExitOk;
}

int command_validate(const std::vector<std::string>& args) {
  if (args.size() != 1 || args[0].starts_with("-")) {
    throw UsageError{"validate takes exactly one job file"};
  }
  const std::optional<Job> job = load_job(args[0]);
  if (!job) return kExitInvalidJob;
  std::cout << args[0] << ": valid job '" << job->name << "' ("
            << sim::sample_count(job->scenario.solver) << " samples over "
            << job->scenario.solver.duration << " s)\n";
  return kExitOk;
}

}  // namespace

int run_cli(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
      std::cout << kUsage;
      return args.empty() ? kExitOther : kExitOk;
    }
    if (args[0] == "--version") {
      std::cout << "boomsim " << BOOMSIM_VERSION << " (" << BOOMSIM_GIT_COMMIT << ")\n";
      return kExitOk;
    }
    const std::string command = args[0];
    args.erase(args.begin());
    if (command == "run") return command_run(args);
    if (command == "validate") return command_validate(args);
    throw UsageError{"unknown command '" + command + "'"};
  } catch (const UsageError& e) {
    std::cerr << "boomsim: " << e.message << "\n" << kUsage;
    return kExitOther;
  } catch (const std::exception& e) {
    std::cerr << "boomsim: " << e.what() << "\n";
    return kExitOther;
  }
}

}  // namespace boomsim::server
