// The drawing stack (MathGL, OSMesa, assimp, OpenCV, libavformat) as a module loaded at run time,
// so that what draws nothing never loads it: `boomsim validate`, the spool client, boomsimd and
// CSV-only runs stay small and start fast. The module is `boomsim-render.so`, found relative to
// the running executable: beside it (the build tree) or in ../lib/boomsim/ (an installed tree).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "render/bode_figure_spec.h"
#include "render/figure_spec.h"
#include "render/stability_figure_spec.h"
#include "render/study_figure_spec.h"
#include "render/video_spec.h"
#include "sim/trajectory.h"

namespace boomsim::render {

// Bumped whenever RenderModule or a type it passes changes: a module of another build is refused.
inline constexpr int kRenderModuleAbi = 6;

// What the module offers, as plain function pointers (one table, looked up by one symbol).
struct RenderModule {
  int abi;
  const char* build;  // project version and compiler of the build that made it

  tl::expected<std::vector<DrawnFigure>, std::string> (*draw_figures)(
      const std::vector<FigureRun>& runs, const FigureSpec& spec, const FigureSink& sink,
      const FigureProgress& progress);

  // A study's figures (see render/study_figures.h).
  tl::expected<std::vector<DrawnFigure>, std::string> (*draw_study_figures)(
      const StudyFigureData& data, const FigureSink& sink);

  // A linear model's Bode figures (see render/bode_figures.h).
  tl::expected<std::vector<DrawnFigure>, std::string> (*draw_bode_figures)(
      const BodeFigureData& data, const FigureSink& sink);

  // `boomsim stability`'s margin figure (see render/stability_figures.h).
  tl::expected<std::vector<DrawnFigure>, std::string> (*draw_stability_figures)(
      const StabilityFigureData& data, const FigureSink& sink);

  // Renders and encodes the video of `trajectory` into `mp4` (see render/video.h).
  tl::expected<VideoResult, std::string> (*write_video)(
      const sim::Trajectory& trajectory, const VideoSpec& spec, const std::string& title,
      const std::filesystem::path& mp4, const VideoFileSink& sink, const VideoProgress& progress);
};

// The one symbol the module exports.
inline constexpr const char* kRenderModuleSymbol = "boomsim_render_module";
inline constexpr const char* kRenderModuleFile = "boomsim-render.so";

// The build a module must come from: project version, commit and compiler.
const char* render_module_build();

// The places the module is looked for, in order: the folders given to add_render_module_folder,
// then beside the executable and in its installed folder relative to it.
std::vector<std::filesystem::path> render_module_candidates();

// Looks for the module in `folder` first: for code that is not loaded by boomsim's executables
// (the Python package's extension finds the module relative to itself). Call it before the
// first load_render_module.
void add_render_module_folder(const std::filesystem::path& folder);

// Loads the module once (later calls return the same table). `needed_by` says what asked for it
// ("figures", "the video"): a missing or broken module is an error naming the path and that.
tl::expected<const RenderModule*, std::string> load_render_module(const std::string& needed_by);

}  // namespace boomsim::render
