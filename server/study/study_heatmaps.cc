// A study's heatmaps, reduced over the axes they leave out (see study_heatmaps.h).
#include "server/study/study_heatmaps.h"

#include <algorithm>
#include <cmath>

#include "server/base/number_format.h"
#include "server/outputs/report.h"
#include "server/study/study_answers.h"
#include "server/study/study_labels.h"

namespace boomsim::server {
namespace {

// One axis of a heatmap: a grid axis (its values) or a random one (its bins).
struct HeatmapAxis {
  std::string key;
  AxisCells cells;
  std::vector<std::string> ticks;
  bool binned = false;
};

std::vector<HeatmapAxis> heatmap_axes(const Study& study) {
  std::vector<HeatmapAxis> out;
  const GridShape grid = grid_shape(study);
  for (std::size_t k = 0; k < study.grid.size(); ++k) {
    HeatmapAxis a{study.grid[k].key, grid_cells(grid, k), {}, false};
    for (double v : study.grid[k].values) a.ticks.push_back(format_number(v));
    out.push_back(std::move(a));
  }
  const std::size_t n = study.variant_count(), samples = grid.samples;
  for (std::size_t r = 0; r < study.random.size(); ++r) {
    std::vector<double> drawn(n);
    for (std::size_t i = 0; i < n; ++i) drawn[i] = study.draws[r][i % samples];
    HeatmapAxis a{study.random[r].key, binned_cells(drawn, random_axis_bins(samples)), {}, true};
    // A bin by its centre, to three digits.
    for (std::size_t b = 0; b < a.cells.count; ++b)
      a.ticks.push_back(format_metric(0.5 * (a.cells.lo[b] + a.cells.hi[b])));
    out.push_back(std::move(a));
  }
  return out;
}

// The axes other than a and b: what a cell is reduced over.
std::string others_of(const std::vector<HeatmapAxis>& axes, std::size_t a, std::size_t b) {
  std::string out;
  for (std::size_t k = 0; k < axes.size(); ++k)
    if (k != a && k != b) out += (out.empty() ? "" : ", ") + axes[k].key;
  if (axes[a].binned || axes[b].binned)
    out += (out.empty() ? "" : " and ") + std::string("the variants in each bin");
  return out;
}

// The cells of axes a and b where every condition on `metric` holds for every value of the
// others (empty: no condition); `conditions` gets their text.
std::vector<std::vector<bool>> outline_of(const StudyCheck* check, const std::string& metric,
                                          const HeatmapAxis& a, const HeatmapAxis& b,
                                          std::string& conditions) {
  std::vector<std::vector<bool>> cells;
  if (!check) return cells;
  for (const ConditionVerdict& v : check->verdicts) {
    if (v.metric != metric || v.condition.kind == MetricCondition::Kind::all_equal) continue;
    const auto holds = cells_hold(a.cells, b.cells, v.condition, v.values);
    if (cells.empty()) cells = holds;
    for (std::size_t i = 0; i < cells.size(); ++i)
      for (std::size_t j = 0; j < cells[i].size(); ++j) cells[i][j] = cells[i][j] && holds[i][j];
    conditions += (conditions.empty() ? "" : " and ") + v.condition.text();
  }
  return cells;
}

std::string axis_label(const HeatmapAxis& a) {
  return key_title(a.key) +
         (a.binned ? " (" + std::to_string(a.cells.count) + " bins, by their centres)" : "");
}

}  // namespace

std::size_t random_axis_bins(std::size_t samples) {
  return std::clamp<std::size_t>(
      static_cast<std::size_t>(std::lround(std::cbrt(static_cast<double>(samples)))), 2, 8);
}

std::vector<render::StudyHeatmap> study_heatmaps(const Study& study,
                                                 const std::vector<std::string>& metrics,
                                                 const std::vector<std::vector<double>>& results,
                                                 const StudyCheck* check) {
  std::vector<render::StudyHeatmap> out;
  const std::vector<HeatmapAxis> axes = heatmap_axes(study);
  if (axes.size() < 2) return out;
  // Two grid axes and no samples: a cell is one variant, the metric itself.
  const bool identity = study.random.empty() && study.grid.size() == 2;
  for (std::size_t m = 0; m < metrics.size(); ++m) {
    std::vector<double> column(results.size());
    for (std::size_t i = 0; i < column.size(); ++i) column[i] = results[i][m];
    // Nothing to draw, as the figures per metric leave such a metric out.
    if (std::none_of(column.begin(), column.end(), [](double x) { return std::isfinite(x); }))
      continue;
    const MetricLabel label = metric_label(metrics[m]);
    for (std::size_t a = 0; a < axes.size(); ++a) {
      for (std::size_t b = a + 1; b < axes.size(); ++b) {
        const PairReduction r = reduce_cells(axes[a].cells, axes[b].cells, column);
        std::string conditions;
        const auto outline = outline_of(check, metrics[m], axes[a], axes[b], conditions);
        const std::string others = others_of(axes, a, b);
        for (const bool largest : {true, false}) {
          if (identity && !largest) break;
          render::StudyHeatmap h;
          h.name = identity ? render::study_figure_slug(metrics[m] + "_heatmap")
                            : "heatmap_" + metrics[m] + "_" + axes[a].key + "_" + axes[b].key +
                                  (largest ? "_max" : "_min");
          std::replace(h.name.begin(), h.name.end(), '.', '-');
          h.title = label.name;
          if (!identity)
            h.title += (largest ? ": worst (largest) over " : ": best (smallest) over ") + others;
          h.subtitle = metrics[m];
          if (!conditions.empty())
            h.subtitle += "; outlined: " + conditions + (identity ? "" : " for every " + others);
          h.value_label = label.with_unit();
          h.x_label = axis_label(axes[b]);
          h.y_label = axis_label(axes[a]);
          h.x_ticks = axes[b].ticks;
          h.y_ticks = axes[a].ticks;
          h.z = largest ? r.max : r.min;
          if (axes[a].binned || axes[b].binned) h.counts = r.count;
          h.outline = outline;
          out.push_back(std::move(h));
        }
      }
    }
  }
  return out;
}

}  // namespace boomsim::server
