// The render module's entry point: the only symbol boomsim-render.so exports.
#include "render/module.h"
#include "render/bode_figures.h"
#include "render/figures.h"
#include "render/offscreen_gl.h"
#include "render/stability_figures.h"
#include "render/study_figures.h"
#include "render/video.h"

namespace {

using namespace boomsim::render;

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

tl::expected<VideoResult, std::string> video(const boomsim::sim::Trajectory& trajectory,
                                             const VideoSpec& spec, const std::string& title,
                                             const std::filesystem::path& mp4,
                                             const VideoFileSink& sink,
                                             const VideoProgress& progress) {
  return write_video(trajectory, spec, title, mp4, sink, progress);
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const RenderModule* boomsim_render_module() {
  // The loader calls this before the caller starts any thread of its own (setenv is not
  // thread-safe), and before the first GL context reads LP_NUM_THREADS.
  default_llvmpipe_threads();
  static const RenderModule module{
      kRenderModuleAbi, render_module_build(), draw, study, bode, stability, video};
  return &module;
}
