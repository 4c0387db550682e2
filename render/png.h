// PNG encoding through OpenCV, with the physical resolution (pHYs chunk) that OpenCV omits.
// Two builds of this one interface: boomsim_png (png.cc) encodes in the process that links it
// (tests, benchmarks, the video module); the figures' module, boomsim-render.so, forwards to
// boomsim-png.so beside it (render/module.cc), so that OpenCV's image codecs and their closure
// (90 shared objects, 65-130 ms to load) load only for PNGs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <tl/expected.hpp>

namespace boomsim::render {

// rgb: width*height*3 bytes, row 0 at the top; `compression` is zlib's level, 0 to 9.
tl::expected<std::vector<std::uint8_t>, std::string> encode_png(const std::uint8_t* rgb, int width,
                                                                int height, int dpi,
                                                                int compression = 1);

// Readies encode_png for the figures to come: where the encoder is a module, loads it (once;
// later calls return the first answer), its error where it cannot be loaded; linked in, there
// is nothing to do.
tl::expected<void, std::string> prepare_png_encoder();

// The dpi recorded in a PNG's pHYs chunk, or 0 where there is none.
int png_dpi(const std::vector<std::uint8_t>& png);

}  // namespace boomsim::render
