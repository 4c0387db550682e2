// One run, stage by stage, built in a private folder beside its target (run_folder.h). Every
// file's bytes are synced as it is written; the folder is synced once, with manifest.json, which
// comes last; then the folder is published in one rename.
#include "server/run/run.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/module.h"
#include "server/base/atomic_file.h"
#include "server/outputs/manifest.h"
#include "server/outputs/metrics.h"
#include "server/outputs/report.h"
#include "server/outputs/trajectory_csv.h"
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

}  // namespace

bool outputs_draw(const std::set<std::string>& outputs) {
  return outputs.count("figures") > 0 || outputs.count("video") > 0;
}

render::FigureSink folder_sink(const fs::path& folder, Durability durability) {
  return [folder, durability](const std::string& name, std::span<const std::uint8_t> bytes) {
    return write_file_atomically(
        folder / name, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
        durability);
  };
}

tl::expected<void, RunFailure> run_job(const LoadedJob& loaded, const fs::path& target,
                                       const std::set<std::string>& outputs, ProgressLine& progress,
                                       bool replace_any) {
  const Job& job = loaded.job;
  if (auto too_long = video_too_long(job); too_long && outputs.count("video")) {
    return tl::unexpected(RunFailure{FailureKind::invalid_job, loaded.source + ": " + *too_long});
  }
  // Loaded before any thread starts and before the simulation, so that a missing module costs
  // nothing but the message.
  const render::RenderModule* module = nullptr;
  if (outputs_draw(outputs)) {
    auto loaded_module =
        render::load_render_module(outputs.count("video") ? "the video" : "figures");
    if (!loaded_module) return tl::unexpected(other(loaded_module.error()));
    module = *loaded_module;
  }
  auto run_folder = RunFolder::open(target, replace_any);
  if (!run_folder) return tl::unexpected(other(run_folder.error()));
  if (auto written = write_run(loaded, run_folder->building(), outputs, module, progress);
      !written) {
    return tl::unexpected(written.error());
  }
  // The whole run appears in the target at once, replacing the earlier one.
  if (auto published = run_folder->publish(); !published) {
    return tl::unexpected(other(published.error()));
  }
  return {};
}

tl::expected<void, RunFailure> write_run(const LoadedJob& loaded, const fs::path& out_dir,
                                         const std::set<std::string>& outputs,
                                         const render::RenderModule* module, ProgressLine& progress,
                                         const RunSettings& settings) {
  const Job& job = loaded.job;
  const Durability durability = settings.durability;
  if (auto too_long = video_too_long(job); too_long && outputs.count("video")) {
    return tl::unexpected(RunFailure{FailureKind::invalid_job, loaded.source + ": " + *too_long});
  }
  if (outputs_draw(outputs) && !module) {
    return tl::unexpected(other("the render module was not loaded"));
  }
  RunRecord record{
      loaded.source, loaded.text, job, std::chrono::system_clock::now(), {}, {}, {}, {}, {}};
  std::error_code ec;
  if (auto w =
          write_file_atomically(out_dir / "job.resolved.toml", resolved_job_toml(job), durability);
      !w) {
    return tl::unexpected(other(w.error()));
  }

  auto stage_start = std::chrono::steady_clock::now();
  auto trajectory = sim::simulate(job.scenario, [&](double f) { progress.update("simulate", f); });
  if (!trajectory) {
    progress.done("simulate", "failed");
    return tl::unexpected(
        RunFailure{FailureKind::simulation_failed,
                   "simulation failed at t = " + std::to_string(trajectory.error().time_reached) +
                       " s: " + trajectory.error().message});
  }
  record.stages.push_back({"simulate", seconds_since(stage_start)});
  record.solver = trajectory->stats;
  record.method = trajectory->method;
  progress.done("simulate", statistics_line(*trajectory));

  if (outputs.count("csv")) {
    stage_start = std::chrono::steady_clock::now();
    // One after the other: after the first failure nothing more is written.
    if (auto w = write_trajectory_csv(*trajectory, out_dir / "trajectory.csv",
                                      csv_extras(job.scenario), durability);
        !w) {
      return tl::unexpected(other(w.error()));
    }
    if (!trajectory->measured.empty()) {
      if (auto w = write_measured_csv(*trajectory, out_dir / "measured.csv", durability); !w) {
        return tl::unexpected(other(w.error()));
      }
    }
    if (auto w = write_steps_csv(*trajectory, out_dir / "steps.csv", durability); !w) {
      return tl::unexpected(other(w.error()));
    }
    record.stages.push_back({"csv", seconds_since(stage_start)});
  }
  // Figures are drawn on their own thread while the video is made (each leaves a core idle part
  // of the time); with a video their progress is only their summary line.
  const bool video_asked = outputs.count("video") > 0;
  std::string figures_error;
  double figures_seconds = 0;
  std::jthread figures;
  if (outputs.count("figures")) {
    figures = std::jthread([&] {
      const auto start = std::chrono::steady_clock::now();
      const render::FigureRun run{job.name,
                                  &*trajectory,
                                  job.scenario.controller.c1,
                                  job.scenario.controller.c2,
                                  &job.scenario.actuators,
                                  &job.scenario.disturbance,
                                  job.video.deflection_floor};
      render::FigureProgress figure_progress;
      if (!video_asked) figure_progress = [&](double f) { progress.update("figures", f); };
      tl::expected<std::vector<render::DrawnFigure>, std::string> drawn;
      // An exception must not leave this thread (it would end the process).
      if (auto e = exception_from([&] {
            drawn = module->draw_figures({run}, job.figures, folder_sink(out_dir, durability),
                                         figure_progress);
          })) {
        drawn = tl::unexpected(*e);
      }
      figures_seconds = seconds_since(start);
      if (!drawn) {
        figures_error = drawn.error();
        progress.done("figures", "failed");
        return;
      }
      progress.done("figures", std::to_string(drawn->size()) + " figures in " +
                                   std::to_string(static_cast<int>(1e3 * figures_seconds)) + " ms");
    });
  }
  auto figures_done = [&]() -> bool {
    if (!figures.joinable()) return true;
    figures.join();
    record.stages.push_back({"figures", figures_seconds});
    return figures_error.empty();
  };
  if (!video_asked && !figures_done()) return tl::unexpected(other("figures: " + figures_error));
  if (video_asked) {
    stage_start = std::chrono::steady_clock::now();
    const fs::path partial = out_dir / ".video.partial.mp4";
    tl::expected<render::VideoResult, std::string> video;
    if (auto e = exception_from([&] {
          video = module->write_video(*trajectory, job.video, job.name, partial,
                                      folder_sink(out_dir, durability),
                                      [&](double f) { progress.update("video", f); });
        })) {
      video = tl::unexpected(*e);
    }
    if (video) {
      if (auto p = publish_file(partial, out_dir / "video.mp4", durability); !p)
        video = tl::unexpected(p.error());
    }
    if (!video) {
      fs::remove(partial, ec);
      progress.done("video", "failed");
      figures_done();
      return tl::unexpected(other("video: " + video.error()));
    }
    record.stages.push_back({"video", seconds_since(stage_start)});
    record.video =
        VideoRecord{video->encoder, video->gl_version,   video->gl_renderer,   video->assets,
                    video->frames,  video->exaggeration, job.video.auto_speed, video->frame_times,
                    video->slowest, video->fastest};
    char summary[160];
    std::snprintf(summary, sizeof summary,
                  "%ld frames %dx%d in %.1f s, deflection drawn x%.4g (0: straight), %zu stills",
                  video->frames, job.video.width, job.video.height, video->seconds,
                  video->exaggeration, video->stills.size());
    progress.done("video", summary);
    if (!figures_done()) return tl::unexpected(other("figures: " + figures_error));
  }
  stage_start = std::chrono::steady_clock::now();
  const nlohmann::json metrics = compute_metrics(job, *trajectory);
  if (auto w = write_file_atomically(out_dir / "metrics.json", metrics.dump(2) + "\n", durability);
      !w) {
    return tl::unexpected(other(w.error()));
  }
  record.stages.push_back({"metrics", seconds_since(stage_start)});
  if (outputs.count("report")) {
    stage_start = std::chrono::steady_clock::now();
    record.finished = std::chrono::system_clock::now();
    auto html = render_report({{job.name, job, metrics, manifest_header(record)}}, out_dir,
                              render::figure_names(job.figures));
    if (!html) return tl::unexpected(other(html.error()));
    if (auto w = write_file_atomically(out_dir / "report.html", *html, durability); !w) {
      return tl::unexpected(other(w.error()));
    }
    record.stages.push_back({"report", seconds_since(stage_start)});
  }
  record.finished = std::chrono::system_clock::now();
  nlohmann::json manifest = manifest_header(record);
  manifest.update(settings.manifest_extra);
  if (auto files = add_output_files(manifest, out_dir); !files) {
    return tl::unexpected(other(files.error()));
  }
  // Every file's bytes were synced before its rename; one fsync of the folder makes all the names
  // durable, manifest.json's last of all.
  if (auto w = write_file_atomically(
          out_dir / "manifest.json", manifest.dump(2) + "\n",
          durability == Durability::none ? Durability::none : Durability::full);
      !w) {
    return tl::unexpected(other(w.error()));
  }
  return {};
}

}  // namespace boomsim::server
