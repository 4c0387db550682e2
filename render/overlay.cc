// Overlay: text panel and inset plots, drawn with OpenCV's anti-aliased primitives.
#include "render/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "render/scene.h"

namespace boomsim::render {
namespace {

const cv::Scalar kText(40, 36, 33), kMuted(110, 104, 98);
const cv::Scalar kActual(89, 26, 217), kReference(242, 128, 51);  // BGR of the path colours
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

std::string format(const char* pattern, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

// A translucent rounded-off panel: the frame behind shows through at 15 %.
void panel(cv::Mat& image, cv::Rect r) {
  r &= cv::Rect(0, 0, image.cols, image.rows);
  if (r.empty()) return;
  cv::Mat roi = image(r);
  cv::Mat white(roi.size(), roi.type(), cv::Scalar(252, 251, 250));
  cv::addWeighted(roi, 0.15, white, 0.85, 0, roi);
  cv::rectangle(image, r, cv::Scalar(205, 200, 196), 1, cv::LINE_AA);
}

// True when `picture` is what `behind` holds; otherwise `behind` becomes it.
bool same_picture(const cv::Mat& picture, cv::Mat& behind) {
  if (behind.size() == picture.size() && cv::norm(behind, picture, cv::NORM_INF) == 0) return true;
  picture.copyTo(behind);
  return false;
}

}  // namespace

std::pair<std::string, std::string> axis_labels(double lo, double hi) {
  const double m = std::max(std::abs(lo), std::abs(hi));
  if (m > 0 && (m < 1e-2 || m >= 1e4)) return {format("%.2e", hi), format("%.2e", lo)};
  const int decimals =
      m > 0 ? std::clamp(2 - static_cast<int>(std::floor(std::log10(m))), 0, 4) : 1;
  char a[64], b[64];
  std::snprintf(a, sizeof a, "%.*f", decimals, hi);
  std::snprintf(b, sizeof b, "%.*f", decimals, lo);
  return {a, b};
}

Overlay::Overlay(const sim::Trajectory& trajectory, const VideoSpec& spec, std::string title,
                 double exaggeration)
    : spec_(spec),
      title_(std::move(title)),
      exaggeration_(exaggeration),
      scale_(spec.height / 720.0),
      trajectory_(&trajectory) {
  for (const sim::Sample& x : trajectory.samples) {
    peak_wind_ = std::max(peak_wind_, x.wind_force.norm());
    environment_ = environment_ || x.load != trajectory.samples.front().load;
  }
  environment_ = environment_ || peak_wind_ > 0;
  if (!spec.insets) return;
  std::vector<double> t, e, q;
  for (const sim::Sample& s : trajectory.samples) {
    t.push_back(s.t);
    e.push_back(s.x1[sim::kTheta2] - s.r[sim::kTheta2]);
    q.push_back(1e3 * s.x1[sim::kQ11]);
  }
  const int w = static_cast<int>(330 * scale_), h = static_cast<int>(120 * scale_);
  const int margin = static_cast<int>(16 * scale_);
  const int x = spec.width - w - margin;
  insets_.push_back(
      make_inset(t, e, "theta2 error e_th2 [rad]", {x, spec.height - 2 * (h + margin), w, h}));
  insets_.push_back(make_inset(t, q, "boom 1 mode q11 [mm]", {x, spec.height - h - margin, w, h}));
}

Overlay::Inset Overlay::make_inset(const std::vector<double>& t, const std::vector<double>& y,
                                   const std::string& label, cv::Rect where) const {
  Inset inset;
  inset.where = where;
  const int pad = static_cast<int>(8 * scale_);
  const int label_h = static_cast<int>(22 * scale_);
  inset.t0 = t.empty() ? 0 : t.front();
  inset.t1 = t.empty() ? 1 : std::max(t.back(), inset.t0 + 1e-9);
  double lo = 0, hi = 0;
  for (double v : y) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (hi - lo < 1e-300) hi = lo + 1;
  const double pad_y = 0.08 * (hi - lo);
  lo -= pad_y;
  hi += pad_y;
  // One number format for both limits of the axis: both in e-notation, or both with the same
  // decimals (never 3.19e-05 beside -0.000431).
  const auto [hi_text, lo_text] = axis_labels(lo, hi);
  const double text = 0.38 * scale_;
  int baseline = 0;
  const int widest = std::max(cv::getTextSize(hi_text, kFont, text, 1, &baseline).width,
                              cv::getTextSize(lo_text, kFont, text, 1, &baseline).width);
  // The plot starts right of its labels: the cursor line never crosses them.
  const int left = pad / 2 + widest + pad / 2;
  inset.area = cv::Rect(left, label_h + pad / 2, where.width - left - pad,
                        where.height - label_h - pad - static_cast<int>(14 * scale_));
  for (cv::Mat* m : {&inset.faint, &inset.bold}) {
    *m = cv::Mat(where.size(), CV_8UC3, cv::Scalar(252, 251, 250));
    const cv::Rect a = inset.area;
    cv::rectangle(*m, a, cv::Scalar(225, 222, 219), 1);
    const int zero = a.y + static_cast<int>((hi - 0) / (hi - lo) * a.height);
    cv::line(*m, {a.x, zero}, {a.x + a.width, zero}, cv::Scalar(200, 196, 192), 1, cv::LINE_AA);
    cv::putText(*m, label, {pad, label_h - pad / 2}, kFont, 0.45 * scale_, kText, 1, cv::LINE_AA);
    cv::putText(*m, hi_text, {pad / 2, a.y + static_cast<int>(10 * scale_)}, kFont, text, kMuted, 1,
                cv::LINE_AA);
    cv::putText(*m, lo_text, {pad / 2, a.y + a.height}, kFont, text, kMuted, 1, cv::LINE_AA);
    cv::putText(*m, format("%g s", inset.t1),
                {a.x + a.width - static_cast<int>(40 * scale_),
                 a.y + a.height + static_cast<int>(13 * scale_)},
                kFont, text, kMuted, 1, cv::LINE_AA);
    std::vector<cv::Point> points;
    const int columns = std::max(a.width, 2);
    // One point per pixel column (min and max of the samples there), so spikes survive.
    std::vector<double> cmin(columns, INFINITY), cmax(columns, -INFINITY);
    for (std::size_t i = 0; i < t.size(); ++i) {
      const int c =
          std::clamp(static_cast<int>((t[i] - inset.t0) / (inset.t1 - inset.t0) * (columns - 1)), 0,
                     columns - 1);
      cmin[c] = std::min(cmin[c], y[i]);
      cmax[c] = std::max(cmax[c], y[i]);
    }
    for (int c = 0; c < columns; ++c) {
      if (!std::isfinite(cmin[c])) continue;
      for (double v : {cmin[c], cmax[c]}) {
        const int py = a.y + static_cast<int>((hi - v) / (hi - lo) * a.height);
        points.emplace_back(a.x + c, py);
      }
    }
    const bool bold = m == &inset.bold;
    cv::polylines(*m, points, false, bold ? kActual : cv::Scalar(205, 190, 215),
                  bold ? std::max(1, static_cast<int>(std::lround(2 * scale_))) : 1, cv::LINE_AA);
  }
  return inset;
}

template <class Paint>
void Overlay::draw_layer(cv::Mat& bgr, Layer& l, Paint paint) {
  const cv::Rect frame(0, 0, bgr.cols, bgr.rows);
  const cv::Rect r = l.where & frame;
  if (r.empty()) return;
  // Anti-aliased borders reach a pixel beyond the layer's rectangle.
  cv::Mat roi = bgr(cv::Rect(r.x - 2, r.y - 2, r.width + 4, r.height + 4) & frame);
  if (same_picture(roi, l.behind)) {
    l.drawn.copyTo(roi);
    return;
  }
  paint(bgr, r);
  roi.copyTo(l.drawn);
}

void Overlay::draw(cv::Mat& bgr, const FrameState& f) {
  const double s = scale_;
  const int margin = static_cast<int>(16 * s), line = static_cast<int>(27 * s);
  const int width = static_cast<int>(420 * s);
  const int x = margin + static_cast<int>(12 * s);
  // Text panel, top left: the title stays, the lines below change every frame.
  text_panel_.where = {margin, margin, width, static_cast<int>((environment_ ? 6.6 : 5.6) * line)};
  int y = margin + line;
  draw_layer(bgr, text_panel_, [&](cv::Mat& image, cv::Rect r) {
    panel(image, r);
    cv::putText(image, "boomsim  " + title_, {x, y}, kFont, 0.68 * s, kText,
                std::max(1, static_cast<int>(std::lround(1.6 * s))), cv::LINE_AA);
  });
  y += line;
  std::string clock = format("t = %7.3f s", f.t);
  if (f.speed > 0) {
    clock += format("   (%.3gx real time, auto)", f.speed);
  } else if (spec_.speed != 1) {
    clock += format("   (%gx real time)", spec_.speed);
  }
  const double platform_error = (f.platform - f.platform_ref).norm();
  const std::string lines[] = {
      clock,
      format("theta2 error     %+.3e rad", f.x1[sim::kTheta2] - f.r[sim::kTheta2]),
      format("platform error   %.3f mm", 1e3 * platform_error),
      exaggeration_ == 0
          ? format("deflection below %.3g um: drawn straight", 1e6 * spec_.deflection_floor)
          : format("deflection drawn x %.4g", exaggeration_),
  };
  for (const std::string& text : lines) {
    cv::putText(bgr, text, {x, y}, kFont, 0.55 * s, kText, 1, cv::LINE_AA);
    y += line;
  }
  if (environment_) {
    // The wind's force on the basket as an arrow (its length the force over the run's peak), and
    // the load, with the step that set it for two seconds after it.
    const auto& samples = trajectory_->samples;
    const sim::Sample& now = samples[std::min(f.sample, samples.size() - 1)];
    std::string text = format("wind %4.0f N", now.wind_force.norm());
    const int arrow_x = x + static_cast<int>(128 * s), arrow_y = y - static_cast<int>(6 * s);
    text += "            ";
    const sim::Sample* step = nullptr;
    for (std::size_t k = 1; k <= f.sample && k < samples.size(); ++k) {
      if (samples[k].load != samples[k - 1].load) step = &samples[k];
    }
    if (step && f.t - step->t < 2.0) {
      const double before = samples[&*step - &samples[0] - 1].load;
      text += format("load %.0f", before) + format(" -> %.0f kg", now.load);
    } else {
      text += format("load %.0f kg", now.load);
    }
    cv::putText(bgr, text, {x, y}, kFont, 0.55 * s, kText, 1, cv::LINE_AA);
    if (peak_wind_ > 0 && now.wind_force.norm() > 0) {
      const double reach = 40 * s * now.wind_force.norm() / peak_wind_;
      const Eigen::Vector2d d = now.wind_force.normalized();
      const cv::Point from(arrow_x + static_cast<int>(20 * s), arrow_y);
      const cv::Point to(from.x + static_cast<int>(reach * d.x()),
                         from.y - static_cast<int>(reach * d.y()));
      cv::arrowedLine(bgr, from, to, cv::Scalar(187, 119, 0), std::max(2, static_cast<int>(3 * s)),
                      cv::LINE_AA, 0, 0.35);
    }
  }
  // Path legend, bottom left.
  const int ly = spec_.height - margin - static_cast<int>(2.2 * line);
  legend_.where = {margin, ly, static_cast<int>(250 * s), static_cast<int>(2.2 * line)};
  draw_layer(bgr, legend_, [&](cv::Mat& image, cv::Rect r) {
    panel(image, r);
    const std::pair<cv::Scalar, const char*> legend[] = {{kActual, "platform path"},
                                                         {kReference, "reference path"}};
    int row = ly + static_cast<int>(0.8 * line);
    for (const auto& [color, text] : legend) {
      const int thickness = std::max(2, static_cast<int>(4 * s));
      cv::line(image, {x, row - static_cast<int>(5 * s)},
               {x + static_cast<int>(34 * s), row - static_cast<int>(5 * s)}, color, thickness,
               cv::LINE_AA);
      cv::putText(image, text, {x + static_cast<int>(46 * s), row}, kFont, 0.5 * s, kText, 1,
                  cv::LINE_AA);
      row += static_cast<int>(0.9 * line);
    }
  });
  for (Inset& inset : insets_) {
    const cv::Rect r = inset.where & cv::Rect(0, 0, bgr.cols, bgr.rows);
    if (r != inset.where) continue;
    const double u = std::clamp((f.t - inset.t0) / (inset.t1 - inset.t0), 0.0, 1.0);
    const int cursor = inset.area.x + static_cast<int>(u * (inset.area.width - 1));
    cv::Mat roi = bgr(r);
    // The curve is bold up to the cursor and faint after it, blended over the picture.
    if (!same_picture(roi, inset.behind)) {
      cv::addWeighted(roi, 0.12, inset.faint, 0.88, 0, inset.faint_over);
      cv::addWeighted(roi, 0.12, inset.bold, 0.88, 0, inset.bold_over);
    }
    inset.faint_over.copyTo(roi);
    inset.bold_over.colRange(0, cursor + 1).copyTo(roi.colRange(0, cursor + 1));
    cv::line(roi, {cursor, inset.area.y}, {cursor, inset.area.y + inset.area.height},
             cv::Scalar(90, 84, 80), 1, cv::LINE_AA);
    cv::rectangle(bgr, r, cv::Scalar(205, 200, 196), 1, cv::LINE_AA);
  }
}

}  // namespace boomsim::render
