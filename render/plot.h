// One 2D figure drawn off-screen with MathGL: curves, axes with units, legend, title, in one
// consistent style; written as PNG (encoded by OpenCV) and SVG (MathGL's own writer).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <tl/expected.hpp>

#include "render/figure_spec.h"

class mglGraph;

namespace boomsim::render {

struct Curve {
  std::vector<double> x;
  std::vector<double> y;
  std::string label;             // MathGL TeX: "\\theta_2", "e_x"; empty: not in the legend
  std::string color = "1f77b4";  // hex RGB
  bool dashed = false;           // a reference: dashed, thinner, on top
  char style = '-';  // a run's line style (MathGL): '-' solid, '|' long dashes, ':' dots
  char marker = 0;   // MathGL's glyph at every point: 'o' circle, 's' square, '>' '<' '^' 'v'
  bool line = true;  // false: the markers alone
};

struct Axis {
  std::string label;  // with units, MathGL TeX
  bool log = false;   // decades, from the positive data only
  // The limits when the curves give none (a figure with nothing to draw still spans the run).
  std::optional<std::pair<double, double>> span_without_data;
};

// automatic (the default): the first corner whose legend covers none of the drawn curves; else
// room is made below them (a plot with equal scales takes the corner covering least).
enum class LegendCorner { top_right, bottom_left, automatic };

// A table of values drawn as coloured cells with each value written in its cell (a study's two
// grid axes). Cells without a number are grey and say why (`missing`).
struct Heatmap {
  std::vector<std::string> x_ticks, y_ticks;  // the axes' values, one per column and per row
  std::vector<std::vector<double>> z;         // [row][column]; NaN: no number
  std::string missing = "none";               // written in a cell without a number
  std::string value_label;  // the colour bar's label (MathGL TeX); empty: no colour bar
  // [row][column]: the cells outlined together (the borders between a marked cell and an
  // unmarked one or the edge); empty: none.
  std::vector<std::vector<bool>> outline;
  // [row][column]: how many variants a cell holds, written under its value; empty: none.
  std::vector<std::vector<std::size_t>> counts;
};

struct PlotSpec {
  std::string title;
  std::string subtitle;  // a line in small type under the title (MathGL TeX); empty: none
  Axis x, y;
  std::vector<Curve> curves;
  bool equal_scale = false;  // one metre is as long across as up (paths, geometry)
  LegendCorner legend = LegendCorner::automatic;
  // A zoomed inset of the curves over [lo, hi] of x, with its own axes, in the first corner that
  // neither the legend nor any curve takes (none where no corner is free).
  std::optional<std::pair<double, double>> zoom;
  // Instead of the curves: a heatmap (x and y label its axes, the title names the value). Its
  // tick labels stay set on the graph: draw heatmaps on a Plotter of their own.
  std::optional<Heatmap> heatmap;
};

// MathGL keeps state of the whole process between its graphs, unguarded: caches and counters in
// function statics (the axis origin's cache, the rasteriser's matrix, every plot's group number,
// the TeX parser's buffers). Two threads drawing on graphs of their own race on it (helgrind:
// docs/DEPENDENCIES.md), so every call into MathGL holds this turn: one thread at a time draws,
// rasterises or writes SVG, while the others prepare their data or encode their PNGs.
[[nodiscard]] std::unique_lock<std::mutex> mathgl_turn();

// Draws figures one after another on one MathGL graph (the font is loaded once). What it stores
// is encoded and handed to the sink by a thread of its own, beside the next figure's drawing.
class Plotter {
 public:
  // `png`: it will store PNGs (its storing thread loads their encoder first, while this thread
  // draws).
  explicit Plotter(const Canvas& canvas, bool png = true);
  // For a spec's figures: its canvas, PNGs where its formats have them.
  explicit Plotter(const FigureSpec& spec);
  ~Plotter();  // waits for what it stores
  Plotter(const Plotter&) = delete;
  Plotter& operator=(const Plotter&) = delete;

  // Draws the figure, replacing the previous one.
  PlotArea draw(const PlotSpec& spec);
  // The drawn figure as PNG bytes (with its dpi recorded), encoded in this thread.
  tl::expected<std::vector<std::uint8_t>, std::string> png() const;
  // The drawn figure as SVG text, titled and described for search and screen readers.
  tl::expected<std::string, std::string> svg(const PlotSpec& spec) const;
  // The drawn figure (drawn from `spec`) in each format, to the sink as NAME.png, NAME.svg: its
  // picture and SVG are taken now, then encoded and handed to the sink (in `formats`' order) by
  // the storing thread, which calls the sink one figure at a time until stored() returns. An
  // error of an earlier figure's storing returns here, and nothing more is stored.
  tl::expected<void, std::string> store(const PlotSpec& spec, const std::string& name,
                                        const std::vector<FigureFormat>& formats,
                                        const FigureSink& sink);
  // Returns once everything given to store is in its sink: the first error, if any.
  tl::expected<void, std::string> stored();

 private:
  class Storing;
  PlotArea draw_heatmap(const PlotSpec& spec);
  std::vector<std::uint8_t> picture() const;  // the raster, RGB, row 0 at the top; empty: none
  Canvas canvas_;
  std::unique_ptr<mglGraph> graph_;
  std::unique_ptr<Storing> storing_;
};

// The six colours every figure uses, in order (runs, coordinates).
const std::vector<std::string>& palette();
// Run i's line style in every figure: identical curves of two runs stay visible.
char run_style(std::size_t i);

}  // namespace boomsim::render
