// The render module's entry point: the only symbol boomsim-render.so exports. It draws the
// figures itself, encodes their PNGs through boomsim-png.so (render/png.h: loaded beside the
// first PNG figure's drawing) and hands the video to boomsim-video.so, loaded on first need;
// both sit beside it.
#include "render/module.h"

#include <dlfcn.h>

#include <mutex>
#include <system_error>

#include "render/bode_figures.h"
#include "render/figures.h"
#include "render/png.h"
#include "render/stability_figures.h"
#include "render/study_figures.h"

namespace {

using namespace boomsim::render;
namespace fs = std::filesystem;

tl::expected<std::vector<DrawnFigure>, std::string> draw(const std::vector<FigureRun>& runs,
                                                         const FigureSpec& spec,
                                                         const FigureSink& sink,
                                                         const FigureProgress& progress) {
  return draw_figures(runs, spec, sink, progress);
}

tl::expected<std::vector<DrawnFigure>, std::string> study(const StudyFigureData& data,
                                                          const FigureSink& sink) {
  return draw_study_figures(data, sink);
}

tl::expected<std::vector<DrawnFigure>, std::string> bode(const BodeFigureData& data,
                                                         const FigureSink& sink) {
  return draw_bode_figures(data, sink);
}

tl::expected<std::vector<DrawnFigure>, std::string> stability(const StabilityFigureData& data,
                                                              const FigureSink& sink) {
  return draw_stability_figures(data, sink);
}

// `file` in this module's own folder (wherever the loader found this one).
fs::path beside_this_module(const char* file) {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&beside_this_module), &info) == 0 || !info.dli_fname)
    return file;
  std::error_code ec;
  const fs::path self = fs::canonical(info.dli_fname, ec);
  return (ec ? fs::path(info.dli_fname) : self).parent_path() / file;
}

tl::expected<const VideoModule*, std::string> open_video_module(const std::string& needed_by) {
  const fs::path path = beside_this_module(kVideoModuleFile);
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return tl::unexpected("the video module is missing (looked for " + path.string() +
                          "); it is needed for " + needed_by);
  }
  return open_module<VideoModule>(path, kVideoModuleSymbol, "video module", needed_by);
}

tl::expected<const PngModule*, std::string> open_png_module() {
  const fs::path path = beside_this_module(kPngModuleFile);
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return tl::unexpected("the PNG module is missing (looked for " + path.string() +
                          "); it is needed for PNG figures, while SVG ones work without it");
  }
  return open_module<PngModule>(path, kPngModuleSymbol, "PNG module", "PNG figures");
}

std::once_flag video_once;
tl::expected<const VideoModule*, std::string> video_module =
    tl::unexpected(std::string("not loaded"));

tl::expected<void, std::string> load_video(const std::string& needed_by) {
  std::call_once(video_once, [&] { video_module = open_video_module(needed_by); });
  if (!video_module) return tl::unexpected(video_module.error());
  return {};
}

std::once_flag png_once;
tl::expected<const PngModule*, std::string> png_module = tl::unexpected(std::string("not loaded"));

tl::expected<VideoResult, std::string> video(const boomsim::sim::Trajectory& trajectory,
                                             const VideoSpec& spec, const std::string& title,
                                             const fs::path& mp4, const VideoFileSink& sink,
                                             const VideoProgress& progress) {
  if (auto loaded = load_video("the video"); !loaded) return tl::unexpected(loaded.error());
  return (*video_module)->write_video(trajectory, spec, title, mp4, sink, progress);
}

}  // namespace

namespace boomsim::render {

// Once, in the calling thread: a Plotter's storing thread, while its first figure is drawn, or a
// run or study before it starts.
tl::expected<void, std::string> prepare_png_encoder() {
  std::call_once(png_once, [] { png_module = open_png_module(); });
  if (!png_module) return tl::unexpected(png_module.error());
  return {};
}

tl::expected<std::vector<std::uint8_t>, std::string> encode_png(const std::uint8_t* rgb, int width,
                                                                int height, int dpi,
                                                                int compression) {
  if (auto loaded = prepare_png_encoder(); !loaded) return tl::unexpected(loaded.error());
  return (*png_module)->encode_png(rgb, width, height, dpi, compression);
}

}  // namespace boomsim::render

extern "C" __attribute__((visibility("default"))) const RenderModule* boomsim_render_module() {
  static const RenderModule module{
      kRenderModuleAbi, render_module_build(), draw, study, bode, stability,
      load_video,       prepare_png_encoder,   video};
  return &module;
}
