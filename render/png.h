// PNG encoding through OpenCV, with the physical resolution (pHYs chunk) that OpenCV omits.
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

// The dpi recorded in a PNG's pHYs chunk, or 0 where there is none.
int png_dpi(const std::vector<std::uint8_t>& png);

}  // namespace boomsim::render
