// The render module's entry point: the only symbol boomsim-render.so exports. It draws the
// figures itself and hands the video to boomsim-video.so, loaded beside it on first need.
#include "render/module.h"

#include <dlfcn.h>

#include <mutex>
#include <system_error>

#include "render/bode_figures.h"
#include "render/figures.h"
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

// boomsim-video.so in this module's own folder (wherever the loader found this one).
fs::path video_module_path() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&video_module_path), &info) == 0 || !info.dli_fname)
    return kVideoModuleFile;
  std::error_code ec;
  const fs::path self = fs::canonical(info.dli_fname, ec);
  return (ec ? fs::path(info.dli_fname) : self).parent_path() / kVideoModuleFile;
}

tl::expected<const VideoModule*, std::string> open_video_module(const std::string& needed_by) {
  const fs::path path = video_module_path();
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return tl::unexpected("the video module is missing (looked for " + path.string() +
                          "); it is needed for " + needed_by);
  }
  return open_module<VideoModule>(path, kVideoModuleSymbol, "video module", needed_by);
}

std::once_flag video_once;
tl::expected<const VideoModule*, std::string> video_module =
    tl::unexpected(std::string("not loaded"));

tl::expected<void, std::string> load_video(const std::string& needed_by) {
  std::call_once(video_once, [&] { video_module = open_video_module(needed_by); });
  if (!video_module) return tl::unexpected(video_module.error());
  return {};
}

tl::expected<VideoResult, std::string> video(const boomsim::sim::Trajectory& trajectory,
                                             const VideoSpec& spec, const std::string& title,
                                             const fs::path& mp4, const VideoFileSink& sink,
                                             const VideoProgress& progress) {
  if (auto loaded = load_video("the video"); !loaded) return tl::unexpected(loaded.error());
  return (*video_module)->write_video(trajectory, spec, title, mp4, sink, progress);
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const RenderModule* boomsim_render_module() {
  static const RenderModule module{
      kRenderModuleAbi, render_module_build(), draw, study, bode, stability, load_video, video};
  return &module;
}
