// Tests render/png.cc: OpenCV decodes what we encode, pixel for pixel, and the dpi is recorded.
#include "render/png.h"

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

TEST(Png, APngWithoutPhysIsZeroDpi) {
  const cv::Mat img(4, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  std::vector<std::uint8_t> bytes;
  ASSERT_TRUE(cv::imencode(".png", img, bytes));
  EXPECT_EQ(png_dpi(bytes), 0);
}

}  // namespace
}  // namespace boomsim::render
