// Who passes in a study: one condition of an expectations file judged variant by variant and
// over groups of variants (the variants sharing one value of a grid axis, or one cell of a pair
// of grid axes: "for every value of the other axes"), and a metric reduced over the axes a
// heatmap does not show (its largest and smallest value per cell). Pure functions of the grid's
// shape and the variants' values, so that they can be checked against a hand-computed table.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace boomsim::server {

// One condition on one metric, as an expectations file writes it.
struct MetricCondition {
  enum class Kind { all_below, all_above, all_equal, quantile_below, quantile_above };
  Kind kind = Kind::all_below;
  double limit = 0;         // the bound (all_below, all_above, quantile_*)
  double q = 0;             // the quantile (quantile_*)
  nlohmann::json equal_to;  // all_equal: a boolean or a number

  // "all_below = 0.005", "quantile = 0.95, below = 1", "all_equal = true".
  std::string text() const;
};

// Whether one variant's value meets the condition: a number beyond the bound (for a quantile
// condition, its bound) fails, and so does null or a value that is no number (a variant that
// failed, is missing or left the envelope has null).
bool variant_passes(const MetricCondition& c, const nlohmann::json& value);

// Whether the condition holds over `values` (a group of variants): every value passes (all_*),
// or the q-quantile, a value without a number counting as the worst, lies within the bound.
// An empty group holds nothing.
bool holds_over(const MetricCondition& c, const std::vector<nlohmann::json>& values);

// The grid's shape: each grid axis's value count, and the samples per grid point (1 without
// random axes). Variant i is grid point i / samples, the last axis fastest.
struct GridShape {
  std::vector<std::size_t> sizes;
  std::size_t samples = 1;

  std::size_t variant_count() const;
  // The value index of each grid axis in variant i.
  std::vector<std::size_t> point(std::size_t i) const;
};

// [axis][value]: whether the condition holds over the variants with that value of the axis,
// whatever the other axes' values (and samples) are.
std::vector<std::vector<bool>> axis_holds(const GridShape& grid, const MetricCondition& c,
                                          const std::vector<nlohmann::json>& values);

// [value of a][value of b]: whether the condition holds over the variants of that cell of the
// axes a and b, for every value of the other axes (and every sample).
std::vector<std::vector<bool>> pair_holds(const GridShape& grid, const MetricCondition& c,
                                          const std::vector<nlohmann::json>& values, std::size_t a,
                                          std::size_t b);

// A metric over the cells of axes a and b, reduced over everything else: the largest and the
// smallest number per cell (NaN where no variant of it has one), how many variants each cell
// holds and how many of them have no number.
struct PairReduction {
  std::vector<std::vector<double>> max, min;
  std::vector<std::vector<std::size_t>> count, without;
};
PairReduction reduce_pair(const GridShape& grid, const std::vector<double>& metric, std::size_t a,
                          std::size_t b);

// Where each variant lies along one axis of a heatmap: a grid axis's value index, or the bin of
// a random axis's drawn value.
struct AxisCells {
  std::size_t count = 0;        // values or bins
  std::vector<std::size_t> of;  // [variant]
  std::vector<double> lo, hi;   // a random axis's bins: [lo, hi), the last one closed
};
AxisCells grid_cells(const GridShape& grid, std::size_t axis);
// `bins` equal bins from the smallest to the largest of `values` (one variant each); all equal:
// one bin.
AxisCells binned_cells(const std::vector<double>& values, std::size_t bins);

// reduce_pair and pair_holds over any two axes' cells: rows a's, columns b's.
PairReduction reduce_cells(const AxisCells& a, const AxisCells& b,
                           const std::vector<double>& metric);
std::vector<std::vector<bool>> cells_hold(const AxisCells& a, const AxisCells& b,
                                          const MetricCondition& c,
                                          const std::vector<nlohmann::json>& values);

}  // namespace boomsim::server
