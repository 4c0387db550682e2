// Tests server/study/study_heatmaps.cc: which heatmaps a study gets, their names, and a random
// axis's bins against the draws counted directly.
#include "server/study/study_heatmaps.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace boomsim::server {
namespace {

Study parsed(const std::string& text) {
  auto s = parse_study(text, "/tmp/s.toml");
  EXPECT_TRUE(s) << (s ? "" : s.error().message());
  return s ? *s : Study{};
}

// Results where metric 0 of variant i is i (so a cell's largest is its last variant).
std::vector<std::vector<double>> index_results(std::size_t n) {
  std::vector<std::vector<double>> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = {static_cast<double>(i)};
  return r;
}

TEST(StudyHeatmaps, TwoGridAxesGiveOneHeatmapAMetricAndThreeGiveTheWorstAndBestOfEachPair) {
  const Study two = parsed(
      "name = \"t\"\n[[grid]]\nkey = \"controller.c1\"\nvalues = [1, 2]\n"
      "[[grid]]\nkey = \"controller.c2\"\nvalues = [1, 2, 3]\n");
  const auto one = study_heatmaps(two, {"settling_time.theta2"}, index_results(6), nullptr);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].name, "study_settling_time-theta2_heatmap");
  EXPECT_EQ(one[0].z, (std::vector<std::vector<double>>{{0, 1, 2}, {3, 4, 5}}));
  EXPECT_TRUE(one[0].counts.empty());
  const Study three = parsed(
      "name = \"t\"\n[[grid]]\nkey = \"controller.c1\"\nvalues = [1, 2]\n"
      "[[grid]]\nkey = \"controller.c2\"\nvalues = [1, 2]\n"
      "[[grid]]\nkey = \"vehicle.load\"\nvalues = [100, 200, 300]\n");
  const auto six = study_heatmaps(three, {"settling_time.theta2"}, index_results(12), nullptr);
  std::set<std::string> names;
  for (const auto& h : six) names.insert(h.name);
  EXPECT_EQ(names,
            (std::set<std::string>{"heatmap_settling_time-theta2_controller-c1_controller-c2_max",
                                   "heatmap_settling_time-theta2_controller-c1_controller-c2_min",
                                   "heatmap_settling_time-theta2_controller-c1_vehicle-load_max",
                                   "heatmap_settling_time-theta2_controller-c1_vehicle-load_min",
                                   "heatmap_settling_time-theta2_controller-c2_vehicle-load_max",
                                   "heatmap_settling_time-theta2_controller-c2_vehicle-load_min"}));
  // (c1, c2) over the loads: variant i = 6 c1 + 3 c2 + load, so the worst is the last load.
  EXPECT_EQ(six[0].name, "heatmap_settling_time-theta2_controller-c1_controller-c2_max");
  EXPECT_EQ(six[0].z, (std::vector<std::vector<double>>{{2, 5}, {8, 11}}));
  EXPECT_EQ(six[1].z, (std::vector<std::vector<double>>{{0, 3}, {6, 9}}));
  EXPECT_NE(six[0].title.find("worst (largest) over vehicle.load"), std::string::npos);
  // A metric no variant has a number for gets none.
  const std::vector<std::vector<double>> none(12, std::vector<double>{NAN});
  EXPECT_TRUE(study_heatmaps(three, {"settling_time.theta2"}, none, nullptr).empty());
}

TEST(StudyHeatmaps, ARandomAxisIsShownInBinsWithTheVariantsEachHolds) {
  const Study s = parsed(
      "name = \"r\"\n[[grid]]\nkey = \"controller.c1\"\nvalues = [1, 2]\n"
      "[random]\nsamples = 27\n[random.vary]\n\"vehicle.load\" = { uniform = [100, 300] }\n");
  const std::size_t n = s.variant_count();
  ASSERT_EQ(n, 54u);
  const auto maps = study_heatmaps(s, {"settling_time.theta2"}, index_results(n), nullptr);
  ASSERT_EQ(maps.size(), 2u);
  const auto& h = maps[0];
  EXPECT_EQ(h.name, "heatmap_settling_time-theta2_controller-c1_vehicle-load_max");
  const std::size_t bins = random_axis_bins(27);
  EXPECT_EQ(bins, 3u);
  ASSERT_EQ(h.counts.size(), 2u);
  ASSERT_EQ(h.counts[0].size(), bins);
  // Each row holds every sample once: the bin counts of the draws, counted here directly.
  const auto [lo, hi] = std::minmax_element(s.draws[0].begin(), s.draws[0].end());
  const double width = (*hi - *lo) / 3;
  std::vector<std::size_t> want(bins);
  for (double d : s.draws[0]) ++want[std::min<std::size_t>(2, (d - *lo) / width)];
  for (std::size_t row = 0; row < 2; ++row) {
    for (std::size_t b = 0; b < bins; ++b) EXPECT_EQ(h.counts[row][b], want[b]) << row << b;
  }
  EXPECT_NE(h.x_label.find("(3 bins, by their centres)"), std::string::npos) << h.x_label;
}

}  // namespace
}  // namespace boomsim::server
