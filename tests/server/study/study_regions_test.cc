// Tests server/study/study_regions.cc: conditions judged per variant and per group of variants,
// and the reductions over the axes a heatmap leaves out, against tables computed by hand.
#include "server/study/study_regions.h"

#include <cmath>

#include <gtest/gtest.h>

namespace boomsim::server {
namespace {

using nlohmann::json;
using Kind = MetricCondition::Kind;

TEST(StudyRegions, VariantIOfAGridIsItsPointTheLastAxisFastestThenItsSample) {
  const GridShape g{{2, 3}, 2};
  EXPECT_EQ(g.variant_count(), 12u);
  // i = 7: grid point 3 (sample 1) = (1, 0); i = 10: point 5 = (1, 2).
  EXPECT_EQ(g.point(7), (std::vector<std::size_t>{1, 0}));
  EXPECT_EQ(g.point(10), (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(g.point(1), (std::vector<std::size_t>{0, 0}));
}

TEST(StudyRegions, AReductionIsTheLargestAndSmallestNumberOfEachCellOverTheSamples) {
  // Axes a (2 values) x b (3 values), 2 samples a point; variant i = 2 * (3 a + b) + sample.
  const GridShape g{{2, 3}, 2};
  const std::vector<double> m = {1, 4, 2, 2, NAN, 5, 7, 3, NAN, NAN, 0.5, -1};
  const PairReduction r = reduce_pair(g, m, 0, 1);
  // By hand: cell (a, b) holds variants 2(3a + b) and 2(3a + b) + 1.
  const std::vector<std::vector<double>> max = {{4, 2, 5}, {7, NAN, 0.5}};
  const std::vector<std::vector<double>> min = {{1, 2, 5}, {3, NAN, -1}};
  const std::vector<std::vector<std::size_t>> without = {{0, 0, 1}, {0, 2, 0}};
  for (std::size_t a = 0; a < 2; ++a) {
    for (std::size_t b = 0; b < 3; ++b) {
      EXPECT_EQ(r.count[a][b], 2u);
      EXPECT_EQ(r.without[a][b], without[a][b]) << a << "," << b;
      if (std::isnan(max[a][b])) {
        EXPECT_TRUE(std::isnan(r.max[a][b]) && std::isnan(r.min[a][b])) << a << "," << b;
      } else {
        EXPECT_EQ(r.max[a][b], max[a][b]) << a << "," << b;
        EXPECT_EQ(r.min[a][b], min[a][b]) << a << "," << b;
      }
    }
  }
}

TEST(StudyRegions, AThirdAxisIsReducedOverAndEitherPairOfAxesCanBeShown) {
  // Three axes of 2 values, no samples: variant i = 4 a + 2 b + c.
  const GridShape g{{2, 2, 2}, 1};
  const std::vector<double> m = {0, 1, 2, 3, 4, 5, 6, 7};
  // (a, c) over b: cell (a, c) holds 4a + c and 4a + 2 + c.
  const PairReduction r = reduce_pair(g, m, 0, 2);
  EXPECT_EQ(r.max, (std::vector<std::vector<double>>{{2, 3}, {6, 7}}));
  EXPECT_EQ(r.min, (std::vector<std::vector<double>>{{0, 1}, {4, 5}}));
}

TEST(StudyRegions, ARandomAxisIsBinnedIntoEqualBinsOverItsDrawnRangeTheLastOneClosed) {
  // 0 to 4 in 2 bins: [0, 2) and [2, 4].
  const AxisCells bins = binned_cells({0, 1, 2, 3, 4, 1.999}, 2);
  EXPECT_EQ(bins.count, 2u);
  EXPECT_EQ(bins.of, (std::vector<std::size_t>{0, 0, 1, 1, 1, 0}));
  EXPECT_EQ(bins.lo, (std::vector<double>{0, 2}));
  EXPECT_EQ(bins.hi, (std::vector<double>{2, 4}));
  // All equal: one bin.
  EXPECT_EQ(binned_cells({5, 5, 5}, 4).count, 1u);
  // Against a grid axis (2 values, 3 samples each: variant i has value i / 3).
  const AxisCells grid = grid_cells(GridShape{{2}, 3}, 0);
  EXPECT_EQ(grid.of, (std::vector<std::size_t>{0, 0, 0, 1, 1, 1}));
  const PairReduction r = reduce_cells(grid, bins, {10, 11, 12, 13, 14, 15});
  // Cells (0, 0) = {0, 1}, (0, 1) = {2}, (1, 0) = {5}, (1, 1) = {3, 4}.
  EXPECT_EQ(r.count, (std::vector<std::vector<std::size_t>>{{2, 1}, {1, 2}}));
  EXPECT_EQ(r.max, (std::vector<std::vector<double>>{{11, 12}, {15, 14}}));
  EXPECT_EQ(r.min, (std::vector<std::vector<double>>{{10, 12}, {15, 13}}));
  const MetricCondition below{Kind::all_below, 13.5, 0, {}};
  EXPECT_EQ(cells_hold(grid, bins, below, {10, 11, 12, 13, 14, 15}),
            (std::vector<std::vector<bool>>{{true, true}, {false, false}}));
}

TEST(StudyRegions, AConditionHoldsForAValueOrCellOnlyWhenEveryVariantOfItPasses) {
  // Three axes of 2 values (i = 4 a + 2 b + c); all_below 1: the variants below 1 are 0, 2, 3, 6
  // and 7 (variant 5 has no number).
  const GridShape g{{2, 2, 2}, 1};
  const std::vector<json> v = {0.5, 1.5, 0.2, 0.9, 3.0, nullptr, 0.1, 0.0};
  const MetricCondition below{Kind::all_below, 1, 0, {}};
  std::vector<bool> passes;
  for (const json& x : v) passes.push_back(variant_passes(below, x));
  EXPECT_EQ(passes, (std::vector<bool>{true, false, true, true, false, false, true, true}));
  // Axis a: a = 0 has 1 failing (variant 1), a = 1 has 4 and 5: none holds. Axis b: b = 1 is
  // variants 2, 3, 6, 7: all pass. Axis c: c = 0 is 0, 2, 4, 6 (4 fails), c = 1 has 1.
  const auto axes = axis_holds(g, below, v);
  EXPECT_EQ(axes[0], (std::vector<bool>{false, false}));
  EXPECT_EQ(axes[1], (std::vector<bool>{false, true}));
  EXPECT_EQ(axes[2], (std::vector<bool>{false, false}));
  // (a, b) for every c: (0, 0) = {0, 1} no, (0, 1) = {2, 3} yes, (1, 0) = {4, 5} no,
  // (1, 1) = {6, 7} yes.
  EXPECT_EQ(pair_holds(g, below, v, 0, 1),
            (std::vector<std::vector<bool>>{{false, true}, {false, true}}));
  // (b, c) for every a: (0, 0) = {0, 4} no, (0, 1) = {1, 5} no, (1, 0) = {2, 6}, (1, 1) = {3, 7}.
  EXPECT_EQ(pair_holds(g, below, v, 1, 2),
            (std::vector<std::vector<bool>>{{false, false}, {true, true}}));
}

TEST(StudyRegions, AQuantileOverAGroupCountsAVariantWithoutANumberAsTheWorst) {
  const MetricCondition median{Kind::quantile_below, 0.3, 0.5, {}};
  // [0.1, 0.2, inf]: the median 0.2.
  EXPECT_TRUE(holds_over(median, {0.1, 0.2, nullptr}));
  // [0.1, inf, inf]: the median inf.
  EXPECT_FALSE(holds_over(median, {0.1, nullptr, nullptr}));
  const MetricCondition high{Kind::quantile_above, 0.0, 0.25, {}};
  // [-inf, -inf, 2, 3]: the 0.25-quantile lies between the two -inf.
  EXPECT_FALSE(holds_over(high, {nullptr, nullptr, 2.0, 3.0}));
  EXPECT_TRUE(holds_over(high, {0.5, 1.0, 2.0, 3.0}));
  EXPECT_FALSE(holds_over(median, {}));
  const MetricCondition equal{Kind::all_equal, 0, 0, true};
  EXPECT_TRUE(holds_over(equal, {true, true}));
  EXPECT_FALSE(holds_over(equal, {true, nullptr}));
  EXPECT_EQ(equal.text(), "all_equal = true");
  EXPECT_EQ(median.text(), "quantile = 0.5, below = 0.3");
}

}  // namespace
}  // namespace boomsim::server
