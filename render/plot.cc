// MathGL drawing in one house style: white background, light grid, boxed axes, thick lines from
// a colour-blind-safe palette, dashed references, TeX labels; limits padded from the data.
#include "render/plot.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include <mgl2/mgl.h>

namespace boomsim::render {
namespace {

// The plot area as fractions of the picture: room for tick labels, axis labels and title.
constexpr double kLeft = 0.125, kRight = 0.975, kBottom = 0.135, kTop = 0.905;
constexpr double kFontPt = 14.0;
// The legend: sample line, gap before the label, padding (fractions of the plot area).
constexpr double kLegendSample = 0.055, kLegendGap = 0.012, kLegendPad = 0.015;
constexpr std::size_t kMaxPointsPerCurve = 20000;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

Range data_range(const PlotSpec& spec, bool x_axis, bool positive_only) {
  Range r;
  for (const Curve& c : spec.curves) {
    for (double v : x_axis ? c.x : c.y) {
      if (!positive_only || v > 0) r.add(v);
    }
  }
  return r;
}

// Linear limits: the data plus 4 % either side (none for an axis that starts at the data, like
// time); a flat curve gets a band around its value so that it is visible.
Range padded(Range r, bool pad) {
  if (r.empty()) return {0, 1};
  if (r.hi - r.lo <= 1e-12 * std::max(std::abs(r.lo), std::abs(r.hi))) {
    const double half = r.lo == 0 ? 1.0 : 0.1 * std::abs(r.lo);
    return {r.lo - half, r.hi + half};
  }
  if (!pad) return r;
  const double d = 0.04 * (r.hi - r.lo);
  return {r.lo - d, r.hi + d};
}

// Log limits at whole decades, at most 15 of them below the peak (an exponential decay reaches
// the rounding floor; what lies beneath is noise).
Range decades(Range r) {
  if (r.empty()) return {1e-3, 1};
  r.lo = std::max(r.lo, r.hi * 1e-15);
  Range out{std::pow(10.0, std::floor(std::log10(r.lo))),
            std::pow(10.0, std::ceil(std::log10(r.hi)))};
  if (out.hi <= out.lo) out.hi = out.lo * 10;
  return out;
}

// Keeps long curves drawable: per bucket the first, smallest and largest point, in order.
void decimate(const Curve& c, std::vector<double>& x, std::vector<double>& y) {
  const std::size_t n = std::min(c.x.size(), c.y.size());
  if (n <= kMaxPointsPerCurve) {
    x.assign(c.x.begin(), c.x.begin() + n);
    y.assign(c.y.begin(), c.y.begin() + n);
    return;
  }
  const std::size_t bucket = (3 * n + kMaxPointsPerCurve - 1) / kMaxPointsPerCurve;
  for (std::size_t start = 0; start < n; start += bucket) {
    const std::size_t end = std::min(n, start + bucket);
    std::size_t lo = start, hi = start;
    for (std::size_t i = start; i < end; ++i) {
      if (c.y[i] < c.y[lo]) lo = i;
      if (c.y[i] > c.y[hi]) hi = i;
    }
    for (std::size_t i : {start, std::min(lo, hi), std::max(lo, hi)}) {
      if (x.empty() || c.x[i] != x.back() || c.y[i] != y.back()) {
        x.push_back(c.x[i]);
        y.push_back(c.y[i]);
      }
    }
  }
  x.push_back(c.x[n - 1]);
  y.push_back(c.y[n - 1]);
}

// Runs are drawn 3 px wide; references dashed and thinner, on top, so that both stay visible.
// Engineering exponent for a linear axis whose numbers would be long (|v| ≥ 1e4 or < 1e-2):
// the data are drawn divided by 10^k and the label says so ("Q_2 [10^{6} N m]").
int axis_exponent(double lo, double hi) {
  const double m = std::max(std::abs(lo), std::abs(hi));
  if (!(m > 0) || (m >= 1e-2 && m < 1e4)) return 0;
  return 3 * static_cast<int>(std::floor(std::log10(m) / 3));
}

std::string scaled_label(const std::string& label, int exponent) {
  if (exponent == 0) return label;
  const std::string factor = "10^{" + std::to_string(exponent) + "}";
  const std::size_t open = label.rfind('[');
  if (open != std::string::npos && label.back() == ']') {
    return label.substr(0, open + 1) + factor + " " + label.substr(open + 1);
  }
  return label + " [" + factor + "]";
}

std::string pen(const Curve& c) {
  std::string pen =
      "{x" + c.color + "}" +
      (c.line ? (c.dashed ? std::string(";2") : c.style + std::string("3")) : std::string(" "));
  if (c.marker) pen += std::string("#") + c.marker;  // solid
  return pen;
}

// Glyphs a MathGL TeX label draws: a command (\\theta) is one, markup (_ ^ { }) none.
double drawn_chars(const std::string& tex) {
  double n = 0;
  for (std::size_t i = 0; i < tex.size(); ++i) {
    const char ch = tex[i];
    if (ch == '\\') {
      while (i + 1 < tex.size() && std::isalpha(static_cast<unsigned char>(tex[i + 1]))) ++i;
      n += 1;
    } else if (ch != '_' && ch != '^' && ch != '{' && ch != '}' && (ch & 0xC0) != 0x80) {
      n += 1;
    }
  }
  return n;
}

// Where a value lies across an axis drawn from lo to hi (0 to 1 inside), on a log axis by decades.
double fraction(double v, double lo, double hi, bool log) {
  return log ? std::log(v / lo) / std::log(hi / lo) : (v - lo) / (hi - lo);
}

// How many points of the drawn curves fall in the box [l, r] x [b, t] of the plot area's
// fractions: each segment sampled 64 times along the straight line it is drawn as on screen
// (straight in log coordinates on a log axis). Ranges are the data's (unscaled).
int covered(const PlotSpec& spec, double l, double r, double b, double t, Range xr, Range yr) {
  const auto usable = [&](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && (!spec.x.log || x > 0) && (!spec.y.log || y > 0);
  };
  int n = 0;
  for (const Curve& c : spec.curves) {
    const std::size_t m = std::min(c.x.size(), c.y.size());
    for (std::size_t i = 0; i < m; ++i) {
      if (!usable(c.x[i], c.y[i])) continue;
      const std::size_t j = i + 1 < m && usable(c.x[i + 1], c.y[i + 1]) ? i + 1 : i;
      const double x0 = fraction(c.x[i], xr.lo, xr.hi, spec.x.log);
      const double y0 = fraction(c.y[i], yr.lo, yr.hi, spec.y.log);
      const double x1 = fraction(c.x[j], xr.lo, xr.hi, spec.x.log);
      const double y1 = fraction(c.y[j], yr.lo, yr.hi, spec.y.log);
      for (int k = 0; k <= (j == i ? 0 : 64); ++k) {
        const double fx = x0 + k / 64.0 * (x1 - x0), fy = y0 + k / 64.0 * (y1 - y0);
        n += fx >= l && fx <= r && fy >= b && fy <= t;
      }
    }
  }
  return n;
}

// The legend's entries and size, in fractions of the plot area; none for fewer than two labels.
struct LegendLayout {
  std::vector<const Curve*> entries;
  double box_w = 0, box_h = 0, row = 0;
  bool left_side = false, low = false;  // the corner
  // The box (left, right, bottom, top) at the chosen corner.
  std::array<double, 4> box() const {
    const double l = left_side ? 0.015 : 0.985 - box_w, t = low ? 0.025 + box_h : 0.975;
    return {l, l + box_w, t - box_h, t};
  }
};

std::optional<LegendLayout> legend_layout(const PlotSpec& spec, const Canvas& canvas) {
  LegendLayout out;
  double widest = 0;
  for (const Curve& c : spec.curves) {
    if (c.label.empty()) continue;
    out.entries.push_back(&c);
    widest = std::max(widest, drawn_chars(c.label));
  }
  if (out.entries.size() < 2) return std::nullopt;
  // MathGL scales text with the picture: at 1000 px high and 200 dpi a glyph is about 15 px wide
  // and a legend row 42 px high.
  const double text_scale = canvas.height / 1000.0 * 200.0 / canvas.dpi;
  const double plot_w = (kRight - kLeft) * canvas.width, plot_h = (kTop - kBottom) * canvas.height;
  const double glyph = 15 * text_scale / plot_w;
  out.row = 42 * text_scale / plot_h;
  out.box_w = kLegendPad + kLegendSample + kLegendGap + widest * glyph + kLegendPad;
  out.box_h = out.row * out.entries.size() + kLegendPad;
  out.left_side = out.low = spec.legend == LegendCorner::bottom_left;
  return out;
}

// automatic: the first corner of top right, top left, bottom left, bottom right whose box covers
// no drawn point. If none is free, the y range grows downwards (by whole decades on a log axis)
// until the data clear a box at the bottom left. Ranges are the data's (unscaled).
void place_legend(LegendLayout& legend, const PlotSpec& spec, Range xr, Range& yr) {
  if (spec.legend != LegendCorner::automatic) return;
  for (auto [left_side, low] :
       {std::pair{false, false}, {true, false}, {true, true}, {false, true}}) {
    legend.left_side = left_side;
    legend.low = low;
    const auto [l, r, b, t] = legend.box();
    // With a margin: a curve that grazes the box would touch its frame.
    const double m = 0.02;
    if (covered(spec, l - m, r + m, b - m, t + m, xr, yr) == 0) return;
  }
  legend.left_side = legend.low = true;
  if (spec.equal_scale) {  // no room can be made without breaking the scales: the least covered
    int fewest = -1;
    bool best_left = false, best_low = false;
    for (auto [left_side, low] :
         {std::pair{false, false}, {true, false}, {true, true}, {false, true}}) {
      legend.left_side = left_side;
      legend.low = low;
      const auto [l, r, b, t] = legend.box();
      const int n = covered(spec, l, r, b, t, xr, yr);
      if (fewest < 0 || n < fewest) fewest = n, best_left = left_side, best_low = low;
    }
    legend.left_side = best_left;
    legend.low = best_low;
    return;
  }
  const double t = legend.box()[3] + 0.02;
  if (spec.y.log) {
    const double L = std::log10(yr.lo), H = std::log10(yr.hi);
    yr.lo = std::pow(10.0, std::floor((L - t * H) / (1 - t)));
  } else {
    yr.lo = (yr.lo - t * yr.hi) / (1 - t);
  }
}

// Draws the legend from primitives at its corner (MathGL's own legend is placed before the plot
// factor applies and lands in the middle of the plot). Limits are the drawn (scaled) ones.
void draw_legend(mglGraph& gr, const PlotSpec& spec, const LegendLayout& legend, double x_lo,
                 double x_hi, double y_lo, double y_hi) {
  const double sample = kLegendSample, gap = kLegendGap, pad = kLegendPad, row = legend.row;
  const auto& entries = legend.entries;
  const auto [left, right, bottom, top] = legend.box();
  auto at = [&](double fx, double fy) {
    const double y = spec.y.log ? y_lo * std::pow(y_hi / y_lo, fy) : y_lo + fy * (y_hi - y_lo);
    const double x = spec.x.log ? x_lo * std::pow(x_hi / x_lo, fx) : x_lo + fx * (x_hi - x_lo);
    return mglPoint(x, y);
  };
  gr.Face(at(left, bottom), at(right, bottom), at(left, top), at(right, top), "w");
  const char* frame = "{x999999}-1";
  gr.Line(at(left, bottom), at(right, bottom), frame);
  gr.Line(at(right, bottom), at(right, top), frame);
  gr.Line(at(right, top), at(left, top), frame);
  gr.Line(at(left, top), at(left, bottom), frame);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double y = top - pad / 2 - row * (i + 0.5);
    const Curve& c = *entries[i];
    if (c.line) gr.Line(at(left + pad, y), at(left + pad + sample, y), pen(c).c_str());
    if (c.marker) {
      const std::string glyph = "{x" + c.color + "}#" + std::string(1, c.marker);
      gr.Mark(at(left + pad + sample / 2, y), glyph.c_str());
    }
    gr.Puts(at(left + pad + sample + gap, y), entries[i]->label.c_str(), ":L", -0.9);
  }
}

// The zoomed inset: a corner box (in the plot area's fractions) that no curve and not the legend
// covers, its own ranges from the curves' points inside the zoom window, a white ground, a frame,
// axes in a smaller font. Returns the box, or nothing when no corner is free.
std::optional<std::array<double, 4>> draw_zoom(mglGraph& gr, const Canvas& canvas,
                                               const PlotSpec& spec,
                                               const std::optional<LegendLayout>& legend, Range xr,
                                               Range yr) {
  const auto [z_lo, z_hi] = *spec.zoom;
  const double w = 0.40, h = 0.40, m = 0.03;
  std::optional<std::array<double, 4>> box;
  for (auto [right, top] : {std::pair{true, true}, {true, false}, {false, true}, {false, false}}) {
    const double l = right ? 0.985 - w : 0.10, b = top ? 0.975 - h : 0.12;
    const std::array<double, 4> candidate = {l, l + w, b, b + h};
    if (legend) {
      const auto [ll, lr, lb, lt] = legend->box();
      if (!(lr < l - m || ll > l + w + m || lt < b - m || lb > b + h + m)) continue;
    }
    // Room for the inset's tick labels too: the margin is wider on the left and below.
    if (covered(spec, l - 0.08, l + w + m, b - 0.08, b + h + m, xr, yr) == 0) {
      box = candidate;
      break;
    }
  }
  if (!box) return std::nullopt;
  double y_lo = INFINITY, y_hi = -INFINITY;
  for (const Curve& c : spec.curves) {
    for (std::size_t i = 0; i < std::min(c.x.size(), c.y.size()); ++i) {
      if (c.x[i] < z_lo || c.x[i] > z_hi || !std::isfinite(c.y[i])) continue;
      y_lo = std::min(y_lo, c.y[i]), y_hi = std::max(y_hi, c.y[i]);
    }
  }
  if (!(y_lo <= y_hi)) return std::nullopt;
  const Range zy = padded({y_lo, y_hi}, true);
  const auto [l, r, b, t] = *box;
  const double X = kRight - kLeft, Y = kTop - kBottom;
  gr.InPlot(kLeft + l * X, kLeft + r * X, kBottom + b * Y, kBottom + t * Y, false);
  gr.SetPlotFactor(1);
  // MathGL scales text with the sub-plot: this gives about 0.8 of the main font.
  gr.SetFontSizePT(0.8 * kFontPt / std::sqrt(w * h), canvas.dpi);
  gr.SetFunc("", "");
  gr.SetRanges(z_lo, z_hi, zy.lo, zy.hi, -1, 1);
  gr.SetOrigin(z_lo, zy.lo);
  gr.SetTuneTicks(1);  // the inset's own factor at the axis end
  // A white ground behind the inset's curves (drawn at z = 0, the ground at the back).
  gr.Face(mglPoint(z_lo, zy.lo, -1), mglPoint(z_hi, zy.lo, -1), mglPoint(z_lo, zy.hi, -1),
          mglPoint(z_hi, zy.hi, -1), "w");
  gr.Box("k", true);
  gr.Axis("xy", "k");
  for (const Curve& c : spec.curves) {
    std::vector<double> x, y;
    for (std::size_t i = 0; i < std::min(c.x.size(), c.y.size()); ++i) {
      if (c.x[i] < z_lo || c.x[i] > z_hi) continue;
      x.push_back(c.x[i]);
      y.push_back(std::clamp(c.y[i], zy.lo, zy.hi));
    }
    if (x.size() < 2) continue;
    const std::vector<double> z(x.size(), 0.0);
    const mglData dx(static_cast<int>(x.size()), x.data()),
        dy(static_cast<int>(y.size()), y.data()), dz(static_cast<int>(z.size()), z.data());
    gr.Plot(dx, dy, dz, pen(c).c_str());
  }
  gr.SetFontSizePT(kFontPt, canvas.dpi);
  return box;
}

}  // namespace

char run_style(std::size_t i) {
  static const char styles[] = {'-', '|', ':', 'j', 'i', '='};
  return styles[i % sizeof styles];
}

const std::vector<std::string>& palette() {
  // Okabe-Ito, colour-blind safe.
  static const std::vector<std::string> colors = {"0072b2", "d55e00", "009e73",
                                                  "cc79a7", "e69f00", "56b4e9"};
  return colors;
}

namespace {

// Viridis, by five stops (perceptually even, readable in grey and by the colour-blind).
std::array<double, 3> viridis(double t) {
  static constexpr double stops[5][3] = {{0x44, 0x01, 0x54},
                                         {0x3b, 0x52, 0x8b},
                                         {0x21, 0x91, 0x8c},
                                         {0x5e, 0xc9, 0x62},
                                         {0xfd, 0xe7, 0x25}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int k = std::min(3, static_cast<int>(t));
  const double f = t - k;
  std::array<double, 3> c{};
  for (int i = 0; i < 3; ++i) c[i] = stops[k][i] + f * (stops[k + 1][i] - stops[k][i]);
  return c;
}

std::string hex_rgb(const std::array<double, 3>& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%02x%02x%02x", static_cast<int>(std::lround(c[0])),
                static_cast<int>(std::lround(c[1])), static_cast<int>(std::lround(c[2])));
  return buf;
}

// "a\nb\nc" for SetTicksVal.
std::string tick_text(const std::vector<std::string>& ticks) {
  std::string out;
  for (std::size_t i = 0; i < ticks.size(); ++i) out += (i ? "\n" : "") + ticks[i];
  return out;
}

// The heatmap's colour bar at [left, right] x [kBottom, kTop] of the picture: `lo` to `hi` in
// viridis (its numbers divided by 10^exponent), ticks on its right. The text of a narrow
// sub-plot shrinks with it more than the square root of its area says (measured on the picture).
constexpr double kColorbarFont = 2.8;
void draw_colorbar(mglGraph& gr, const Canvas& canvas, double left, double right, double lo,
                   double hi, int exponent) {
  if (!(lo < hi)) lo -= 0.5, hi += 0.5;
  const double scale = std::pow(10.0, -exponent);
  gr.InPlot(left, right, kBottom, kTop, false);
  gr.SetPlotFactor(1);
  // MathGL scales text with the sub-plot: this keeps the main font's size.
  gr.SetFontSizePT(kFontPt * kColorbarFont / std::sqrt((right - left) * (kTop - kBottom)),
                   canvas.dpi);
  gr.SetRanges(0, 1, lo * scale, hi * scale);
  gr.SetOrigin(1, lo * scale);
  gr.SetTicks('y');  // automatic again after the cells' tick labels
  constexpr int kSteps = 64;
  for (int k = 0; k < kSteps; ++k) {
    const double y0 = (lo + (hi - lo) * k / kSteps) * scale;
    const double y1 = (lo + (hi - lo) * (k + 1) / kSteps) * scale;
    gr.Face(mglPoint(0, y0), mglPoint(1, y0), mglPoint(0, y1), mglPoint(1, y1),
            ("{x" + hex_rgb(viridis((k + 0.5) / kSteps)) + "}").c_str());
  }
  gr.Box("k", false);
  gr.Axis("y", "k");
  gr.SetFontSizePT(kFontPt, canvas.dpi);
}

// The outline of the marked cells: each border between a marked cell and an unmarked one or the
// edge, white under a dark line so that it shows on every colour.
void draw_outline(mglGraph& gr, const std::vector<std::vector<bool>>& marked) {
  const int ny = static_cast<int>(marked.size());
  auto on = [&](int i, int j) {
    return j >= 0 && j < ny && i >= 0 && i < static_cast<int>(marked[j].size()) && marked[j][i];
  };
  for (const char* pen : {"{xffffff}-9", "{xd62728}-5"}) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < static_cast<int>(marked[j].size()); ++i) {
        if (!on(i, j)) continue;
        const double l = i - 0.5, r = i + 0.5, b = j - 0.5, t = j + 0.5;
        if (!on(i - 1, j)) gr.Line(mglPoint(l, b), mglPoint(l, t), pen);
        if (!on(i + 1, j)) gr.Line(mglPoint(r, b), mglPoint(r, t), pen);
        if (!on(i, j - 1)) gr.Line(mglPoint(l, b), mglPoint(r, b), pen);
        if (!on(i, j + 1)) gr.Line(mglPoint(l, t), mglPoint(r, t), pen);
      }
    }
  }
}

// The subtitle in small type under the title, centred on the picture, from inside the plot area
// [kLeft, right] x [kBottom, kTop] whose linear ranges are [x_lo, x_hi] x [y_lo, y_hi].
void draw_subtitle(mglGraph& gr, const std::string& subtitle, double right, double x_lo,
                   double x_hi, double y_lo, double y_hi) {
  if (subtitle.empty()) return;
  const double x = x_lo + (0.5 - kLeft) / (right - kLeft) * (x_hi - x_lo);
  const double y = y_lo + (0.932 - kBottom) / (kTop - kBottom) * (y_hi - y_lo);
  gr.SetCut(false);
  gr.Puts(mglPoint(x, y), subtitle.c_str(), "{x555555}:C", -0.7);
  gr.SetCut(true);
}

}  // namespace

PlotArea Plotter::draw_heatmap(const PlotSpec& spec) {
  mglGraph& gr = *graph_;
  const Heatmap& h = *spec.heatmap;
  const int nx = static_cast<int>(h.x_ticks.size()), ny = static_cast<int>(h.y_ticks.size());
  // Room on the right for the colour bar, its ticks and its label.
  const double right = h.value_label.empty() ? kRight : 0.80;
  gr.Clf("w");
  gr.InPlot(0, 1, 0, 1, false);
  gr.SetPlotFactor(1);
  gr.SetQuality(MGL_DRAW_NORM);
  gr.SetFontSizePT(kFontPt, canvas_.dpi);
  gr.SetTickRotate(false);
  if (!spec.title.empty()) gr.Title(spec.title.c_str(), "", -1.5);
  gr.InPlot(kLeft, right, kBottom, kTop, false);
  gr.SetPlotFactor(1);
  gr.SetFunc("", "");
  gr.SetRanges(-0.5, nx - 0.5, -0.5, ny - 0.5);
  draw_subtitle(gr, spec.subtitle, right, -0.5, nx - 0.5, -0.5, ny - 0.5);
  gr.SetOrigin(-0.5, -0.5);
  std::vector<double> xs(static_cast<std::size_t>(nx)), ys(static_cast<std::size_t>(ny));
  for (int i = 0; i < nx; ++i) xs[static_cast<std::size_t>(i)] = i;
  for (int j = 0; j < ny; ++j) ys[static_cast<std::size_t>(j)] = j;
  gr.SetTicksVal('x', mglData(nx, xs.data()), tick_text(h.x_ticks).c_str());
  gr.SetTicksVal('y', mglData(ny, ys.data()), tick_text(h.y_ticks).c_str());
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& row : h.z)
    for (double v : row)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  // With a colour bar the cells' numbers are in its units (its label names the power of ten).
  const double cell_scale =
      h.value_label.empty() || !(lo <= hi) ? 1.0 : std::pow(10.0, -axis_exponent(lo, hi));
  // The text shrinks with the cells, and is left out where it cannot fit.
  const double cell_px = std::min((right - kLeft) * canvas_.width / std::max(nx, 1),
                                  (kTop - kBottom) * canvas_.height / std::max(ny, 1));
  const bool text = cell_px > 60;
  const double size = cell_px > 160 ? -1.0 : cell_px > 100 ? -0.85 : -0.7;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double v = h.z[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)];
      const bool has = std::isfinite(v);
      const std::array<double, 3> c = has ? viridis(hi > lo ? (v - lo) / (hi - lo) : 0.5)
                                          : std::array<double, 3>{215, 215, 215};
      gr.Face(mglPoint(i - 0.5, j - 0.5), mglPoint(i + 0.5, j - 0.5), mglPoint(i - 0.5, j + 0.5),
              mglPoint(i + 0.5, j + 0.5), ("{x" + hex_rgb(c) + "}").c_str());
      if (!text) continue;
      char value[32];
      std::snprintf(value, sizeof value, "%.4g", v * cell_scale);
      // Dark cells get white text (relative luminance below about 0.45).
      const double luminance = (0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]) / 255;
      const std::string font = std::string(luminance < 0.45 ? "{xffffff}" : "{x000000}") + ":C";
      const bool counted = j < static_cast<int>(h.counts.size()) &&
                           i < static_cast<int>(h.counts[static_cast<std::size_t>(j)].size());
      gr.Puts(mglPoint(i, counted ? j + 0.12 : j), has ? value : h.missing.c_str(), font.c_str(),
              size);
      if (counted) {
        const std::string n =
            "n = " +
            std::to_string(h.counts[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)]);
        gr.Puts(mglPoint(i, j - 0.2), n.c_str(), font.c_str(), 0.75 * size);
      }
    }
  }
  draw_outline(gr, h.outline);
  gr.Box("k", false);
  gr.Axis("xy", "k");
  gr.Label('x', spec.x.label.c_str(), 0, "value 0.12");
  gr.Label('y', spec.y.label.c_str(), 0, "value 0.45");
  const mglPoint a = gr.CalcScr(mglPoint(-0.5, -0.5));
  const mglPoint b = gr.CalcScr(mglPoint(nx - 0.5, ny - 0.5));
  if (!h.value_label.empty() && lo <= hi) {
    // The bar's label, read upwards, right of its ticks (in the cells' coordinates).
    const int exponent = axis_exponent(lo, hi);
    const double x = -0.5 + (0.955 - kLeft) / (right - kLeft) * nx, y = 0.5 * (ny - 1);
    gr.SetCut(false);
    gr.Puts(mglPoint(x, y), mglPoint(x, y + 1), scaled_label(h.value_label, exponent).c_str(), ":C",
            -1.0);
    gr.SetCut(true);
    draw_colorbar(gr, canvas_, 0.835, 0.86, lo, hi, exponent);
  }
  gr.SetTicks('x');  // MathGL's own ticks again for the next figure, after the cells' named ones
  gr.SetTicks('y');
  return PlotArea{a.x,  b.x,     canvas_.height - b.y, canvas_.height - a.y, -0.5, nx - 0.5,
                  -0.5, ny - 0.5};
}

PlotArea Plotter::draw(const PlotSpec& spec) {
  const auto turn = mathgl_turn();
  if (spec.heatmap) return draw_heatmap(spec);
  mglGraph& gr = *graph_;
  gr.Clf("w");
  gr.InPlot(0, 1, 0, 1, false);  // forget the previous figure's layout before the title
  gr.SetPlotFactor(1);
  // Lines, marks and text: no faces whose colours MathGL would interpolate, so its fast mode
  // draws the same curves in 85 % of the normal mode's time (figures_bench, PNG only).
  gr.SetQuality(MGL_DRAW_FAST);
  gr.SetFontSizePT(kFontPt, canvas_.dpi);
  gr.SetTickRotate(false);
  gr.SetMarkSize(1.4);
  if (!spec.title.empty()) gr.Title(spec.title.c_str(), "", -1.5);
  gr.InPlot(kLeft, kRight, kBottom, kTop, false);
  gr.SetPlotFactor(1);  // 2D: no room kept for rotation, the plot area is exactly the above

  const bool x_is_time = !spec.equal_scale;
  Range xr = spec.x.log ? decades(data_range(spec, true, true))
                        : padded(data_range(spec, true, false), !x_is_time);
  if (const auto& span = spec.x.span_without_data; span && data_range(spec, true, false).empty())
    xr = {span->first, span->second};
  Range yr = spec.y.log ? decades(data_range(spec, false, true))
                        : padded(data_range(spec, false, false), true);
  if (spec.equal_scale) {
    const double px_w = (kRight - kLeft) * canvas_.width, px_h = (kTop - kBottom) * canvas_.height;
    const double scale = std::max((xr.hi - xr.lo) / px_w, (yr.hi - yr.lo) / px_h);
    const double xc = 0.5 * (xr.lo + xr.hi), yc = 0.5 * (yr.lo + yr.hi);
    xr = {xc - 0.5 * scale * px_w, xc + 0.5 * scale * px_w};
    yr = {yc - 0.5 * scale * px_h, yc + 0.5 * scale * px_h};
  }
  std::optional<LegendLayout> legend = legend_layout(spec, canvas_);
  if (legend) place_legend(*legend, spec, xr, yr);
  const int x_exp = spec.x.log ? 0 : axis_exponent(xr.lo, xr.hi);
  const int y_exp = spec.y.log ? 0 : axis_exponent(yr.lo, yr.hi);
  const double x_scale = std::pow(10.0, -x_exp), y_scale = std::pow(10.0, -y_exp);
  gr.SetTuneTicks(0);  // no automatic factor at the axis end: the label carries it
  // Linear while the ranges change: MathGL refuses a log axis whose old range reaches 0.
  gr.SetFunc("", "");
  gr.SetRanges(xr.lo * x_scale, xr.hi * x_scale, yr.lo * y_scale, yr.hi * y_scale);
  draw_subtitle(gr, spec.subtitle, kRight, xr.lo * x_scale, xr.hi * x_scale, yr.lo * y_scale,
                yr.hi * y_scale);
  gr.SetFunc(spec.x.log ? "lg(x)" : "", spec.y.log ? "lg(y)" : "");
  gr.SetOrigin(xr.lo * x_scale, yr.lo * y_scale);

  gr.Grid("xy", "{xdddddd}-");
  gr.Box("k", true);
  gr.Axis("xy", "k");
  gr.Label('x', scaled_label(spec.x.label, x_exp).c_str(), 0, "value 0.12");
  gr.Label('y', scaled_label(spec.y.label, y_exp).c_str(), 0, "value 0.45");
  for (const Curve& c : spec.curves) {
    std::vector<double> x, y;
    decimate(c, x, y);
    if (x.empty()) continue;
    for (double& v : x) v *= x_scale;
    for (double& v : y) v *= y_scale;
    const mglData dx(static_cast<int>(x.size()), x.data()),
        dy(static_cast<int>(y.size()), y.data());
    gr.Plot(dx, dy, pen(c).c_str());
  }
  if (legend)
    draw_legend(gr, spec, *legend, xr.lo * x_scale, xr.hi * x_scale, yr.lo * y_scale,
                yr.hi * y_scale);

  const mglPoint lo = gr.CalcScr(mglPoint(xr.lo * x_scale, yr.lo * y_scale));
  const mglPoint hi = gr.CalcScr(mglPoint(xr.hi * x_scale, yr.hi * y_scale));
  PlotArea area{lo.x,  hi.x, canvas_.height - hi.y, canvas_.height - lo.y, xr.lo, xr.hi,
                yr.lo, yr.hi};
  if (legend) {
    const auto [l, r, b, t] = legend->box();
    const double w = area.right - area.left, h = area.bottom - area.top;
    area.legend = {area.left + l * w, area.left + r * w, area.bottom - t * h, area.bottom - b * h};
  }
  if (spec.zoom) {
    if (const auto box = draw_zoom(gr, canvas_, spec, legend, xr, yr)) {
      const auto [l, r, b, t] = *box;
      const double w = area.right - area.left, h = area.bottom - area.top;
      area.inset = {area.left + l * w, area.left + r * w, area.bottom - t * h, area.bottom - b * h};
    }
  }
  return area;
}

}  // namespace boomsim::render
