// One run, stage by stage, built in a private folder beside its target (run_folder.h). Every
// file's bytes are synced as it is written; the folder is synced once, with manifest.json, which
// comes last; then the folder is published in one rename.
#include "server/run/run.h"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/module.h"
#include "server/base/atomic_file.h"
#include "server/outputs/csv_metadata.h"
#include "server/outputs/manifest.h"
#include "server/outputs/metrics.h"
#include "server/outputs/report.h"
#include "server/outputs/trajectory_csv.h"
#include "server/outputs/trajectory_csv_derived.h"
#include "server/run/run_folder.h"
#include "sim/guarded.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::string statistics_line(const sim::Trajectory& trajectory) {
  const sim::SolverStatistics& st = trajectory.stats;
  const sim::MethodUsed& m = trajectory.method;
  const std::string method = m.method == sim::IntegrationMethod::erk
                                 ? std::string("erk (") + sim::to_string(m.erk_table) + ")"
                                 : std::string(sim::to_string(m.method)) + " (orders up to " +
                                       std::to_string(m.max_order) + ")";
  char line[400];
  std::snprintf(line, sizeof line,
                "done in %.3g ms with %s: %zu samples, %ld steps, %ld rhs evals (+%ld for "
                "Jacobians), %ld Jacobian evals, %ld error-test failures, %ld nonlinear failures",
                st.wall_seconds * 1e3, method.c_str(), trajectory.samples.size(),
                static_cast<long>(st.steps), static_cast<long>(st.rhs_evals),
                static_cast<long>(st.jacobian_rhs_evals), static_cast<long>(st.jacobian_evals),
                static_cast<long>(st.error_test_fails), static_cast<long>(st.nonlinear_conv_fails));
  return line;
}

RunFailure other(const std::string& message) {
  return {FailureKind::other, message};
}

// A file of the run that could not be written: the machine's failure, not the job's.
RunFailure unwritten(const std::string& message) {
  return {FailureKind::output, message};
}

}  // namespace

render::FigureSink folder_sink(const fs::path& folder, Durability durability) {
  return [folder, durability](const std::string& name, std::span<const std::uint8_t> bytes) {
    return write_file_atomically(
        folder / name, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
        durability);
  };
}

tl::expected<RunEnd, RunFailure> run_job(const LoadedJob& loaded, const fs::path& target,
                                         OutputSet outputs, ProgressLine& progress, Replace replace,
                                         const RunSettings& settings) {
  const Job& job = loaded.job;
  if (auto too_long = video_too_long(job); too_long && outputs.has(Output::video)) {
    return tl::unexpected(RunFailure{FailureKind::invalid_job, loaded.source + ": " + *too_long});
  }
  // Loaded before any thread starts and before the simulation, so that a missing module costs
  // nothing but the message.
  const render::RenderModule* module = nullptr;
  if (outputs.draws()) {
    auto loaded_module =
        render::load_render_module(outputs.has(Output::video) ? "the video" : "figures");
    if (!loaded_module) return tl::unexpected(other(loaded_module.error()));
    module = *loaded_module;
    if (outputs.has(Output::video)) {
      if (auto video = module->load_video("the video"); !video)
        return tl::unexpected(other(video.error()));
    }
    // PNG figures: their encoder's module, loaded now (a missing one costs nothing but the
    // message).
    if (outputs.has(Output::figures) && render::draws_png(job.figures)) {
      if (auto png = module->load_png_encoder(); !png) return tl::unexpected(other(png.error()));
    }
  }
  auto run_folder = RunFolder::open(target, replace);
  if (!run_folder) return tl::unexpected(other(run_folder.error()));
  auto written = write_run(loaded, run_folder->building(), outputs, module, progress, settings);
  if (!written) return tl::unexpected(written.error());
  // The whole run appears in the target at once, replacing the earlier one.
  if (auto published = run_folder->publish(); !published) {
    return tl::unexpected(unwritten(published.error()));
  }
  return written;
}

namespace {

// What every stage of one run shares: the job, the folder it writes, how durably, and the record
// the manifest is made from.
struct RunContext {
  const LoadedJob& loaded;
  const fs::path& out_dir;
  Durability durability;
  ProgressLine& progress;
  RunRecord& record;

  // Set when a file the figures or the video hand to sink() could not be written.
  std::atomic<bool> unwritable = false;

  const Job& job() const { return loaded.job; }
  // Writes the pictures' files into out_dir, noting a failure (the machine's, not the job's).
  render::FigureSink sink() {
    return [this, write = folder_sink(out_dir, durability)](const std::string& name,
                                                            std::span<const std::uint8_t> bytes) {
      auto written = write(name, bytes);
      if (!written) unwritable = true;
      return written;
    };
  }
  // A picture stage's failure: the machine's when one of its files could not be written.
  RunFailure picture_failure(const std::string& message) const {
    return unwritable ? unwritten(message) : other(message);
  }
  void stage_done(const char* name, std::chrono::steady_clock::time_point start) {
    record.stages.push_back({name, seconds_since(start)});
  }
};

using Stage = tl::expected<void, RunFailure>;

RunRecord start_record(const LoadedJob& loaded) {
  RunRecord record;
  record.job_source = loaded.source;
  record.job_text = loaded.text;
  record.job = loaded.job;
  record.started = std::chrono::system_clock::now();
  record.warnings = loaded.warnings;
  return record;
}

Stage write_csv_stage(RunContext& run, const sim::Trajectory& trajectory) {
  const auto start = std::chrono::steady_clock::now();
  // One after the other, each with its CSVW metadata: after the first failure nothing more is
  // written.
  const std::vector<CsvColumn> columns =
      trajectory_csv_columns(run.job().scenario, run.job().csv_columns);
  const fs::path csv = run.out_dir / "trajectory.csv";
  if (auto w = write_trajectory_csv(trajectory, csv, columns, run.durability); !w) {
    return tl::unexpected(unwritten(w.error()));
  }
  if (auto w = write_csv_metadata(csv, "boomsim trajectory: one row per output sample, SI units",
                                  describe_columns(columns), run.durability);
      !w) {
    return tl::unexpected(unwritten(w.error()));
  }
  if (!trajectory.measured.empty()) {
    const fs::path measured = run.out_dir / "measured.csv";
    if (auto w = write_measured_csv(trajectory, measured, run.durability); !w) {
      return tl::unexpected(unwritten(w.error()));
    }
    if (auto w = write_csv_metadata(measured, "boomsim measured: what the controller saw",
                                    measured_csv_columns(), run.durability);
        !w) {
      return tl::unexpected(unwritten(w.error()));
    }
  }
  const fs::path steps = run.out_dir / "steps.csv";
  if (auto w = write_steps_csv(trajectory, steps, run.durability); !w) {
    return tl::unexpected(unwritten(w.error()));
  }
  if (auto w = write_csv_metadata(steps, "boomsim steps: the integrator's internal steps",
                                  steps_csv_columns(), run.durability);
      !w) {
    return tl::unexpected(unwritten(w.error()));
  }
  run.stage_done("csv", start);
  return {};
}

// The figures, drawn on their own thread while the video is made (each leaves a core idle part
// of the time); with a video their progress is only their summary line.
class FiguresThread {
 public:
  FiguresThread(RunContext& run, const sim::Trajectory& trajectory,
                const render::RenderModule* module, bool video_asked)
      : run_(run) {
    thread_ = std::jthread(
        [this, &trajectory, module, video_asked] { draw(trajectory, module, video_asked); });
  }
  // Waits for the figures (once); false when they failed, with error() saying why.
  bool finish() {
    if (!thread_.joinable()) return error_.empty();
    thread_.join();
    run_.record.stages.push_back({"figures", seconds_});
    return error_.empty();
  }
  const std::string& error() const { return error_; }

 private:
  void draw(const sim::Trajectory& trajectory, const render::RenderModule* module,
            bool video_asked) {
    const Job& job = run_.job();
    const auto start = std::chrono::steady_clock::now();
    const render::FigureRun figure_run{job.name,
                                       &trajectory,
                                       job.scenario.controller.c1,
                                       job.scenario.controller.c2,
                                       &job.scenario.actuators,
                                       &job.scenario.disturbance,
                                       job.video.deflection_floor,
                                       &job.scenario.chassis};
    render::FigureProgress figure_progress;
    if (!video_asked) figure_progress = [this](double f) { run_.progress.update("figures", f); };
    tl::expected<std::vector<render::DrawnFigure>, std::string> drawn;
    // An exception must not leave this thread (it would end the process).
    if (auto e = exception_from([&] {
          drawn = module->draw_figures({figure_run}, job.figures, run_.sink(), figure_progress);
        })) {
      drawn = tl::unexpected(*e);
    }
    seconds_ = seconds_since(start);
    if (!drawn) {
      error_ = drawn.error();
      run_.progress.done("figures", "failed");
      return;
    }
    run_.progress.done("figures", std::to_string(drawn->size()) + " figures in " +
                                      std::to_string(static_cast<int>(1e3 * seconds_)) + " ms");
  }

  RunContext& run_;
  std::string error_;
  double seconds_ = 0;
  std::jthread thread_;
};

Stage write_video_stage(RunContext& run, const sim::Trajectory& trajectory,
                        const render::RenderModule* module) {
  const Job& job = run.job();
  const auto start = std::chrono::steady_clock::now();
  const fs::path partial = run.out_dir / ".video.partial.mp4";
  tl::expected<render::VideoResult, std::string> video;
  if (auto e = exception_from([&] {
        video = module->write_video(trajectory, job.video, job.name, partial, run.sink(),
                                    [&](double f) { run.progress.update("video", f); });
      })) {
    video = tl::unexpected(*e);
  }
  if (video) {
    if (auto p = publish_file(partial, run.out_dir / "video.mp4", run.durability); !p) {
      run.unwritable = true;
      video = tl::unexpected(p.error());
    }
  }
  if (!video) {
    // The render module says a full disk in strerror(ENOSPC)'s words (its encoder reports no
    // failed write): the machine's failure, as a file the sink could not write is.
    if (video.error().find(std::strerror(ENOSPC)) != std::string::npos) run.unwritable = true;
    std::error_code ec;
    fs::remove(partial, ec);
    run.progress.done("video", "failed");
    return tl::unexpected(run.picture_failure("video: " + video.error()));
  }
  run.stage_done("video", start);
  run.record.video =
      VideoRecord{video->encoder, video->gl_version,   video->gl_renderer,   video->assets,
                  video->frames,  video->exaggeration, job.video.auto_speed, video->frame_times,
                  video->slowest, video->fastest};
  char summary[160];
  std::snprintf(summary, sizeof summary,
                "%ld frames %dx%d in %.1f s, deflection drawn x%.4g (0: straight), %zu stills",
                video->frames, job.video.width, job.video.height, video->seconds,
                video->exaggeration, video->stills.size());
  run.progress.done("video", summary);
  return {};
}

// The pictures: the figures beside the video, or the figures alone.
Stage draw_pictures(RunContext& run, const sim::Trajectory& trajectory, OutputSet outputs,
                    const render::RenderModule* module) {
  const bool video_asked = outputs.has(Output::video);
  std::optional<FiguresThread> figures;
  if (outputs.has(Output::figures)) figures.emplace(run, trajectory, module, video_asked);
  if (video_asked) {
    if (auto video = write_video_stage(run, trajectory, module); !video) {
      if (figures) figures->finish();
      return video;
    }
  }
  if (figures && !figures->finish())
    return tl::unexpected(run.picture_failure("figures: " + figures->error()));
  return {};
}

tl::expected<nlohmann::json, RunFailure> write_metrics_stage(RunContext& run,
                                                             const sim::Trajectory& trajectory) {
  const auto start = std::chrono::steady_clock::now();
  nlohmann::json metrics = compute_metrics(run.job(), trajectory);
  if (auto w = write_file_atomically(run.out_dir / "metrics.json", metrics.dump(2) + "\n",
                                     run.durability);
      !w) {
    return tl::unexpected(unwritten(w.error()));
  }
  run.stage_done("metrics", start);
  return metrics;
}

Stage write_report_stage(RunContext& run, const nlohmann::json& metrics) {
  const Job& job = run.job();
  const auto start = std::chrono::steady_clock::now();
  run.record.finished = std::chrono::system_clock::now();
  auto html = render_report({{job.name, job, metrics, manifest_header(run.record)}}, run.out_dir,
                            render::figure_names(job.figures));
  if (!html) return tl::unexpected(other(html.error()));
  if (auto w = write_file_atomically(run.out_dir / "report.html", *html, run.durability); !w) {
    return tl::unexpected(unwritten(w.error()));
  }
  run.stage_done("report", start);
  return {};
}

tl::expected<nlohmann::json, RunFailure> write_manifest_stage(RunContext& run,
                                                              const nlohmann::json& extra) {
  run.record.finished = std::chrono::system_clock::now();
  nlohmann::json manifest = manifest_header(run.record);
  manifest.update(extra);
  if (auto files = add_output_files(manifest, run.out_dir); !files) {
    return tl::unexpected(unwritten(files.error()));
  }
  // Every file's bytes were synced before its rename; one fsync of the folder makes all the names
  // durable, manifest.json's last of all.
  if (auto w = write_file_atomically(
          run.out_dir / "manifest.json", manifest.dump(2) + "\n",
          run.durability == Durability::none ? Durability::none : Durability::full);
      !w) {
    return tl::unexpected(unwritten(w.error()));
  }
  return manifest;
}

tl::expected<sim::Trajectory, RunFailure> simulate_stage(RunContext& run) {
  const auto start = std::chrono::steady_clock::now();
  auto trajectory =
      sim::simulate(run.job().scenario, [&](double f) { run.progress.update("simulate", f); });
  if (!trajectory) {
    run.progress.done("simulate", "failed");
    return tl::unexpected(
        RunFailure{FailureKind::simulation_failed,
                   "simulation failed at t = " + std::to_string(trajectory.error().time_reached) +
                       " s: " + trajectory.error().message});
  }
  run.stage_done("simulate", start);
  run.record.solver = trajectory->stats;
  run.record.method = trajectory->method;
  run.record.envelope = trajectory->envelope;
  run.progress.done("simulate", statistics_line(*trajectory));
  return std::move(*trajectory);
}

}  // namespace

tl::expected<RunEnd, RunFailure> write_run(const LoadedJob& loaded, const fs::path& out_dir,
                                           OutputSet outputs, const render::RenderModule* module,
                                           ProgressLine& progress, const RunSettings& settings) {
  const Job& job = loaded.job;
  if (auto too_long = video_too_long(job); too_long && outputs.has(Output::video)) {
    return tl::unexpected(RunFailure{FailureKind::invalid_job, loaded.source + ": " + *too_long});
  }
  if (outputs.draws() && !module) {
    return tl::unexpected(other("the render module was not loaded"));
  }
  RunRecord record = start_record(loaded);
  RunContext run{loaded, out_dir, settings.durability, progress, record};
  if (auto w = write_file_atomically(out_dir / "job.resolved.toml", resolved_job_toml(job),
                                     settings.durability);
      !w) {
    return tl::unexpected(unwritten(w.error()));
  }
  auto trajectory = simulate_stage(run);
  if (!trajectory) return tl::unexpected(trajectory.error());
  if (outputs.has(Output::csv)) {
    if (auto csv = write_csv_stage(run, *trajectory); !csv) return tl::unexpected(csv.error());
  }
  if (auto pictures = draw_pictures(run, *trajectory, outputs, module); !pictures)
    return tl::unexpected(pictures.error());
  auto metrics = write_metrics_stage(run, *trajectory);
  if (!metrics) return tl::unexpected(metrics.error());
  if (outputs.has(Output::report)) {
    if (auto report = write_report_stage(run, *metrics); !report)
      return tl::unexpected(report.error());
  }
  auto manifest = write_manifest_stage(run, settings.manifest_extra);
  if (!manifest) return tl::unexpected(manifest.error());
  const RunEnd end{trajectory->envelope};
  if (settings.keep)
    *settings.keep = RunResult{std::move(*trajectory), std::move(*metrics), std::move(*manifest)};
  return end;
}

tl::expected<RunResult, RunFailure> run_in_memory(const LoadedJob& loaded, ProgressLine& progress) {
  RunRecord record = start_record(loaded);
  const fs::path nowhere;
  RunContext run{loaded, nowhere, Durability::none, progress, record};
  auto trajectory = simulate_stage(run);
  if (!trajectory) return tl::unexpected(trajectory.error());
  const auto start = std::chrono::steady_clock::now();
  nlohmann::json metrics = compute_metrics(loaded.job, *trajectory);
  run.stage_done("metrics", start);
  record.finished = std::chrono::system_clock::now();
  nlohmann::json manifest = manifest_header(record);
  return RunResult{std::move(*trajectory), std::move(metrics), std::move(manifest)};
}

}  // namespace boomsim::server
