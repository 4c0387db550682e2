// The drawing stack (MathGL, OSMesa, assimp, OpenCV, libavformat) as modules loaded at run time,
// so that what draws nothing never loads it: `boomsim validate`, the spool client, boomsimd and
// CSV-only runs stay small and start fast. The module is `boomsim-render.so`, found relative to
// the running executable: beside it (the build tree) or in ../lib/boomsim/ (an installed tree).
// It draws the figures (MathGL). Their PNG encoder (OpenCV's image codecs: 90 shared objects,
// 65-130 ms to load) is `boomsim-png.so` beside it, loaded beside the first PNG figure's
// drawing; the video's stack (OSMesa and LLVM, assimp, OpenCV's videoio, libavformat: about 100
// more shared objects, 100 ms of CPU to load) is `boomsim-video.so`, loaded only for a video.
#pragma once

#include <cstdint>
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
inline constexpr int kRenderModuleAbi = 9;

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

  // Loads the video module (once; later calls return the first answer): callers that will make
  // a video call it first, before any thread of theirs, so that a missing or broken video module
  // is an error before anything is written. `needed_by` as load_render_module's.
  tl::expected<void, std::string> (*load_video)(const std::string& needed_by);

  // Loads the PNG module (once; later calls return the first answer), in the calling thread:
  // callers that will draw PNG figures call it first (a run before its simulation, a study
  // before its workers), so that a missing or broken PNG module is an error before anything is
  // written. Drawing a PNG figure loads it too, where no caller did.
  tl::expected<void, std::string> (*load_png_encoder)();

  // Renders and encodes the video of `trajectory` into `mp4` (see render/video.h), through the
  // video module (loaded here if load_video was not called).
  tl::expected<VideoResult, std::string> (*write_video)(
      const sim::Trajectory& trajectory, const VideoSpec& spec, const std::string& title,
      const std::filesystem::path& mp4, const VideoFileSink& sink, const VideoProgress& progress);
};

// What the video module offers: the one function only it can run.
struct VideoModule {
  int abi;  // kRenderModuleAbi
  const char* build;
  tl::expected<VideoResult, std::string> (*write_video)(
      const sim::Trajectory& trajectory, const VideoSpec& spec, const std::string& title,
      const std::filesystem::path& mp4, const VideoFileSink& sink, const VideoProgress& progress);
};

// What the PNG module offers: OpenCV's encoder, whose closure the figures' module leaves out.
struct PngModule {
  int abi;  // kRenderModuleAbi
  const char* build;
  tl::expected<std::vector<std::uint8_t>, std::string> (*encode_png)(const std::uint8_t* rgb,
                                                                     int width, int height, int dpi,
                                                                     int compression);
};

// The one symbol the module exports.
inline constexpr const char* kRenderModuleSymbol = "boomsim_render_module";
inline constexpr const char* kRenderModuleFile = "boomsim-render.so";
inline constexpr const char* kVideoModuleSymbol = "boomsim_video_module";
inline constexpr const char* kVideoModuleFile = "boomsim-video.so";  // beside kRenderModuleFile
inline constexpr const char* kPngModuleSymbol = "boomsim_png_module";
inline constexpr const char* kPngModuleFile = "boomsim-png.so";  // beside kRenderModuleFile

// The build a module must come from: project version, commit and compiler.
const char* render_module_build();

// The places the module is looked for, in order: the folders given to add_render_module_folder,
// then beside the executable and in its installed folder relative to it.
std::vector<std::filesystem::path> render_module_candidates();

// Looks for the module in `folder` first: for code that is not loaded by boomsim's executables
// (the Python package's extension finds the module relative to itself). Call it before the
// first load_render_module.
void add_render_module_folder(const std::filesystem::path& folder);

// dlopens `path` (kept loaded for the life of the process) and returns its symbol `symbol`
// (null where it has none), or an error naming `what` ("render module"), the path and `needed_by`.
tl::expected<void*, std::string> module_entry(const std::filesystem::path& path, const char* symbol,
                                              const std::string& what,
                                              const std::string& needed_by);

// The table the entry `symbol` of the module at `path` returns (RenderModule, VideoModule: abi
// and build first), refused unless it comes from this very build.
template <class Table>
tl::expected<const Table*, std::string> open_module(const std::filesystem::path& path,
                                                    const char* symbol, const std::string& what,
                                                    const std::string& needed_by) {
  auto entry = module_entry(path, symbol, what, needed_by);
  if (!entry) return tl::unexpected(entry.error());
  using Entry = const Table* (*)();
  const Table* table = *entry ? reinterpret_cast<Entry>(*entry)() : nullptr;
  if (!table || table->abi != kRenderModuleAbi ||
      std::string(table->build) != render_module_build()) {
    return tl::unexpected(path.string() + " is not the " + what + " of this boomsim (" +
                          render_module_build() + "; needed for " + needed_by +
                          "): reinstall boomsim or rebuild it");
  }
  return table;
}

// Loads the module once (later calls return the same table). `needed_by` says what asked for it
// ("figures", "the video"): a missing or broken module is an error naming the path and that.
tl::expected<const RenderModule*, std::string> load_render_module(const std::string& needed_by);

}  // namespace boomsim::render
