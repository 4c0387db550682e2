// Names and counts of a video spec: light, shared by the job validator and the render module.
#include "render/video_spec.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace boomsim::render {

const char* to_string(CameraKind camera) {
  switch (camera) {
    case CameraKind::side:
      return "side";
    case CameraKind::three_quarter:
      return "three-quarter";
    case CameraKind::follow:
      return "follow";
  }
  return "?";
}

const char* to_string(Antialias antialias) {
  switch (antialias) {
    case Antialias::none:
      return "none";
    case Antialias::fxaa:
      return "fxaa";
    case Antialias::msaa2:
      return "msaa2";
    case Antialias::msaa4:
      return "msaa4";
  }
  return "?";
}

long video_frame_count(const VideoSpec& spec, double duration) {
  return std::max(1L, std::lround(duration * spec.fps / spec.speed));
}

std::string still_file_name(double t) {
  char name[64];
  std::snprintf(name, sizeof name, "still_%.3f.png", t);
  return name;
}

}  // namespace boomsim::render
