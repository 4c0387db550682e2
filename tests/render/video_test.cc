// Tests render/video.cc and render/mp4.cc with the real encoder: the MP4 is H.264 yuv420p with
// the index at the front, holds fps x duration / speed frames of the requested size, decodes, and
// moves where the booms are; stills are the frames at their times; bad frames are refused.
#include "render/video.h"

#include <map>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "render/meshes.h"
#include "render/mp4.h"
#include "render/overlay.h"
#include "render/scene.h"
#include "sim/simulate.h"
#include "tests/temp_folder.h"

namespace boomsim::render {
namespace {

struct Made {
  tl::expected<VideoResult, std::string> result;
  std::map<std::string, std::vector<std::uint8_t>> stills;
};

Made make(const sim::Trajectory& t, const VideoSpec& spec, const std::filesystem::path& mp4) {
  Made m;
  auto sink = [&](const std::string& name,
                  std::span<const std::uint8_t> bytes) -> tl::expected<void, std::string> {
    m.stills[name].assign(bytes.begin(), bytes.end());
    return {};
  };
  m.result = write_video(t, spec, "test", mp4, sink);
  return m;
}

const sim::Trajectory& transient() {  // the paper job's first second: the big swing
  static const sim::Trajectory t = [] {
    sim::Scenario s;
    s.solver.duration = 1.0;
    return *sim::simulate(s);
  }();
  return t;
}

TEST(Video, IsFastStartH264Yuv420pWithTheFramesAsked) {
  testing::TempFolder folder;
  for (const auto& [fps, speed] : {std::pair{30, 1.0}, {24, 0.5}}) {
    VideoSpec spec;
    spec.width = 320;
    spec.height = 240;
    spec.fps = fps;
    spec.speed = speed;
    spec.stills = {0.0, 0.5};
    // Appended, not "v" + std::string: g++ 12 warns (-Wrestrict) on that inlined operator+.
    const auto mp4 = folder.path / std::string("v").append(std::to_string(fps)).append(".mp4");
    const Made m = make(transient(), spec, mp4);
    ASSERT_TRUE(m.result) << m.result.error();
    const long expected = std::lround(1.0 * fps / speed);
    EXPECT_EQ(m.result->frames, expected);
    auto info = probe_mp4(mp4);
    ASSERT_TRUE(info) << info.error();
    EXPECT_EQ(info->codec, "h264");
    EXPECT_EQ(info->pixel_format, "yuv420p");
    EXPECT_EQ(info->profile, "High");
    EXPECT_EQ(info->width, 320);
    EXPECT_EQ(info->height, 240);
    EXPECT_NEAR(info->fps, fps, 1e-6);
    EXPECT_NEAR(info->duration, 1.0 / speed, 1.5 / fps);
    EXPECT_TRUE(info->index_at_front) << "moov must come before mdat";
    // Decoded independently by OpenCV: frame count (±1) and size.
    cv::VideoCapture capture(mp4.string(), cv::CAP_FFMPEG);
    ASSERT_TRUE(capture.isOpened());
    long decoded = 0;
    cv::Mat frame;
    while (capture.read(frame)) {
      ASSERT_EQ(frame.size(), cv::Size(320, 240));
      ++decoded;
    }
    EXPECT_NEAR(decoded, expected, 1);
    // No temp file is left beside the video.
    for (const auto& entry : std::filesystem::directory_iterator(folder.path)) {
      EXPECT_EQ(entry.path().extension(), ".mp4") << entry.path();
      EXPECT_EQ(entry.path().filename().string().find(".encoding"), std::string::npos);
    }
    ASSERT_EQ(m.stills.size(), 2u);
    EXPECT_TRUE(m.stills.count("still_0.000.png"));
    EXPECT_TRUE(m.stills.count("still_0.500.png"));
  }
}

TEST(Video, FramesMoveWhereTheBoomsAre) {
  testing::TempFolder folder;
  VideoSpec spec;
  spec.width = 320;
  spec.height = 240;
  spec.stills.clear();
  spec.insets = false;
  const Made m = make(transient(), spec, folder.path / "v.mp4");
  ASSERT_TRUE(m.result) << m.result.error();
  cv::VideoCapture capture((folder.path / "v.mp4").string(), cv::CAP_FFMPEG);
  std::vector<cv::Mat> frames;
  cv::Mat f;
  while (capture.read(f)) frames.push_back(f.clone());
  ASSERT_GE(frames.size(), 29u);
  // Boom 2 swings down from θ2 = 0.52 rad in the transient: the first and the last frames differ
  // a lot, and the truck (bottom left) does not change.
  cv::Mat diff;
  cv::absdiff(frames.front(), frames.back(), diff);
  cv::Mat gray;
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(gray > 40), 500) << "the booms did not move";
  const cv::Rect truck(40, 190, 80, 40);
  EXPECT_LT(cv::mean(gray(truck))[0], 3.0) << "the static scene changed";
}

TEST(Video, StillsAreTheFramesAtTheirTimes) {
  testing::TempFolder folder;
  VideoSpec spec;
  spec.width = 320;
  spec.height = 240;
  spec.stills = {0.25};
  const Made m = make(transient(), spec, folder.path / "v.mp4");
  ASSERT_TRUE(m.result) << m.result.error();
  const auto& png = m.stills.at("still_0.250.png");
  const cv::Mat still = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_EQ(still.size(), cv::Size(320, 240));
  auto scene = SceneRenderer::create(transient(), spec, "test", asset_folder().string());
  ASSERT_TRUE(scene) << scene.error();
  cv::Mat again;
  (*scene)->render(0.25, again);
  EXPECT_EQ(cv::norm(still, again, cv::NORM_INF), 0);
}

// speed = "auto": the video lasts as long as the run; the clock slows down in the paper job's
// transient (its first 0.3 s) and runs fast where nothing happens; frame times are monotone and
// each frame's speed factor matches the spacing of the frame times around it.
TEST(Video, AutoSpeedSlowsTheTransientAndRecordsItsFrameTimes) {
  sim::Scenario s;
  s.solver.duration = 5;
  const sim::Trajectory t = *sim::simulate(s);
  VideoSpec spec;
  spec.fps = 30;
  spec.auto_speed = true;
  const long frames = video_frame_count(spec, 5);
  EXPECT_EQ(frames, 150);  // as at speed 1
  const FrameTimes ft = frame_times(t, spec, frames);
  ASSERT_EQ(ft.t.size(), 150u);
  EXPECT_EQ(ft.t.front(), 0.0);
  EXPECT_LE(ft.t.back(), 5.0);
  EXPECT_GT(ft.t.back(), 4.8);
  int in_transient = 0;
  for (std::size_t k = 0; k + 1 < ft.t.size(); ++k) {
    ASSERT_LT(ft.t[k], ft.t[k + 1]) << k;
    in_transient += ft.t[k] < 0.3;
    // The factor is dt/dv: the next frame comes speed / fps later (within 25 %, the factor
    // changes from one sample interval to the next).
    const double spacing = (ft.t[k + 1] - ft.t[k]) * spec.fps;
    EXPECT_NEAR(spacing / ft.speed[k], 1.0, 0.25) << "frame " << k;
  }
  EXPECT_GE(in_transient, 4 * 9) << "at speed 1 the transient has 9 frames";
  EXPECT_LT(ft.slowest, 0.25);
  EXPECT_GT(ft.fastest, 1.0);
  EXPECT_LE(ft.fastest / ft.slowest, 1 / kQuietActivity + 1e-9);
  // A fixed speed is the plain clock.
  spec.auto_speed = false;
  spec.speed = 0.5;
  const FrameTimes fixed = frame_times(t, spec, video_frame_count(spec, 5));
  ASSERT_EQ(fixed.t.size(), 300u);
  EXPECT_DOUBLE_EQ(fixed.t[7], 7 * 0.5 / 30);
  // The video records the times it drew.
  testing::TempFolder folder;
  VideoSpec small;
  small.width = 96;
  small.height = 64;
  small.fps = 10;
  small.auto_speed = true;
  small.stills.clear();
  small.insets = false;
  const Made m = make(transient(), small, folder.path / "auto.mp4");
  ASSERT_TRUE(m.result) << m.result.error();
  EXPECT_EQ(m.result->frame_times, frame_times(transient(), small, m.result->frames).t);
  EXPECT_LT(m.result->slowest, 1.0);
}

// The inset's two limits share one number format (the video showed 3.19e-05 beside -0.000431).
TEST(Overlay, InsetLimitsShareOneNumberFormat) {
  const auto [hi, lo] = axis_labels(-0.000431, 3.19e-05);
  EXPECT_EQ(hi, "3.19e-05");
  EXPECT_EQ(lo, "-4.31e-04");
  const auto [hi2, lo2] = axis_labels(-0.04, 0.52);
  EXPECT_EQ(hi2, "0.520");
  EXPECT_EQ(lo2, "-0.040");
  const auto [hi3, lo3] = axis_labels(-3, 250);
  EXPECT_EQ(hi3, "250");
  EXPECT_EQ(lo3, "-3");
  const auto [hi4, lo4] = axis_labels(0, 2e5);
  EXPECT_EQ(hi4, "2.00e+05");
  EXPECT_EQ(lo4, "0.00e+00");
}

TEST(H264Writer, RefusesOddSizesAndFramesThatDoNotMatch) {
  testing::TempFolder folder;
  EXPECT_FALSE(H264Writer::open(folder.path / "odd.mp4", 321, 240, 30));
  auto w = H264Writer::open(folder.path / "v.mp4", 320, 240, 30);
  ASSERT_TRUE(w) << w.error();
  EXPECT_TRUE((*w)->write(cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(90))));
  auto wrong_size = (*w)->write(cv::Mat(240, 322, CV_8UC3));
  ASSERT_FALSE(wrong_size);
  EXPECT_NE(wrong_size.error().find("322x240"), std::string::npos) << wrong_size.error();
  EXPECT_FALSE((*w)->write(cv::Mat(240, 320, CV_8UC4)));
  EXPECT_FALSE((*w)->write(cv::Mat(240, 320, CV_16UC3)));
}

TEST(Video, AFailingSinkOrMissingAssetsFailTheStageAndLeaveNoFile) {
  testing::TempFolder folder;
  VideoSpec spec;
  spec.width = 160;
  spec.height = 120;
  spec.stills = {0.0};
  auto failing = [](const std::string&,
                    std::span<const std::uint8_t>) -> tl::expected<void, std::string> {
    return tl::unexpected(std::string("disk full"));
  };
  auto r = write_video(transient(), spec, "test", folder.path / "v.mp4", failing);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(), "disk full");
  setenv("BOOMSIM_ASSETS", "/nonexistent", 1);
  auto none = [](const std::string&,
                 std::span<const std::uint8_t>) -> tl::expected<void, std::string> { return {}; };
  auto missing = write_video(transient(), spec, "test", folder.path / "w.mp4", none);
  unsetenv("BOOMSIM_ASSETS");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("/nonexistent/meshes/truck.obj is missing"), std::string::npos)
      << missing.error();
  EXPECT_FALSE(std::filesystem::exists(folder.path / "w.mp4"));
  for (const auto& entry : std::filesystem::directory_iterator(folder.path)) {
    EXPECT_EQ(entry.path().filename().string().find(".encoding"), std::string::npos);
  }
}

// An exception on the encoder's side (here the progress callback's) is the video's error: the
// render thread is stopped and joined, nothing calls std::terminate, no temp file is left.
TEST(Video, AnExceptionDuringTheVideoIsAFailedVideoWithItsMessage) {
  testing::TempFolder folder;
  VideoSpec spec;
  spec.width = 160;
  spec.height = 120;
  spec.stills = {};
  const auto mp4 = folder.path / "v.mp4";
  auto result = write_video(
      transient(), spec, "test", mp4,
      [](const std::string&, std::span<const std::uint8_t>) -> tl::expected<void, std::string> {
        return {};
      },
      [](double) { throw std::runtime_error("the progress reader went away"); });
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().find("the progress reader went away"), std::string::npos)
      << result.error();
  EXPECT_TRUE(std::filesystem::is_empty(folder.path));
}

}  // namespace
}  // namespace boomsim::render
