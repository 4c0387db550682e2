// Names and counts of a video spec: light, shared by the job validator and the render module.
#include "render/video_spec.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace boomsim::render {

long video_frame_count(const VideoSpec& spec, double duration) {
  return std::max(1L, std::lround(duration * spec.fps / (spec.auto_speed ? 1.0 : spec.speed)));
}

std::string still_file_name(double t) {
  char name[64];
  std::snprintf(name, sizeof name, "still_%.3f.png", t);
  return name;
}

}  // namespace boomsim::render
