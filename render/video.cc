// write_video: render thread (3D picture and overlay) → bounded queue of recycled frames →
// encoder on the calling thread.
#include "render/video.h"

#include <sys/statvfs.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "render/meshes.h"
#include "render/mp4.h"
#include "render/png.h"
#include "render/scene.h"
#include "sim/guarded.h"

namespace boomsim::render {

struct H264Writer::Impl {
  cv::VideoWriter writer;
  int width, height;
};

tl::expected<std::unique_ptr<H264Writer>, std::string> H264Writer::open(
    const std::filesystem::path& file, int width, int height, int fps) {
  if (width % 2 || height % 2) {
    return tl::unexpected("H.264 yuv420p needs an even width and height, got " +
                          std::to_string(width) + "x" + std::to_string(height));
  }
  std::unique_ptr<H264Writer> w(new H264Writer);
  w->impl_ = std::make_unique<Impl>();
  w->impl_->width = width;
  w->impl_->height = height;
  const bool opened = w->impl_->writer.open(file.string(), cv::CAP_FFMPEG,
                                            cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps,
                                            cv::Size(width, height), true);
  if (!opened || !w->impl_->writer.isOpened()) {
    return tl::unexpected("OpenCV's VideoWriter cannot open an H.264 (avc1) MP4 at " +
                          file.string() + " (is FFmpeg's libx264 installed?)");
  }
  return w;
}

H264Writer::~H264Writer() {
  close();
}

tl::expected<void, std::string> H264Writer::write(const cv::Mat& bgr) {
  if (bgr.cols != impl_->width || bgr.rows != impl_->height || bgr.type() != CV_8UC3) {
    return tl::unexpected("a frame of " + std::to_string(bgr.cols) + "x" +
                          std::to_string(bgr.rows) + " type " + std::to_string(bgr.type()) +
                          " does not match the video's " + std::to_string(impl_->width) + "x" +
                          std::to_string(impl_->height) + " 8-bit BGR");
  }
  impl_->writer.write(bgr);
  return {};
}

void H264Writer::close() {
  if (impl_ && impl_->writer.isOpened()) impl_->writer.release();
}

namespace {

// Frames travel render → encoder through `full`, and back through `empty` to be drawn again,
// so at most `capacity` frames exist at once.
class FrameQueue {
 public:
  FrameQueue(int capacity, int width, int height) {
    for (int i = 0; i < capacity; ++i) empty_.emplace_back(height, width, CV_8UC3);
  }
  std::optional<cv::Mat> take_empty() { return take(empty_); }
  std::optional<cv::Mat> take_full() { return take(full_); }
  void give_full(cv::Mat m) { give(full_, std::move(m)); }
  void give_empty(cv::Mat m) { give(empty_, std::move(m)); }
  // No more frames will come (the producer finished or failed) or are wanted (the consumer failed).
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    changed_.notify_all();
  }

 private:
  std::optional<cv::Mat> take(std::deque<cv::Mat>& from) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return !from.empty() || closed_; });
    if (from.empty()) return std::nullopt;
    cv::Mat m = std::move(from.front());
    from.pop_front();
    return m;
  }
  void give(std::deque<cv::Mat>& to, cv::Mat m) {
    std::lock_guard lock(mutex_);
    to.push_back(std::move(m));
    changed_.notify_all();
  }
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<cv::Mat> empty_, full_;
  bool closed_ = false;
};

double since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

FrameTimes frame_times(const sim::Trajectory& trajectory, const VideoSpec& spec, long frames) {
  FrameTimes out;
  const auto& samples = trajectory.samples;
  if (samples.empty() || frames < 1) return out;
  const double t0 = samples.front().t, t1 = samples.back().t;
  out.t.resize(static_cast<std::size_t>(frames));
  out.speed.resize(out.t.size());
  if (!spec.auto_speed || samples.size() < 2 || !(t1 > t0)) {
    for (long k = 0; k < frames; ++k) {
      out.t[k] = std::min(t1, t0 + k * spec.speed / spec.fps);
      out.speed[k] = spec.speed;
    }
    out.slowest = out.fastest = spec.speed;
    return out;
  }
  // How fast the picture changes between samples: the tracking errors' and the deflections'
  // rates, each against its own largest, the larger of the two; never below kQuietActivity.
  const std::size_t n = samples.size();
  std::vector<double> error_rate(n - 1), bend_rate(n - 1);
  double error_peak = 0, bend_peak = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double dt = samples[i + 1].t - samples[i].t;
    const sim::Vector6 e0 = samples[i].x1 - samples[i].r, e1 = samples[i + 1].x1 - samples[i + 1].r;
    error_rate[i] = dt > 0 ? (e1.head<2>() - e0.head<2>()).norm() / dt : 0;
    bend_rate[i] = dt > 0 ? (e1.tail<4>() - e0.tail<4>()).norm() / dt : 0;
    error_peak = std::max(error_peak, error_rate[i]);
    bend_peak = std::max(bend_peak, bend_rate[i]);
  }
  // Cumulative video time W at each sample, W' = w(t) in [kQuietActivity, 1].
  std::vector<double> W(n, 0.0), w(n - 1);
  // Deflections below a micrometre are the solver's noise, not motion: they set no pace.
  double bend_size = 0;
  for (const sim::Sample& x : samples)
    bend_size = std::max(bend_size, x.x1.tail<4>().cwiseAbs().maxCoeff());
  if (bend_size < kStillDeflection) bend_peak = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double a = error_peak > 0 ? error_rate[i] / error_peak : 0;
    const double b = bend_peak > 0 ? bend_rate[i] / bend_peak : 0;
    // The square root: a decaying transient stays slow for its whole visible length, not just
    // its first instants.
    w[i] = std::max(kQuietActivity, std::sqrt(std::max(a, b)));
    W[i + 1] = W[i] + w[i] * (samples[i + 1].t - samples[i].t);
  }
  // The video lasts as long as the run: video time v = (t1 - t0) W / W(end).
  const double scale = (t1 - t0) / W.back();
  std::size_t i = 0;
  out.slowest = INFINITY;
  out.fastest = 0;
  for (long k = 0; k < frames; ++k) {
    const double v = std::min(static_cast<double>(k) / spec.fps, t1 - t0) / scale;  // in W
    while (i + 2 < n && W[i + 1] < v) ++i;
    const double f = std::clamp((v - W[i]) / (W[i + 1] - W[i]), 0.0, 1.0);
    out.t[k] = std::min(t1, samples[i].t + f * (samples[i + 1].t - samples[i].t));
    out.speed[k] = 1.0 / (scale * w[i]);  // dt/dv, with dv/dt = scale w
    out.slowest = std::min(out.slowest, out.speed[k]);
    out.fastest = std::max(out.fastest, out.speed[k]);
  }
  return out;
}

namespace {

// OpenCV's writer does not report a write that failed: a video that fails while the file system
// of its file has less than this free is said to have failed for want of space (the machine's
// failure, not the job's), in strerror(ENOSPC)'s words.
constexpr unsigned long long kRoomForAVideo = 1ull << 20;

std::string with_full_disk(const std::filesystem::path& file, std::string error) {
  struct statvfs st {};
  if (statvfs(file.parent_path().empty() ? "." : file.parent_path().c_str(), &st) != 0)
    return error;
  const unsigned long long free = static_cast<unsigned long long>(st.f_bavail) * st.f_frsize;
  if (free >= kRoomForAVideo) return error;
  return "cannot write " + file.string() + ": " + std::strerror(ENOSPC) + " (" +
         std::to_string(free) + " bytes free; " + error + ")";
}

}  // namespace

tl::expected<VideoResult, std::string> write_video(const sim::Trajectory& trajectory,
                                                   const VideoSpec& spec, const std::string& title,
                                                   const std::filesystem::path& mp4,
                                                   const VideoFileSink& sink,
                                                   const VideoProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  if (trajectory.samples.empty()) return tl::unexpected(std::string("nothing was simulated"));
  const double duration = trajectory.samples.back().t - trajectory.samples.front().t;
  const long frames = video_frame_count(spec, duration);
  const FrameTimes times = frame_times(trajectory, spec, frames);
  // The trail a frame adds to the path is sized by the fastest the clock runs.
  VideoSpec scene_spec = spec;
  scene_spec.speed = times.fastest;
  std::filesystem::path encoding = mp4;
  encoding.replace_filename(std::string(".").append(mp4.stem().string()).append(".encoding.mp4"));

  auto writer = H264Writer::open(encoding, spec.width, spec.height, spec.fps);
  if (!writer) return tl::unexpected(writer.error());

  VideoResult result;
  result.frames = frames;
  result.frame_times = times.t;
  result.slowest = times.slowest;
  result.fastest = times.fastest;
  FrameQueue queue(std::max(2, spec.queue_frames), spec.width, spec.height);
  std::string render_error;
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> stills;
  // The scene lives on the render thread (its GL context is current there) and draws whole
  // frames, overlay included: the encoder thread only encodes, as it is the longer of the two.
  result.assets = asset_folder().string();
  const auto render_all = [&] {
    const auto busy_start = std::chrono::steady_clock::now();
    double waiting = 0;
    auto scene = SceneRenderer::create(trajectory, scene_spec, title, result.assets);
    if (!scene) {
      render_error = scene.error();
      queue.close();
      return;
    }
    result.exaggeration = (*scene)->exaggeration();
    result.gl_version = (*scene)->gl_version();
    result.gl_renderer = (*scene)->gl_renderer();
    for (long k = 0; k < frames; ++k) {
      const auto wait_start = std::chrono::steady_clock::now();
      std::optional<cv::Mat> frame = queue.take_empty();
      waiting += since(wait_start);
      if (!frame) break;  // the encoder gave up
      (*scene)->render(times.t[k], *frame, spec.auto_speed ? times.speed[k] : 0);
      queue.give_full(std::move(*frame));
    }
    queue.close();
    // Stills come after the frames, so that the encoder starts at once and the PNGs are made
    // while it finishes.
    cv::Mat still, rgb;
    for (std::size_t i = 0; i < spec.stills.size() && render_error.empty(); ++i) {
      (*scene)->render(spec.stills[i], still);
      cv::cvtColor(still, rgb, cv::COLOR_BGR2RGB);
      auto png = encode_png(rgb.data, rgb.cols, rgb.rows, 96);
      if (png) {
        stills.emplace_back(still_file_name(spec.stills[i]), std::move(*png));
      } else {
        render_error = png.error();
      }
    }
    result.render_seconds = since(busy_start) - waiting;
  };
  // An exception on either thread (OpenCV throws cv::Exception, allocations bad_alloc) becomes
  // the video's error: it must neither leave a thread (std::terminate) nor leave the other
  // thread waiting on the queue.
  std::thread renderer([&] {
    if (auto e = exception_from(render_all)) render_error = "rendering failed: " + *e;
    queue.close();
  });

  std::string encode_error;
  long written = 0;
  const auto encode_all = [&] {
    while (std::optional<cv::Mat> frame = queue.take_full()) {
      const auto t = std::chrono::steady_clock::now();
      if (auto w = (*writer)->write(*frame); !w) {
        encode_error = w.error();
        break;
      }
      result.encode_seconds += since(t);
      queue.give_empty(std::move(*frame));
      ++written;
      if (progress && (written % 10 == 0 || written == frames)) {
        progress(static_cast<double>(written) / frames);
      }
    }
  };
  if (auto e = exception_from(encode_all)) encode_error = "encoding failed: " + *e;
  queue.close();
  renderer.join();
  (*writer)->close();
  auto cleanup = [&] {
    std::error_code ec;
    std::filesystem::remove(encoding, ec);
  };
  // Said before the encoded file is removed: its bytes may be what filled the disk.
  auto fail = [&](const std::filesystem::path& file, const std::string& error) {
    std::string said = with_full_disk(file, error);
    cleanup();
    return tl::unexpected(said);
  };
  if (!render_error.empty() || !encode_error.empty())
    return fail(encoding, render_error.empty() ? encode_error : render_error);
  if (written != frames) {
    return fail(encoding, "only " + std::to_string(written) + " of " + std::to_string(frames) +
                              " frames were encoded");
  }
  auto remuxed = remux_faststart(encoding, mp4);
  if (!remuxed) return fail(mp4, remuxed.error());
  cleanup();
  for (auto& [name, bytes] : stills) {
    if (auto w = sink(name, bytes); !w) return tl::unexpected(w.error());
    result.stills.push_back(name);
  }
  result.encoder = h264_encoder_description();
  result.seconds = since(start);
  return result;
}

}  // namespace boomsim::render
