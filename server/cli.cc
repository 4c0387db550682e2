// `boomsim run` and `boomsim validate`: job file → validated job → simulation → output files.
#include "server/cli.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "server/atomic_file.h"
#include "server/check.h"
#include "server/job.h"
#include "server/manifest.h"
#include "server/metrics.h"
#include "server/report.h"
#include "server/trajectory_csv.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: boomsim run [JOB] [--out DIR] [--only LIST]\n"
    "       boomsim validate JOB\n"
    "       boomsim figures RUN_DIR [RUN_DIR ...] --out DIR [--sets LIST] [--formats LIST]\n"
    "       boomsim check RUN_DIR --expect EXPECT.toml\n"
    "       boomsim report RUN_DIR [RUN_DIR ...] --out DIR\n"
    "       boomsim --version\n"
    "\n"
    "run       simulate JOB (default: the paper's Section IV job, embedded) and write its\n"
    "          outputs into DIR (default ./boomsim-out/<name>/). --only takes a comma list of\n"
    "          outputs: csv (trajectory.csv, steps.csv), figures, report (report.html).\n"
    "          job.resolved.toml, metrics.json and manifest.json are always written.\n"
    "validate  check JOB and print its problems (file:line:column: key: what is accepted).\n"
    "figures   redraw figures from finished runs, overlaid with a legend naming each run.\n"
    "          --sets: paper, modes, forces, energy, solver; --formats: png, svg (defaults:\n"
    "          the first run's [figures]).\n"
    "\n"
    "check     compare a run's metrics.json with thresholds, e.g.\n"
    "          \"settling_time.theta2\" = { below = 0.5 }\n"
    "report    a report of several runs side by side, with overlaid figures.\n"
    "\n"
    "exit codes: 0 success, 1 other error, 2 invalid job (or expectations file),\n"
    "            3 simulation failed, 4 expectations not met\n";

const std::set<std::string> kOutputs = {"csv", "figures", "report"};

struct UsageError {
  std::string message;
};

struct RunOptions {
  std::optional<std::string> job_path;
  std::optional<std::string> out_dir;
  std::set<std::string> outputs = kOutputs;
};

// A comma list whose every item is one of `accepted`, in the order given.
std::vector<std::string> parse_list(const std::string& option, const std::string& list,
                                    const std::vector<std::string>& accepted) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string item;
  std::string names;
  for (const auto& a : accepted) names += (names.empty() ? "" : ", ") + a;
  while (std::getline(in, item, ',')) {
    if (std::find(accepted.begin(), accepted.end(), item) == accepted.end()) {
      throw UsageError{option + ": unknown value '" + item + "'; accepted: " + names};
    }
    if (std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
  }
  if (out.empty()) throw UsageError{option + " needs a comma list, from: " + names};
  return out;
}

std::set<std::string> parse_only(const std::string& list) {
  const auto items = parse_list("--only", list, {kOutputs.begin(), kOutputs.end()});
  return {items.begin(), items.end()};
}

render::FigureSink sink_into(const fs::path& folder) {
  return [folder](const std::string& name, std::span<const std::uint8_t> bytes) {
    return write_file_atomically(
        folder / name, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  };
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

struct LoadedJob {
  Job job;
  std::string text;    // the file's bytes, for the manifest's hash
  std::string source;  // its path, or "(embedded paper job)"
};

// Reads and validates a job file (or the embedded default); prints problems and returns nullopt.
std::optional<LoadedJob> load_job(const std::optional<std::string>& path) {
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
  return LoadedJob{*job, text, source};
}

std::optional<nlohmann::json> read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << "boomsim: cannot read " << path.string() << "\n";
    return std::nullopt;
  }
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "boomsim: " << path.string() << ": not valid JSON: " << e.what() << "\n";
    return std::nullopt;
  }
}

tl::expected<void, std::string> write_json(const fs::path& path, const nlohmann::json& value) {
  return write_file_atomically(path, value.dump(2) + "\n");
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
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
  const std::optional<LoadedJob> loaded = load_job(opts.job_path);
  if (!loaded) return kExitInvalidJob;
  const Job& job = loaded->job;
  RunRecord record{loaded->source, loaded->text, job, std::chrono::system_clock::now(), {}, {}, {}};

  const fs::path out_dir =
      opts.out_dir ? fs::path(*opts.out_dir) : fs::path("boomsim-out") / job.name;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::cerr << "boomsim: cannot create output folder " << out_dir << ": " << ec.message() << "\n";
    return kExitOther;
  }
  auto fail = [](const std::string& message) {
    std::cerr << "boomsim: " << message << "\n";
    return kExitOther;
  };
  if (auto w = write_file_atomically(out_dir / "job.resolved.toml", resolved_job_toml(job)); !w) {
    return fail(w.error());
  }

  ProgressLine progress;
  auto stage_start = std::chrono::steady_clock::now();
  auto trajectory = sim::simulate(job.scenario, [&](double f) { progress.update("simulate", f); });
  if (!trajectory) {
    progress.done("simulate", "failed");
    std::cerr << "boomsim: simulation failed at t = " << trajectory.error().time_reached
              << " s: " << trajectory.error().message << "\n";
    return kExitSimulationFailed;
  }
  record.stages.push_back({"simulate", seconds_since(stage_start)});
  record.solver = trajectory->stats;
  progress.done("simulate", statistics_line(trajectory->stats, trajectory->samples.size()));

  if (opts.outputs.count("csv")) {
    stage_start = std::chrono::steady_clock::now();
    for (auto w : {write_trajectory_csv(*trajectory, out_dir / "trajectory.csv"),
                   write_steps_csv(*trajectory, out_dir / "steps.csv")}) {
      if (!w) return fail(w.error());
    }
    record.stages.push_back({"csv", seconds_since(stage_start)});
  }
  if (opts.outputs.count("figures")) {
    stage_start = std::chrono::steady_clock::now();
    const render::FigureRun run{job.name, &*trajectory, job.scenario.controller.c1,
                                job.scenario.controller.c2};
    auto drawn = render::draw_figures({run}, job.figures, sink_into(out_dir),
                                      [&](double f) { progress.update("figures", f); });
    if (!drawn) {
      progress.done("figures", "failed");
      return fail("figures: " + drawn.error());
    }
    record.stages.push_back({"figures", seconds_since(stage_start)});
    progress.done("figures",
                  std::to_string(drawn->size()) + " figures in " +
                      std::to_string(static_cast<int>(1e3 * record.stages.back().seconds)) + " ms");
  }
  stage_start = std::chrono::steady_clock::now();
  const nlohmann::json metrics = compute_metrics(job, *trajectory);
  if (auto w = write_json(out_dir / "metrics.json", metrics); !w) return fail(w.error());
  record.stages.push_back({"metrics", seconds_since(stage_start)});
  if (opts.outputs.count("report")) {
    stage_start = std::chrono::steady_clock::now();
    record.finished = std::chrono::system_clock::now();
    const std::string html = render_report({{job.name, job, metrics, manifest_header(record)}},
                                           out_dir, render::figure_names(job.figures));
    if (auto w = write_file_atomically(out_dir / "report.html", html); !w) return fail(w.error());
    record.stages.push_back({"report", seconds_since(stage_start)});
  }
  record.finished = std::chrono::system_clock::now();
  nlohmann::json manifest = manifest_header(record);
  if (auto files = add_output_files(manifest, out_dir); !files) return fail(files.error());
  if (auto w = write_json(out_dir / "manifest.json", manifest); !w) return fail(w.error());
  std::cout << out_dir.string() << "\n";
  return kExitOk;
}

int command_check(const std::vector<std::string>& args) {
  std::optional<std::string> run_dir, expect;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--expect") {
      if (i + 1 >= args.size()) throw UsageError{"--expect needs a file"};
      expect = args[++i];
    } else if (args[i].starts_with("-")) {
      throw UsageError{"unknown option " + args[i]};
    } else if (!run_dir) {
      run_dir = args[i];
    } else {
      throw UsageError{"check takes one run folder"};
    }
  }
  if (!run_dir || !expect) throw UsageError{"usage: boomsim check RUN_DIR --expect EXPECT.toml"};
  const std::optional<nlohmann::json> metrics = read_json(fs::path(*run_dir) / "metrics.json");
  if (!metrics) return kExitOther;
  std::ifstream in(*expect, std::ios::binary);
  if (!in) {
    std::cerr << "boomsim: cannot read expectations " << *expect << "\n";
    return kExitInvalidJob;
  }
  std::ostringstream text;
  text << in.rdbuf();
  auto outcome = check_metrics(*metrics, text.str(), *expect);
  if (!outcome) {
    std::cerr << outcome.error().message();
    return kExitInvalidJob;
  }
  for (const std::string& line : outcome->passed) std::cout << "pass  " << line << "\n";
  for (const std::string& line : outcome->failed) std::cout << "FAIL  " << line << "\n";
  std::cout << *run_dir << ": " << outcome->passed.size() << " expectations met, "
            << outcome->failed.size() << " not met\n";
  return outcome->failed.empty() ? kExitOk : kExitChecksFailed;
}

int command_report(const std::vector<std::string>& args) {
  std::vector<std::string> run_dirs;
  std::optional<std::string> out_dir;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--out") {
      if (i + 1 >= args.size()) throw UsageError{"--out needs a folder"};
      out_dir = args[++i];
    } else if (args[i].starts_with("-")) {
      throw UsageError{"unknown option " + args[i]};
    } else {
      run_dirs.push_back(args[i]);
    }
  }
  if (run_dirs.empty() || !out_dir) throw UsageError{"usage: boomsim report RUN_DIR... --out DIR"};
  std::vector<ReportRun> runs;
  std::vector<sim::Trajectory> trajectories;
  for (const std::string& dir : run_dirs) {
    std::optional<LoadedJob> job = load_job((fs::path(dir) / "job.resolved.toml").string());
    if (!job) return kExitInvalidJob;
    auto metrics = read_json(fs::path(dir) / "metrics.json");
    auto manifest = read_json(fs::path(dir) / "manifest.json");
    auto traj = read_trajectory_csv(fs::path(dir) / "trajectory.csv");
    if (!metrics || !manifest) return kExitOther;
    if (!traj) {
      std::cerr << "boomsim: " << traj.error() << "\n";
      return kExitOther;
    }
    manifest->erase("outputs");
    std::string label = job->job.name;
    for (const std::string& other : run_dirs) {
      if (other != dir && fs::path(other).filename() == fs::path(dir).filename()) label = dir;
    }
    for (const ReportRun& r : runs) {
      if (r.label == label) label = fs::path(dir).filename().string();
    }
    runs.push_back({label, job->job, *metrics, *manifest});
    trajectories.push_back(std::move(*traj));
  }
  std::error_code ec;
  fs::create_directories(*out_dir, ec);
  if (ec) {
    std::cerr << "boomsim: cannot create output folder " << *out_dir << ": " << ec.message()
              << "\n";
    return kExitOther;
  }
  std::vector<render::FigureRun> figure_runs;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    figure_runs.push_back({runs[i].label, &trajectories[i], runs[i].job.scenario.controller.c1,
                           runs[i].job.scenario.controller.c2});
  }
  render::FigureSpec spec = runs.front().job.figures;
  spec.formats = {render::FigureFormat::png};
  if (auto drawn = render::draw_figures(figure_runs, spec, sink_into(*out_dir)); !drawn) {
    std::cerr << "boomsim: figures: " << drawn.error() << "\n";
    return kExitOther;
  }
  const std::string html = render_report(runs, *out_dir, render::figure_names(spec));
  if (auto w = write_file_atomically(fs::path(*out_dir) / "report.html", html); !w) {
    std::cerr << "boomsim: " << w.error() << "\n";
    return kExitOther;
  }
  std::cout << (fs::path(*out_dir) / "report.html").string() << "\n";
  return kExitOk;
}

int command_figures(const std::vector<std::string>& args) {
  std::vector<std::string> run_dirs;
  std::optional<std::string> out_dir, sets, formats;
  for (std::size_t i = 0; i < args.size(); ++i) {
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw UsageError{args[i] + " needs a value"};
      return args[++i];
    };
    if (args[i] == "--out") {
      out_dir = value();
    } else if (args[i] == "--sets") {
      sets = value();
    } else if (args[i] == "--formats") {
      formats = value();
    } else if (args[i].starts_with("-")) {
      throw UsageError{"unknown option " + args[i]};
    } else {
      run_dirs.push_back(args[i]);
    }
  }
  if (run_dirs.empty()) throw UsageError{"figures needs at least one finished run folder"};
  if (!out_dir) throw UsageError{"figures needs --out DIR"};

  std::vector<Job> jobs;
  std::vector<sim::Trajectory> trajectories;
  for (const std::string& dir : run_dirs) {
    std::optional<LoadedJob> job = load_job((fs::path(dir) / "job.resolved.toml").string());
    if (!job) return kExitInvalidJob;
    auto traj = read_trajectory_csv(fs::path(dir) / "trajectory.csv");
    if (!traj) {
      std::cerr << "boomsim: " << traj.error() << "\n";
      return kExitOther;
    }
    jobs.push_back(job->job);
    trajectories.push_back(std::move(*traj));
  }
  render::FigureSpec spec = jobs.front().figures;
  if (sets) spec.sets = parse_list("--sets", *sets, render::figure_set_names());
  if (formats) {
    spec.formats.clear();
    for (const auto& f : parse_list("--formats", *formats, {"png", "svg"})) {
      spec.formats.push_back(f == "png" ? render::FigureFormat::png : render::FigureFormat::svg);
    }
  }
  std::vector<render::FigureRun> runs;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    // The job's name labels its curves; where two runs share a name, their folders do.
    std::string label = jobs[i].name;
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      if (k != i && jobs[k].name == jobs[i].name) label = fs::path(run_dirs[i]).filename().string();
    }
    runs.push_back(
        {label, &trajectories[i], jobs[i].scenario.controller.c1, jobs[i].scenario.controller.c2});
  }
  std::error_code ec;
  fs::create_directories(*out_dir, ec);
  if (ec) {
    std::cerr << "boomsim: cannot create output folder " << *out_dir << ": " << ec.message()
              << "\n";
    return kExitOther;
  }
  ProgressLine progress;
  auto drawn = render::draw_figures(runs, spec, sink_into(*out_dir),
                                    [&](double f) { progress.update("figures", f); });
  if (!drawn) {
    std::cerr << "boomsim: figures: " << drawn.error() << "\n";
    return kExitOther;
  }
  progress.done("figures", std::to_string(drawn->size()) + " figures of " +
                               std::to_string(runs.size()) + " runs");
  std::cout << *out_dir << "\n";
  return kExitOk;
}

int command_validate(const std::vector<std::string>& args) {
  if (args.size() != 1 || args[0].starts_with("-")) {
    throw UsageError{"validate takes exactly one job file"};
  }
  const std::optional<LoadedJob> loaded = load_job(args[0]);
  if (!loaded) return kExitInvalidJob;
  std::cout << args[0] << ": valid job '" << loaded->job.name << "' ("
            << sim::sample_count(loaded->job.scenario.solver) << " samples over "
            << loaded->job.scenario.solver.duration << " s)\n";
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
    if (command == "figures") return command_figures(args);
    if (command == "check") return command_check(args);
    if (command == "report") return command_report(args);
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
