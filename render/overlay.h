// The 2D layer drawn over each video frame (OpenCV): title, time, tracking errors, the
// exaggeration factor in use, a legend of the paths, and optional live inset plots of e_θ2 and
// q11 whose cursor follows the frame clock. What does not change from frame to frame (panels,
// title, legend, inset curves blended over the picture behind) is kept and drawn again only when
// the picture behind it changes.
#pragma once

#include <string>
#include <utility>

#include <opencv2/core.hpp>

#include "render/video_spec.h"
#include "sim/trajectory.h"

namespace boomsim::render {

struct FrameState;

// An inset axis's two limit labels (upper, lower) in one number format: both in e-notation
// (2.13e-05, -4.31e-04) where the larger is below 1e-2 or from 1e4, else both with the same
// decimals (0.52, -0.04).
std::pair<std::string, std::string> axis_labels(double lo, double hi);

class Overlay {
 public:
  Overlay(const sim::Trajectory& trajectory, const VideoSpec& spec, std::string title,
          double exaggeration);
  void draw(cv::Mat& bgr, const FrameState& state);

 private:
  // A part of the overlay drawn over the picture: `behind` is the picture it was last drawn over
  // and `drawn` the result; `where` is clipped to the frame.
  struct Layer {
    cv::Rect where;
    cv::Mat behind, drawn;
  };
  // Draws layer l onto bgr with `paint` (given the region), or, where the picture behind is the
  // one it was last drawn over, copies the last result.
  template <class Paint>
  void draw_layer(cv::Mat& bgr, Layer& l, Paint paint);

  struct Inset {
    cv::Rect where;
    cv::Mat faint, bold;                    // the whole run's curve, before and after the cursor
    double t0, t1;                          // time axis of the plot area
    cv::Rect area;                          // plot area inside the inset
    cv::Mat behind, faint_over, bold_over;  // the curves blended over the picture behind
  };
  Inset make_inset(const std::vector<double>& t, const std::vector<double>& y,
                   const std::string& label, cv::Rect where) const;

  VideoSpec spec_;
  std::string title_;
  double exaggeration_;
  double scale_;  // text and line size relative to 720 p
  // The environment line (wind on the basket, the load and its last step), where the run has one.
  const sim::Trajectory* trajectory_;
  bool environment_ = false;
  double peak_wind_ = 0;  // [N]
  std::vector<Inset> insets_;
  Layer text_panel_, legend_;
};

}  // namespace boomsim::render
