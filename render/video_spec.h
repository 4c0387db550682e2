// What a job asks of its video: size, frame rate, playback speed, camera, exaggeration, stills.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <tl/expected.hpp>
#include "sim/enum_names.h"

namespace boomsim::render {

using boomsim::to_string;

enum class CameraKind { side, three_quarter, follow };

// How edges are smoothed. FXAA is one full-screen pass; MSAA renders N samples per pixel.
enum class Antialias { none, fxaa, msaa2, msaa4 };

struct VideoSpec {
  int width = 1280;  // even
  int height = 720;  // even
  int fps = 30;
  double speed = 1.0;  // simulated seconds per second of video
  // "auto": the clock slows where the state changes fast and runs fast where nothing happens;
  // the video lasts as long as the run (as at speed 1), the frame times are in the manifest.
  bool auto_speed = false;
  std::optional<double> exaggeration;  // deflection scale; none: auto
  // Below this peak deflection "auto" draws the booms straight: what the solver resolves, no
  // finer. Not a job key: the job parser sets max(1 µm, 100 · simulation.atol).
  double deflection_floor = 1e-6;  // [m]
  CameraKind camera = CameraKind::side;
  double fov = 40.0;               // vertical field of view [degrees]
  std::optional<double> distance;  // camera to target [m]; none: fit the scene
  bool insets = true;              // live plots of e_θ2 and q11
  double basket_opacity = 0.75;    // below 1 the paths behind the basket show through it
  Antialias antialias = Antialias::fxaa;
  std::vector<double> stills = {0.0, 0.1, 0.5, 20.0};  // simulated times written as PNG
  int queue_frames = 6;                                // frames rendered ahead of the encoder

  bool operator==(const VideoSpec&) const = default;
};

// The largest deflection of the run is drawn as this fraction of its boom's length.
inline constexpr double kAutoDeflectionFraction = 0.04;
// "auto" never magnifies more than this (a deflection of 3.4 µm on the paper's boom 2 is drawn
// at 4 % of its length at 1e5; smaller ones above the floor are drawn smaller).
inline constexpr double kMaxAutoExaggeration = 1e5;

// Number of frames of a video of `duration` simulated seconds: duration · fps / speed, rounded.
long video_frame_count(const VideoSpec& spec, double duration);

struct VideoResult {
  long frames = 0;
  double seconds = 0;         // the whole stage
  double render_seconds = 0;  // the render thread's busy time
  double encode_seconds = 0;  // time spent in the encoder's write calls
  double exaggeration = 1;
  std::string gl_version, gl_renderer, encoder;
  std::string assets;               // the folder the meshes were loaded from
  std::vector<std::string> stills;  // file names given to the sink
  std::vector<double> frame_times;  // the simulated time of each frame
  double slowest = 1, fastest = 1;  // the speed factors' range (simulated s per video s)
};

using VideoFileSink = std::function<tl::expected<void, std::string>(
    const std::string& file_name, std::span<const std::uint8_t> bytes)>;
using VideoProgress = std::function<void(double fraction)>;

// The file a still at simulated time t is written to: "still_0.100.png" for t = 0.1.
std::string still_file_name(double t);

}  // namespace boomsim::render

namespace boomsim {

template <>
struct EnumNames<render::CameraKind> {
  static constexpr std::array<std::pair<render::CameraKind, const char*>, 3> names = {{
      {render::CameraKind::side, "side"},
      {render::CameraKind::three_quarter, "three-quarter"},
      {render::CameraKind::follow, "follow"},
  }};
};

template <>
struct EnumNames<render::Antialias> {
  static constexpr std::array<std::pair<render::Antialias, const char*>, 4> names = {{
      {render::Antialias::fxaa, "fxaa"},
      {render::Antialias::msaa2, "msaa2"},
      {render::Antialias::msaa4, "msaa4"},
      {render::Antialias::none, "none"},
  }};
};

}  // namespace boomsim
