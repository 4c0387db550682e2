// OpenCV encodes, linked in (render/png.h); a pHYs chunk (pixels per metre) is spliced in after
// IHDR so that a paper's typesetting reads the intended size.
#include "render/png.h"

#include <cmath>
#include <cstring>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace boomsim::render {
namespace {

std::uint32_t crc32(const std::uint8_t* data, std::size_t n) {
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= data[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

std::uint32_t get32(const std::uint8_t* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
         p[3];
}

constexpr std::size_t kSignature = 8, kIhdrEnd = 8 + 4 + 4 + 13 + 4;

}  // namespace

tl::expected<std::vector<std::uint8_t>, std::string> encode_png(const std::uint8_t* rgb, int width,
                                                                int height, int dpi,
                                                                int compression) {
  const cv::Mat view(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb));
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  // Given a level, OpenCV lets libpng choose each row's filter by trying all five; given none,
  // it filters every row with Sub alone and compresses at zlib's level 1. So level 1 is asked
  // for as no level: the six paper PNGs encode 2.4 times faster than libpng's own choice at the
  // same level (figures_bench and a side-by-side encoding of them, 2026-12-18), for 672 kB
  // instead of 536 kB (399 kB at level 6).
  const std::vector<int> params =
      compression == 1
          ? std::vector<int>{cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_DEFAULT}
          : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, compression};
  std::vector<std::uint8_t> encoded;
  if (!cv::imencode(".png", bgr, encoded, params) || encoded.size() < kIhdrEnd ||
      std::memcmp(encoded.data() + 12, "IHDR", 4) != 0) {
    return tl::unexpected(std::string("OpenCV could not encode the PNG"));
  }
  const auto ppm = static_cast<std::uint32_t>(std::lround(dpi / 0.0254));
  std::vector<std::uint8_t> chunk;
  put32(chunk, 9);
  const std::size_t type_at = chunk.size();
  for (char c : {'p', 'H', 'Y', 's'}) chunk.push_back(static_cast<std::uint8_t>(c));
  put32(chunk, ppm);
  put32(chunk, ppm);
  chunk.push_back(1);  // unit: metre
  put32(chunk, crc32(chunk.data() + type_at, chunk.size() - type_at));
  encoded.insert(encoded.begin() + kIhdrEnd, chunk.begin(), chunk.end());
  return encoded;
}

// Linked in: the encoder is here already.
tl::expected<void, std::string> prepare_png_encoder() {
  return {};
}

int png_dpi(const std::vector<std::uint8_t>& png) {
  std::size_t at = kSignature;
  while (at + 12 <= png.size()) {
    const std::uint32_t length = get32(png.data() + at);
    if (std::memcmp(png.data() + at + 4, "pHYs", 4) == 0 && length == 9 && at + 17 <= png.size()) {
      return static_cast<int>(std::lround(get32(png.data() + at + 8) * 0.0254));
    }
    at += 12 + length;
  }
  return 0;
}

}  // namespace boomsim::render
