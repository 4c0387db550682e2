// Who passes a study's expectations, as text and JSON (see study_answers.h).
#include "server/study/study_answers.h"

#include <sstream>

#include "server/base/number_format.h"
#include "server/outputs/report.h"

namespace boomsim::server {
namespace {

using nlohmann::json;

std::string status_name(VariantState s) {
  switch (s) {
    case VariantState::completed:
      return "ok";
    case VariantState::failed:
      return "FAILED";
    case VariantState::envelope:
      return "ENVELOPE";
    case VariantState::missing:
      return "MISSING";
  }
  return "MISSING";
}

// What a variant has for the condition: its value, or why it has none.
std::string value_text(const ConditionVerdict& v, const std::vector<VariantState>& states,
                       std::size_t i) {
  const VariantState s = i < states.size() ? states[i] : VariantState::missing;
  if (s == VariantState::failed) return "failed";
  if (s == VariantState::missing) return "missing";
  if (s == VariantState::envelope) return "left the envelope";
  const json& x = v.values[i];
  if (x.is_number()) return format_metric(x.get<double>());
  return x.is_null() ? "no number (null)" : x.dump();
}

void list_variants(std::ostringstream& o, const char* what, const Study& study,
                   const ConditionVerdict& v, const std::vector<VariantState>& states,
                   const std::vector<std::size_t>& which, std::size_t shown) {
  for (std::size_t k = 0; k < which.size() && k < shown; ++k) {
    const std::size_t i = which[k];
    const std::string keys = variant_values_text(study, i);
    o << "      " << what << " variant " << i << (keys.empty() ? "" : " (" + keys + ")") << ": "
      << value_text(v, states, i) << "\n";
  }
  if (which.size() > shown)
    o << "      ... and " << which.size() - shown << " more " << what
      << " variants (all of them in --json)\n";
}

void answer_text(std::ostringstream& o, const StudyFolder& folder, const StudyCheck& check,
                 const ConditionVerdict& v, std::size_t shown) {
  const Study& study = folder.study;
  o << "  " << v.metric << " " << v.condition.text() << ": " << v.passing.size() << " of "
    << v.values.size() << " variants pass, " << v.failing.size() << " fail\n";
  list_variants(o, "pass", study, v, check.states, v.passing, shown);
  list_variants(o, "FAIL", study, v, check.states, v.failing, shown);
  const ConditionAnswer answer = condition_answer(study, v);
  if (study.grid.empty()) return;
  o << "    holds for every value of the other axes at:\n";
  for (std::size_t k = 0; k < study.grid.size(); ++k)
    o << "      " << study.grid[k].key << " = " << values_text(answer.axis_values[k]) << "\n";
  for (const ConditionAnswer::Pair& pair : answer.pairs) {
    std::string list;
    for (std::size_t k = 0; k < pair.cells.size() && k < shown; ++k)
      list += (k ? ", (" : "(") + format_number(pair.cells[k].first) + ", " +
              format_number(pair.cells[k].second) + ")";
    if (pair.cells.size() > shown)
      list += ", ... (" + std::to_string(pair.cells.size()) + " in all)";
    o << "    (" << study.grid[pair.a].key << ", " << study.grid[pair.b].key << ") for every "
      << pair.for_every << ": " << (pair.cells.empty() ? std::string("none") : list) << "\n";
  }
}

json variant_json(const Study& study, const ConditionVerdict& v,
                  const std::vector<VariantState>& states, std::size_t i) {
  json values = json::object();
  for (const auto& [key, x] : study.values(i)) values[key] = x;
  return {{"index", i},
          {"values", values},
          {"value", v.values[i]},
          {"status", status_name(i < states.size() ? states[i] : VariantState::missing)}};
}

}  // namespace

ConditionAnswer condition_answer(const Study& study, const ConditionVerdict& v) {
  ConditionAnswer out;
  if (study.grid.empty()) return out;
  const GridShape grid = grid_shape(study);
  const auto axes = axis_holds(grid, v.condition, v.values);
  for (std::size_t k = 0; k < study.grid.size(); ++k) {
    out.axis_values.emplace_back();
    for (std::size_t j = 0; j < axes[k].size(); ++j)
      if (axes[k][j]) out.axis_values.back().push_back(study.grid[k].values[j]);
  }
  for (const auto& [a, b] : reduced_pairs(study)) {
    ConditionAnswer::Pair pair{a, b, others_text(study, a, b), {}};
    const auto cells = pair_holds(grid, v.condition, v.values, a, b);
    for (std::size_t i = 0; i < cells.size(); ++i)
      for (std::size_t j = 0; j < cells[i].size(); ++j)
        if (cells[i][j]) pair.cells.push_back({study.grid[a].values[i], study.grid[b].values[j]});
    out.pairs.push_back(std::move(pair));
  }
  return out;
}

std::string values_text(const std::vector<double>& values) {
  std::string out;
  for (double x : values) out += (out.empty() ? "" : ", ") + format_number(x);
  return out.empty() ? "none" : out;
}

std::string others_text(const Study& study, std::size_t a, std::size_t b) {
  std::string out;
  for (std::size_t k = 0; k < study.grid.size(); ++k)
    if (k != a && k != b) out += (out.empty() ? "" : ", ") + study.grid[k].key;
  if (!study.random.empty()) out += (out.empty() ? "" : " and ") + std::string("every sample");
  return out;
}

GridShape grid_shape(const Study& study) {
  GridShape g;
  for (const GridAxis& a : study.grid) g.sizes.push_back(a.values.size());
  g.samples = study.samples > 0 ? static_cast<std::size_t>(study.samples) : 1;
  return g;
}

std::vector<std::pair<std::size_t, std::size_t>> reduced_pairs(const Study& study) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  if (study.grid.size() < 2 || (study.grid.size() == 2 && study.samples <= 1)) return out;
  for (std::size_t a = 0; a < study.grid.size(); ++a)
    for (std::size_t b = a + 1; b < study.grid.size(); ++b) out.push_back({a, b});
  return out;
}

std::string variant_values_text(const Study& study, std::size_t i) {
  std::string out;
  for (const auto& [key, x] : study.values(i))
    out += (out.empty() ? "" : ", ") + key + " = " + format_number(x);
  return out;
}

std::string study_check_text(const StudyFolder& folder, const StudyCheck& check,
                             std::size_t shown) {
  std::ostringstream o;
  for (const std::string& line : check.outcome.passed) o << "pass  " << line << "\n";
  for (const std::string& line : check.outcome.failed) o << "FAIL  " << line << "\n";
  if (!check.verdicts.empty()) o << "who passes:\n";
  for (const ConditionVerdict& v : check.verdicts) answer_text(o, folder, check, v, shown);
  o << folder.dir.string() << ": " << check.outcome.passed.size() << " expectations met, "
    << check.outcome.failed.size() << " not met\n";
  return o.str();
}

json study_check_json(const StudyFolder& folder, const StudyCheck& check) {
  const Study& study = folder.study;
  json out = {{"dir", folder.dir.string()},
              {"met", check.outcome.passed.size()},
              {"not_met", check.outcome.failed.size()},
              {"passed", check.outcome.passed},
              {"failed", check.outcome.failed},
              {"expectations", json::array()}};
  for (const ConditionVerdict& v : check.verdicts) {
    json e = {{"metric", v.metric},
              {"condition", v.condition.text()},
              {"holds", v.holds},
              {"line", v.line},
              {"pass_count", v.passing.size()},
              {"fail_count", v.failing.size()},
              {"passing", json::array()},
              {"failing", json::array()},
              {"axes", json::array()},
              {"pairs", json::array()}};
    for (std::size_t i : v.passing) e["passing"].push_back(variant_json(study, v, check.states, i));
    for (std::size_t i : v.failing) e["failing"].push_back(variant_json(study, v, check.states, i));
    const ConditionAnswer answer = condition_answer(study, v);
    for (std::size_t k = 0; k < answer.axis_values.size(); ++k)
      e["axes"].push_back({{"key", study.grid[k].key}, {"holds_at", answer.axis_values[k]}});
    for (const ConditionAnswer::Pair& pair : answer.pairs) {
      json at = json::array();
      for (const auto& [x, y] : pair.cells) at.push_back({x, y});
      e["pairs"].push_back({{"keys", {study.grid[pair.a].key, study.grid[pair.b].key}},
                            {"for_every", pair.for_every},
                            {"holds_at", at}});
    }
    out["expectations"].push_back(std::move(e));
  }
  return out;
}

}  // namespace boomsim::server
