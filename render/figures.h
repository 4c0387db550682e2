// The figure catalogue: the paper's Figs. 1-6 and the extended sets, drawn from one or more
// trajectories (overlaid, with a legend naming each run).
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "render/plot.h"
#include "sim/trajectory.h"

namespace boomsim::render {

enum class FigureFormat { png, svg };
const char* to_string(FigureFormat format);

// The sets a job can ask for, in catalogue order: paper, modes, forces, energy, solver.
const std::vector<std::string>& figure_set_names();

struct FigureSpec {
  std::vector<std::string> sets = {"paper"};
  std::vector<FigureFormat> formats = {FigureFormat::png, FigureFormat::svg};
  Canvas canvas;
  bool operator==(const FigureSpec&) const = default;
};

// One run to draw: its trajectory, the name its curves carry, and the gains whose decay rate the
// Lyapunov figure shows.
struct FigureRun {
  std::string label;
  const sim::Trajectory* trajectory;
  double c1 = 20;
  double c2 = 20;
};

struct DrawnFigure {
  std::string name;  // file stem, e.g. "fig1_theta2_tracking"
  PlotArea area;
};

// Receives each encoded file (e.g. "fig1_theta2_tracking.png") to store; an error stops drawing.
using FigureSink = std::function<tl::expected<void, std::string>(
    const std::string& file_name, std::span<const std::uint8_t> bytes)>;
using FigureProgress = std::function<void(double fraction)>;

// The stems of the figures a spec gives, in drawing order.
std::vector<std::string> figure_names(const FigureSpec& spec);

tl::expected<std::vector<DrawnFigure>, std::string> draw_figures(
    const std::vector<FigureRun>& runs, const FigureSpec& spec, const FigureSink& sink,
    const FigureProgress& progress = {});

}  // namespace boomsim::render
