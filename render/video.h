// The video stage: frames rendered on one thread and encoded to H.264 MP4 on another, through a
// bounded queue (memory does not grow with duration), then remuxed with the index at the front.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <tl/expected.hpp>

#include "render/video_spec.h"
#include "sim/trajectory.h"

namespace boomsim::render {

// H.264 (x264 through OpenCV's VideoWriter, avc1) into an MP4 file; every frame's size and type
// are checked before it goes in, since VideoWriter silently drops frames that do not match.
class H264Writer {
 public:
  static tl::expected<std::unique_ptr<H264Writer>, std::string> open(
      const std::filesystem::path& file, int width, int height, int fps);
  ~H264Writer();
  tl::expected<void, std::string> write(const cv::Mat& bgr);
  // Closes the file (VideoWriter writes its index last).
  void close();

 private:
  H264Writer() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The simulated time of each frame and the clock's speed factor there (simulated s per video s).
// A fixed speed: t = t0 + k speed / fps. With auto_speed the video lasts as long as the run and
// the clock runs at a speed inversely proportional to w, the square root of how fast the picture
// changes (the tracking errors' and the deflections' rates, each against its own peak), with w
// at least kQuietActivity: frame times are monotone, the first is t0, the last at most the end,
// and the fastest clock is at most 1 / kQuietActivity times the slowest.
struct FrameTimes {
  std::vector<double> t, speed;
  double slowest = 1, fastest = 1;
};
inline constexpr double kQuietActivity = 0.05;
inline constexpr double kStillDeflection = 1e-6;  // [m] below it, deflections set no pace
FrameTimes frame_times(const sim::Trajectory& trajectory, const VideoSpec& spec, long frames);

// Renders and encodes the video of `trajectory` into `mp4` (a complete, fast-start file when this
// returns; the caller publishes it), and hands each still's PNG to `sink`. Temp files go beside
// `mp4` and are removed.
tl::expected<VideoResult, std::string> write_video(const sim::Trajectory& trajectory,
                                                   const VideoSpec& spec, const std::string& title,
                                                   const std::filesystem::path& mp4,
                                                   const VideoFileSink& sink,
                                                   const VideoProgress& progress = {});

}  // namespace boomsim::render
