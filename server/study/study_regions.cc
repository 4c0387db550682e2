// Conditions judged per variant and per group of variants, and metrics reduced over the axes a
// heatmap leaves out (see study_regions.h).
#include "server/study/study_regions.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "server/base/number_format.h"
#include "server/study/study_check.h"

namespace boomsim::server {
namespace {

using nlohmann::json;
using Kind = MetricCondition::Kind;

bool below_side(Kind k) {
  return k == Kind::all_below || k == Kind::quantile_below;
}

// Groups the variants by `group_of` (a cell index below `groups`) and judges each group.
std::vector<bool> holds_by_group(const MetricCondition& c, const std::vector<json>& values,
                                 std::size_t groups,
                                 const std::function<std::size_t(std::size_t)>& group_of) {
  std::vector<std::vector<json>> members(groups);
  for (std::size_t i = 0; i < values.size(); ++i) members[group_of(i)].push_back(values[i]);
  std::vector<bool> out(groups);
  for (std::size_t g = 0; g < groups; ++g) out[g] = holds_over(c, members[g]);
  return out;
}

}  // namespace

std::string MetricCondition::text() const {
  switch (kind) {
    case Kind::all_below:
      return "all_below = " + format_number(limit);
    case Kind::all_above:
      return "all_above = " + format_number(limit);
    case Kind::all_equal:
      return "all_equal = " + equal_to.dump();
    case Kind::quantile_below:
      return "quantile = " + format_number(q) + ", below = " + format_number(limit);
    case Kind::quantile_above:
      return "quantile = " + format_number(q) + ", above = " + format_number(limit);
  }
  return {};
}

bool variant_passes(const MetricCondition& c, const json& value) {
  if (c.kind == Kind::all_equal) return value == c.equal_to;
  if (!value.is_number()) return false;
  const double x = value.get<double>();
  return below_side(c.kind) ? x < c.limit : x > c.limit;
}

bool holds_over(const MetricCondition& c, const std::vector<json>& values) {
  if (values.empty()) return false;
  if (c.kind != Kind::quantile_below && c.kind != Kind::quantile_above)
    return std::all_of(values.begin(), values.end(),
                       [&](const json& v) { return variant_passes(c, v); });
  const bool below = below_side(c.kind);
  std::vector<double> xs;
  for (const json& v : values)
    xs.push_back(v.is_number() ? v.get<double>() : below ? INFINITY : -INFINITY);
  std::sort(xs.begin(), xs.end());
  const double x = quantile(xs, c.q);
  return below ? x < c.limit : x > c.limit;
}

std::size_t GridShape::variant_count() const {
  std::size_t n = samples;
  for (std::size_t s : sizes) n *= s;
  return n;
}

std::vector<std::size_t> GridShape::point(std::size_t i) const {
  std::vector<std::size_t> out(sizes.size());
  std::size_t p = i / samples;
  for (std::size_t k = sizes.size(); k-- > 0;) {
    out[k] = p % sizes[k];
    p /= sizes[k];
  }
  return out;
}

std::vector<std::vector<bool>> axis_holds(const GridShape& grid, const MetricCondition& c,
                                          const std::vector<json>& values) {
  std::vector<std::vector<bool>> out;
  for (std::size_t k = 0; k < grid.sizes.size(); ++k) {
    out.push_back(
        holds_by_group(c, values, grid.sizes[k], [&](std::size_t i) { return grid.point(i)[k]; }));
  }
  return out;
}

std::vector<std::vector<bool>> pair_holds(const GridShape& grid, const MetricCondition& c,
                                          const std::vector<json>& values, std::size_t a,
                                          std::size_t b) {
  return cells_hold(grid_cells(grid, a), grid_cells(grid, b), c, values);
}

PairReduction reduce_pair(const GridShape& grid, const std::vector<double>& metric, std::size_t a,
                          std::size_t b) {
  return reduce_cells(grid_cells(grid, a), grid_cells(grid, b), metric);
}

AxisCells grid_cells(const GridShape& grid, std::size_t axis) {
  AxisCells out;
  out.count = grid.sizes[axis];
  for (std::size_t i = 0; i < grid.variant_count(); ++i) out.of.push_back(grid.point(i)[axis]);
  return out;
}

AxisCells binned_cells(const std::vector<double>& values, std::size_t bins) {
  AxisCells out;
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  const double lo = values.empty() ? 0 : *lo_it, hi = values.empty() ? 0 : *hi_it;
  out.count = hi > lo ? std::max<std::size_t>(bins, 1) : 1;
  const double width = (hi - lo) / static_cast<double>(out.count);
  for (std::size_t k = 0; k < out.count; ++k) {
    out.lo.push_back(lo + width * static_cast<double>(k));
    out.hi.push_back(k + 1 == out.count ? hi : lo + width * static_cast<double>(k + 1));
  }
  for (double v : values) {
    const double f = hi > lo ? (v - lo) / width : 0;
    out.of.push_back(std::min(out.count - 1, static_cast<std::size_t>(std::max(0.0, f))));
  }
  return out;
}

std::vector<std::vector<bool>> cells_hold(const AxisCells& a, const AxisCells& b,
                                          const MetricCondition& c,
                                          const std::vector<json>& values) {
  const std::vector<bool> flat = holds_by_group(
      c, values, a.count * b.count, [&](std::size_t i) { return a.of[i] * b.count + b.of[i]; });
  std::vector<std::vector<bool>> out(a.count, std::vector<bool>(b.count));
  for (std::size_t g = 0; g < flat.size(); ++g) out[g / b.count][g % b.count] = flat[g];
  return out;
}

PairReduction reduce_cells(const AxisCells& a, const AxisCells& b,
                           const std::vector<double>& metric) {
  PairReduction r;
  r.max.assign(a.count, std::vector<double>(b.count, NAN));
  r.min = r.max;
  r.count.assign(a.count, std::vector<std::size_t>(b.count, 0));
  r.without = r.count;
  for (std::size_t i = 0; i < metric.size(); ++i) {
    const std::size_t ra = a.of[i], cb = b.of[i];
    ++r.count[ra][cb];
    const double x = metric[i];
    if (!std::isfinite(x)) {
      ++r.without[ra][cb];
      continue;
    }
    double& hi = r.max[ra][cb];
    double& lo = r.min[ra][cb];
    hi = std::isnan(hi) ? x : std::max(hi, x);
    lo = std::isnan(lo) ? x : std::min(lo, x);
  }
  return r;
}

}  // namespace boomsim::server
