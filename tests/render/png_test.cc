// Tests render/png.cc: OpenCV decodes what we encode, pixel for pixel at every compression
// level, and the dpi is recorded.
#include "render/png.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace boomsim::render {
namespace {

TEST(Png, RoundTripsPixelsAndRecordsTheDpi) {
  const int w = 37, h = 21;
  std::vector<std::uint8_t> rgb(w * h * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(i * 7 % 251);
  auto png = encode_png(rgb.data(), w, h, 300);
  ASSERT_TRUE(png) << png.error();
  EXPECT_EQ(png_dpi(*png), 300);
  const cv::Mat img = cv::imdecode(*png, cv::IMREAD_COLOR);
  ASSERT_EQ(img.cols, w);
  ASSERT_EQ(img.rows, h);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      const std::uint8_t* q = &rgb[(r * w + c) * 3];
      ASSERT_EQ(p[2], q[0]);  // OpenCV is BGR
      ASSERT_EQ(p[1], q[1]);
      ASSERT_EQ(p[0], q[2]);
    }
  }
}

// [figures] png_compression: every level gives the same pixels; a plot-like image (white, with
// a few lines) shrinks as the level rises, and level 0 stores it whole.
TEST(Png, EveryCompressionLevelGivesTheSamePixelsAndHigherLevelsFewerBytes) {
  const int w = 400, h = 250;
  std::vector<std::uint8_t> rgb(w * h * 3, 255);
  for (int c = 0; c < w; ++c) {
    const int r = static_cast<int>(125 + 100 * std::sin(c * 0.05));
    for (int k = 0; k < 3; ++k) rgb[(r * w + c) * 3 + k] = static_cast<std::uint8_t>(40 * k);
  }
  std::vector<std::size_t> sizes;
  for (int level : {0, 1, 6, 9}) {
    auto png = encode_png(rgb.data(), w, h, 200, level);
    ASSERT_TRUE(png) << png.error();
    EXPECT_EQ(png_dpi(*png), 200);
    const cv::Mat img = cv::imdecode(*png, cv::IMREAD_COLOR);
    ASSERT_EQ(img.cols, w);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c)
        ASSERT_EQ(img.at<cv::Vec3b>(r, c)[2], rgb[(r * w + c) * 3]) << "level " << level;
    sizes.push_back(png->size());
  }
  EXPECT_GT(sizes[0], static_cast<std::size_t>(w * h * 3));  // stored: every byte, and filters
  EXPECT_GT(sizes[0], sizes[1]);
  EXPECT_GE(sizes[1], sizes[2]);
  EXPECT_GE(sizes[2], sizes[3]);
}

TEST(Png, APngWithoutPhysIsZeroDpi) {
  const cv::Mat img(4, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  std::vector<std::uint8_t> bytes;
  ASSERT_TRUE(cv::imencode(".png", img, bytes));
  EXPECT_EQ(png_dpi(bytes), 0);
}

}  // namespace
}  // namespace boomsim::render
