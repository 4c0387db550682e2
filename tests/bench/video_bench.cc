// Prints, for the paper job's video (default 1280x720, 30 fps, 20 s: 600 frames): render-only
// fps, encode-only fps, end-to-end seconds of the overlapped stage and its peak memory.
// Targets on the 2-core machine: end-to-end <= 0.8 x (render-only + encode-only) and < 8 s.
//   video_bench [WIDTH HEIGHT] [ANTIALIAS] [DURATION]   e.g. video_bench 1920 1080 fxaa 20
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "render/meshes.h"
#include "render/offscreen_gl.h"
#include "render/scene.h"
#include "render/video.h"
#include "sim/simulate.h"

namespace {

double peak_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace boomsim;
  render::default_llvmpipe_threads();  // as boomsim does
  render::VideoSpec spec;
  double duration = 20;
  if (argc >= 3) spec.width = std::atoi(argv[1]), spec.height = std::atoi(argv[2]);
  if (argc >= 4) {
    const std::string aa = argv[3];
    for (auto a : {render::Antialias::none, render::Antialias::fxaa, render::Antialias::msaa2,
                   render::Antialias::msaa4}) {
      if (aa == render::to_string(a)) spec.antialias = a;
    }
  }
  if (argc >= 5) duration = std::atof(argv[4]);
  spec.stills.clear();
  sim::Scenario scenario;
  scenario.solver.duration = duration;
  const sim::Trajectory traj = *sim::simulate(scenario);
  const long frames = render::video_frame_count(spec, duration);
  const auto folder = std::filesystem::temp_directory_path() / "boomsim-video-bench";
  std::filesystem::create_directories(folder);
  std::printf("paper job video: %dx%d, %d fps, %g s, %ld frames, antialias %s\n", spec.width,
              spec.height, spec.fps, duration, frames, render::to_string(spec.antialias));
  std::printf("peak memory before the video: %.0f MiB; LP_NUM_THREADS=%s\n", peak_mib(),
              std::getenv("LP_NUM_THREADS"));

  // End to end first, so that its peak memory is not hidden by the frames kept below.
  auto t = std::chrono::steady_clock::now();
  auto none = [](const std::string&,
                 std::span<const std::uint8_t>) -> tl::expected<void, std::string> { return {}; };
  auto video = render::write_video(traj, spec, "paper", folder / "video.mp4", none);
  if (!video) {
    std::fprintf(stderr, "video_bench: %s\n", video.error().c_str());
    return 1;
  }
  const double end_to_end = since(t);
  std::printf(
      "end to end (render thread + encoder, overlapped): %.2f s, %.0f fps; peak memory "
      "%.0f MiB; render thread busy %.2f s, encoder busy %.2f s\n",
      end_to_end, frames / end_to_end, peak_mib(), video->render_seconds, video->encode_seconds);
  std::printf("%s on %s; %s\n", video->gl_version.c_str(), video->gl_renderer.c_str(),
              video->encoder.c_str());

  // Render only, keeping every frame for the encoder-only run.
  std::vector<cv::Mat> kept(static_cast<std::size_t>(frames));
  auto scene = render::SceneRenderer::create(traj, spec, "paper", render::asset_folder().string());
  if (!scene) {
    std::fprintf(stderr, "video_bench: %s\n", scene.error().c_str());
    return 1;
  }
  // Render only: into one reused frame, as the pipeline does (fresh frames would add page faults).
  cv::Mat frame;
  t = std::chrono::steady_clock::now();
  for (long k = 0; k < frames; ++k) (*scene)->render(k * spec.speed / spec.fps, frame);
  const double render_only = since(t);
  for (long k = 0; k < frames; ++k) (*scene)->render(k * spec.speed / spec.fps, kept[k]);
  auto writer =
      render::H264Writer::open(folder / "encode-only.mp4", spec.width, spec.height, spec.fps);
  if (!writer) return 1;
  t = std::chrono::steady_clock::now();
  for (const cv::Mat& f : kept) {
    if (!(*writer)->write(f)) return 1;
  }
  (*writer)->close();
  const double encode_only = since(t);
  std::printf("render only: %.2f s, %.0f fps\n", render_only, frames / render_only);
  std::printf("encode only: %.2f s, %.0f fps\n", encode_only, frames / encode_only);
  std::printf(
      "end to end / (render only + encode only) = %.2f (target <= 0.80); end to end "
      "%.2f s (target < 8 s for 600 frames)\n",
      end_to_end / (render_only + encode_only), end_to_end);
  std::filesystem::remove_all(folder);
  return 0;
}
