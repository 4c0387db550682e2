// What `boomsim check` on a study answers, for the terminal, for scripts (--json) and for the
// study's report: per condition, how many variants pass and fail and which (with their varied
// keys), the values of each grid axis for which it holds whatever the other axes are, and the
// cells of each pair of grid axes for which it holds for every value of the others.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/study/study_check.h"

namespace boomsim::server {

// The study's grid as study_regions.h takes it.
GridShape grid_shape(const Study& study);

// The pairs of grid axes (a < b) whose cells hold more than one variant: those that a reduction
// over the other axes (or the samples) says something about.
std::vector<std::pair<std::size_t, std::size_t>> reduced_pairs(const Study& study);

// Where a condition holds across the axes: per grid axis its values for which the condition
// holds whatever the other axes are, and per pair of reduced_pairs the cells (value of a, value
// of b) for which it holds for every value of the others.
struct ConditionAnswer {
  std::vector<std::vector<double>> axis_values;  // [grid axis]
  struct Pair {
    std::size_t a = 0, b = 0;
    std::string for_every;  // "vehicle.load", "controller.c2 and every sample"
    std::vector<std::pair<double, double>> cells;
  };
  std::vector<Pair> pairs;
};
ConditionAnswer condition_answer(const Study& study, const ConditionVerdict& verdict);

// What a cell of grid axes a and b holds for: the other grid axes, and every sample where the
// study has random axes ("vehicle.load", "controller.c2 and every sample").
std::string others_text(const Study& study, std::size_t a, std::size_t b);

// "20, 40" (the values as numbers are written), or "none".
std::string values_text(const std::vector<double>& values);

// "controller.c1 = 10, vehicle.load = 300": variant i's varied keys.
std::string variant_values_text(const Study& study, std::size_t i);

// The check as text: the outcome's lines (pass / FAIL), each condition's answer (the first
// `shown` passing and failing variants), and the closing count line naming `dir`.
std::string study_check_text(const StudyFolder& folder, const StudyCheck& check,
                             std::size_t shown = 20);

// The same as JSON, every variant listed.
nlohmann::json study_check_json(const StudyFolder& folder, const StudyCheck& check);

}  // namespace boomsim::server
