// MP4 files through FFmpeg's libavformat (OpenCV's own back end): moving the index to the front
// without re-encoding, and reading back what a file holds.
#pragma once

#include <filesystem>
#include <string>

#include <tl/expected.hpp>

namespace boomsim::render {

// Copies every stream of `in` into a new MP4 `out` with the index (moov) before the media data
// (mdat), so browsers start playing before the whole file has arrived. No re-encoding.
tl::expected<void, std::string> remux_faststart(const std::filesystem::path& in,
                                                const std::filesystem::path& out);

struct Mp4Info {
  std::string codec;         // "h264"
  std::string profile;       // "High"
  std::string pixel_format;  // "yuv420p"
  int width = 0, height = 0;
  long frames = 0;              // as the container counts them
  double fps = 0;               // average frame rate
  double duration = 0;          // [s]
  bool index_at_front = false;  // moov before mdat, read from the top-level boxes
};
tl::expected<Mp4Info, std::string> probe_mp4(const std::filesystem::path& file);

// The encoder as the manifest names it, e.g. "libx264 via libavcodec 59.37.100".
std::string h264_encoder_description();

}  // namespace boomsim::render
