// What a job asks of its figures and the figure catalogue's names: light, no drawing library.
// The drawing itself (figures.h) lives in the render module.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "sim/enum_names.h"
#include "sim/simulate.h"
#include "sim/trajectory.h"

namespace boomsim::render {

using boomsim::to_string;

enum class FigureFormat { png, svg };

struct Canvas {
  int width = 1600;
  int height = 1000;
  int dpi = 200;
  // zlib's level for the PNGs (0: stored, 9: smallest); 1 by measurement (figures_bench), and
  // at 1 with the Sub filter on every row (png.cc): 672 kB for the six paper PNGs against 399 kB
  // at level 6, in a third to a sixth of the time.
  int png_compression = 1;
  bool operator==(const Canvas&) const = default;
};

// Where the data went: the plot area in image pixels (row 0 at the top) and its axis limits.
struct PlotArea {
  double left, right, top, bottom;
  double x_min, x_max, y_min, y_max;
  // The legend's box in image pixels (left, right, top, bottom); all 0 when none is drawn.
  std::array<double, 4> legend = {0, 0, 0, 0};
  // A zoomed inset's box in image pixels (left, right, top, bottom); all 0 when none is drawn.
  std::array<double, 4> inset = {0, 0, 0, 0};
};

// One figure of the catalogue: the set it belongs to and its file stem.
struct FigureEntry {
  const char* set;
  std::string name;  // e.g. "fig1_theta2_tracking"
};

// Every figure, in drawing order: the paper's six, then modes, forces, energy, solver, vehicle,
// sway, stability, hydraulics.
const std::vector<FigureEntry>& figure_catalogue();

// The sets a job can ask for, in catalogue order: paper, modes, forces, energy, solver, vehicle,
// sway, stability, hydraulics.
const std::vector<std::string>& figure_set_names();

struct FigureSpec {
  std::vector<std::string> sets = {"paper"};
  std::vector<FigureFormat> formats = {FigureFormat::png, FigureFormat::svg};
  Canvas canvas;
  bool operator==(const FigureSpec&) const = default;
};

// Whether the spec's formats have PNG (what needs the PNG encoder's module).
bool draws_png(const FigureSpec& spec);

// The stems of the figures a spec gives, in drawing order.
std::vector<std::string> figure_names(const FigureSpec& spec);

// One run to draw: its trajectory, the name its curves carry, and the gains whose decay rate the
// Lyapunov figure shows.
struct FigureRun {
  std::string label;
  const sim::Trajectory* trajectory;
  double c1 = 20;
  double c2 = 20;
  // The job's drives and environment (limits drawn, events marked); none where absent.
  const sim::ActuatorSettings* actuators = nullptr;
  const sim::DisturbanceSettings* disturbance = nullptr;
  // Deflections below this are solver noise (max(1 µm, 100 atol)): said, not drawn as a signal.
  double deflection_floor = 1e-6;
  // The chassis on its outriggers ([vehicle.chassis]); none where absent or not given.
  const sim::ChassisParameters* chassis = nullptr;
};

struct DrawnFigure {
  std::string name;  // file stem, e.g. "fig1_theta2_tracking"
  PlotArea area;
};

// Receives each encoded file (e.g. "fig1_theta2_tracking.png") to store; an error stops drawing.
// It is called one file at a time, from a thread the drawing call starts (render/plot.h's
// storing thread), and never after that call returns.
using FigureSink = std::function<tl::expected<void, std::string>(
    const std::string& file_name, std::span<const std::uint8_t> bytes)>;
using FigureProgress = std::function<void(double fraction)>;

}  // namespace boomsim::render

namespace boomsim {

template <>
struct EnumNames<render::FigureFormat> {
  static constexpr std::array<std::pair<render::FigureFormat, const char*>, 2> names = {{
      {render::FigureFormat::png, "png"},
      {render::FigureFormat::svg, "svg"},
  }};
};

}  // namespace boomsim
