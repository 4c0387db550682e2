// Study files through the one Validator: keys, grid and random axes, then every axis value checked
// in a variant as the job parser parses it (study_variants.cc); the draws are study_sampling.cc's.
#include "server/study/study.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

#include "server/base/atomic_file.h"
#include "server/base/number_format.h"
#include "server/job/job_file.h"
#include "server/job/job_keys.h"
#include "server/job/validator.h"
#include "server/study/study_sampling.h"

namespace boomsim::server {
namespace {

// Random draws a study may hold (samples x random axes), and the values of one grid axis
// validated one by one before anything runs.
constexpr double kMaxDraws = 1e7;
constexpr std::size_t kMaxCheckedValues = 1000;

bool dotted_name(std::string_view s) {
  if (s.empty() || s.front() == '.' || s.back() == '.' || s.find("..") != std::string_view::npos)
    return false;
  // A variant's text nests a table a part: no deeper than a job file may.
  if (static_cast<std::size_t>(std::count(s.begin(), s.end(), '.')) >= kMaxTomlNesting)
    return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
  });
}

// "[5, -1]", "[nan, 1] (not a finite number)", "an array of 3", "a string": what a distribution's
// parameters hold, for its message.
std::string pair_text(const toml::node* node) {
  if (auto pair = number_pair_text(*node)) return *pair;
  const toml::array* arr = node->as_array();
  return arr ? "an array of " + std::to_string(arr->size()) : std::string(type_name(node->type()));
}

std::optional<double> finite_number(const toml::node& n) {
  if (auto f = n.as_floating_point(); f && std::isfinite(f->get())) return f->get();
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

// grid[i].values = [..]: every item a finite number.
bool read_grid_values(Validator& v, const toml::node& values, GridAxis& axis) {
  const toml::array* list = values.as_array();
  if (!list || list->empty()) {
    v.problem(values.source(), axis.origin, list ? "is empty" : "is not an array",
              "a non-empty array of numbers");
    return false;
  }
  bool ok = true;
  for (std::size_t k = 0; k < list->size(); ++k) {
    const auto x = finite_number(*list->get(k));
    if (!x) {
      v.problem(list->get(k)->source(), axis.origin + "[" + std::to_string(k) + "]",
                std::string("got ") + type_name(list->get(k)->type()), "a finite number");
      ok = false;
    } else {
      axis.values.push_back(*x);
    }
  }
  return ok;
}

// grid[i].range = { from, to, count | step, log }: count values evenly spaced from `from` to
// `to` (in log10 with log), or as many as `step` gives, `to` moved to the last step.
bool read_grid_range(Validator& v, const toml::node& range, GridAxis& axis) {
  const toml::table* r = range.as_table();
  if (!r) {
    v.problem(range.source(), axis.origin, "is not a table", "{ from, to, count | step, log }");
    return false;
  }
  v.reject_unknown_keys(*r, axis.origin, {"from", "to", "count", "step", "log"});
  double from = 0, to = 0, step = 0;
  long count = 0;
  bool log = false;
  const bool have = r->get("from") && r->get("to");
  const std::size_t before = v.problems().size();
  v.number(*r, axis.origin, "from", from, {-1e300, 1e300});
  v.number(*r, axis.origin, "to", to, {-1e300, 1e300});
  v.integer(*r, axis.origin, "count", count, 1, static_cast<long>(kMaxVariants));
  v.number(*r, axis.origin, "step", step, {0, 1e300, true});
  v.boolean(*r, axis.origin, "log", log);
  if (v.problems().size() != before) return false;  // each refused value said once
  if (!have || (!!r->get("count") == !!r->get("step"))) {
    v.problem(range.source(), axis.origin,
              !have ? "needs from and to" : "needs exactly one of count and step",
              "{ from, to, count | step, log }");
    return false;
  }
  if (log && !(from > 0 && to > 0)) {
    v.problem(range.source(), axis.origin, "log = true with a bound <= 0",
              "from and to > 0 for a log range");
    return false;
  }
  if (r->get("step")) {
    const double span = log ? std::log10(to / from) : to - from;
    const double n = std::floor(std::abs(span) / step + 1e-9) + 1;
    if (n > static_cast<double>(kMaxVariants)) {
      v.problem(range.source(), axis.origin, "gives " + format_number(n) + " values",
                "at most " + std::to_string(kMaxVariants));
      return false;
    }
    count = static_cast<long>(n);
    if (count > 1)
      to = log ? from * std::pow(10.0, std::copysign((count - 1) * step, span))
               : from + std::copysign((count - 1) * step, span);
  }
  for (long k = 0; k < count; ++k) {
    const double f = count == 1 ? 0.0 : static_cast<double>(k) / (count - 1);
    axis.values.push_back(log ? from * std::pow(to / from, f) : from + f * (to - from));
  }
  return true;
}

// One [[grid]] table (at `path`, "grid[i]"): its key and its values or range.
std::optional<GridAxis> read_grid_axis(Validator& v, const toml::node& item,
                                       const std::string& path) {
  const toml::table* t = item.as_table();
  if (!t) {
    v.problem(item.source(), path, "is not a table", "[[grid]] with key and values");
    return std::nullopt;
  }
  v.reject_unknown_keys(*t, path, {"key", "values", "range"});
  GridAxis axis;
  v.string(*t, path, "key", axis.key, "a job key by its dotted path, e.g. \"controller.c1\"");
  if (!t->get("key") || !dotted_name(axis.key)) {
    v.problem(t->get("key") ? t->get("key")->source() : t->source(), path + ".key",
              t->get("key") ? "got \"" + axis.key + "\"" : std::string("is missing"),
              "a job key by its dotted path (at most " + std::to_string(kMaxTomlNesting) +
                  " parts), e.g. \"controller.c1\"");
    return std::nullopt;
  }
  const toml::node* values = t->get("values");
  const toml::node* range = t->get("range");
  if (!!values == !!range) {
    v.problem(t->source(), path,
              values ? "has both values and range" : "has neither values nor range",
              "values = [..] or range = { from, to, count | step, log }");
    return std::nullopt;
  }
  if (values) {
    axis.origin = path + ".values";
    axis.where = values->source();
    if (!read_grid_values(v, *values, axis)) return std::nullopt;
  } else {
    axis.origin = path + ".range";
    axis.where = range->source();
    if (!read_grid_range(v, *range, axis)) return std::nullopt;
  }
  return axis;
}

void read_grid(Validator& v, const toml::table& root, Study& s) {
  const toml::node* node = root.get("grid");
  if (!node) return;
  const toml::array* arr = node->as_array();
  if (!arr) {
    v.problem(node->source(), "grid", std::string("got ") + type_name(node->type()),
              "an array of tables ([[grid]] with key and values or range)");
    return;
  }
  for (std::size_t i = 0; i < arr->size(); ++i) {
    if (auto axis = read_grid_axis(v, *arr->get(i), "grid[" + std::to_string(i) + "]"))
      s.grid.push_back(std::move(*axis));
  }
}

// The distributions a random axis names, each checked and the last kept in `axis`: how many it
// names, or a negative number when one was reported.
int read_distribution(Validator& v, const toml::table& t, RandomAxis& axis) {
  int kinds = 0;
  for (auto [d, name] : EnumNames<Distribution>::names) {
    const toml::node* p = t.get(name);
    if (!p) continue;
    ++kinds;
    axis.distribution = d;
    const toml::array* pair = p->as_array();
    const auto a = pair && pair->size() == 2 ? finite_number(*pair->get(0)) : std::nullopt;
    const auto b = pair && pair->size() == 2 ? finite_number(*pair->get(1)) : std::nullopt;
    const bool ok =
        a && b &&
        (d == Distribution::uniform ? *a < *b : *b > 0 && (d == Distribution::normal || *a > 0));
    if (!ok) {
      v.problem(p->source(), axis.origin + "." + name, "got " + pair_text(p),
                d == Distribution::uniform  ? "[lo, hi] with lo < hi"
                : d == Distribution::normal ? "[mean, sd] with sd > 0"
                                            : "[median, sd] with median > 0 and sd > 0");
      kinds = -10;
      continue;
    }
    axis.a = *a;
    axis.b = *b;
  }
  return kinds;
}

// random.vary."KEY" = { uniform | normal | lognormal = [a, b], min, max }.
std::optional<RandomAxis> read_random_axis(Validator& v, std::string_view key,
                                           const toml::node& node) {
  RandomAxis axis;
  axis.key = std::string(key);
  axis.origin = "random.vary.\"" + axis.key + "\"";
  axis.where = node.source();
  const toml::table* t = node.as_table();
  const std::string accepted =
      "{ uniform = [lo, hi] | normal = [mean, sd] | lognormal = [median, sd of the log], "
      "min, max }";
  if (!dotted_name(axis.key) || !t) {
    v.problem(node.source(), axis.origin,
              !t ? std::string("is not a table") : "is not a job key by its dotted path", accepted);
    return std::nullopt;
  }
  v.reject_unknown_keys(*t, axis.origin, {"uniform", "normal", "lognormal", "min", "max"});
  const int kinds = read_distribution(v, *t, axis);
  const bool unknown = std::any_of(t->begin(), t->end(), [](const auto& kv) {
    const std::string_view k = kv.first.str();
    return k != "uniform" && k != "normal" && k != "lognormal" && k != "min" && k != "max";
  });
  if (kinds != 1) {
    if (kinds >= 0 && !unknown)
      v.problem(node.source(), axis.origin, kinds == 0 ? "names no distribution" : "names several",
                accepted);
    return std::nullopt;
  }
  for (const char* bound : {"min", "max"}) {
    double x = 0;
    if (t->get(bound) && v.number(*t, axis.origin, bound, x, {-1e300, 1e300}))
      (std::string(bound) == "min" ? axis.min : axis.max) = x;
  }
  const double lo = axis.min.value_or(-INFINITY), hi = axis.max.value_or(INFINITY);
  if (!(lo < hi) ||
      (axis.distribution == Distribution::uniform &&
       !(std::max(lo, axis.a) < std::min(hi, axis.b))) ||
      (axis.distribution == Distribution::lognormal && axis.min && *axis.min <= 0)) {
    v.problem(node.source(), axis.origin, "min and max leave nothing to sample",
              "min < max, overlapping the distribution (lognormal: min > 0)");
    return std::nullopt;
  }
  // The tail sampler works in log space, where a truncation 1e150 standard deviations out is the
  // first that does not fit a double (its log-probability overflows).
  if (axis.distribution != Distribution::uniform) {
    const bool log = axis.distribution == Distribution::lognormal;
    const double mu = log ? std::log(axis.a) : axis.a;
    auto sds = [&](double x) { return ((log ? std::log(x) : x) - mu) / axis.b; };
    constexpr double kFarthest = 1e150;
    if ((axis.min && sds(*axis.min) > kFarthest) || (axis.max && sds(*axis.max) < -kFarthest)) {
      v.problem(node.source(), axis.origin,
                "min and max lie more than 1e150 standard deviations from the distribution's "
                "centre, beyond what can be drawn",
                "min and max within 1e150 standard deviations of the centre");
      return std::nullopt;
    }
  }
  return axis;
}

void read_random(Validator& v, const toml::table& root, Study& s) {
  const toml::table* r = v.table(root, "", "random");
  if (!r) return;
  v.reject_unknown_keys(*r, "random", {"samples", "seed", "method", "vary"});
  long seed = static_cast<long>(s.seed);
  if (!r->get("samples")) {
    v.problem(r->source(), "random.samples", "is missing", "an integer from 1 to 1000000");
  }
  v.integer(*r, "random", "samples", s.samples, 1, static_cast<long>(kMaxVariants));
  v.integer(*r, "random", "seed", seed, kSeeds);
  s.seed = static_cast<std::uint64_t>(seed);
  v.choice(*r, "random", "method", s.method);
  const toml::table* vary = v.table(*r, "random", "vary");
  if (!vary || vary->empty()) {
    v.problem(vary ? vary->source() : r->source(), "random.vary", "has no axis",
              "a table of job keys, each { uniform | normal | lognormal = [a, b], min, max }");
    return;
  }
  for (const auto& [key, node] : *vary) {
    if (auto axis = read_random_axis(v, key.str(), node)) s.random.push_back(std::move(*axis));
  }
}

// video_for = ["worst:METRIC", "best:METRIC", INDEX]: a variant index is checked against the
// count once the axes are known.
void read_video_for(Validator& v, const toml::table& root, Study& s) {
  const toml::node* node = root.get("video_for");
  if (!node) return;
  const std::string accepted =
      "an array of variant indices and \"best:METRIC\" or \"worst:METRIC\" (at most 100)";
  const toml::array* arr = node->as_array();
  if (!arr || arr->size() > 100) {
    v.problem(node->source(), "video_for",
              arr ? "names " + std::to_string(arr->size()) + " videos" : "is not an array",
              accepted);
    return;
  }
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& item = *arr->get(i);
    const std::string path = "video_for[" + std::to_string(i) + "]";
    VideoPick pick;
    if (auto n = item.as_integer()) {
      if (n->get() < 0 || n->get() >= static_cast<std::int64_t>(kMaxVariants)) {
        v.problem(item.source(), path, "got " + std::to_string(n->get()),
                  "a variant index from 0 to the variant count - 1");
        continue;
      }
      pick.index = static_cast<std::size_t>(n->get());
      pick.text = std::to_string(n->get());
    } else if (auto t = item.as_string()) {
      pick.text = t->get();
      const std::size_t colon = pick.text.find(':');
      const std::string kind = pick.text.substr(0, colon);
      pick.metric = colon == std::string::npos ? "" : pick.text.substr(colon + 1);
      if ((kind != "best" && kind != "worst") || !dotted_name(pick.metric)) {
        v.problem(item.source(), path, "got \"" + pick.text + "\"", accepted);
        continue;
      }
      pick.kind = kind == "best" ? VideoPick::Kind::best : VideoPick::Kind::worst;
    } else {
      v.problem(item.source(), path, std::string("got ") + type_name(item.type()), accepted);
      continue;
    }
    s.video_for.push_back(pick);
  }
}

// name: it names the study's folder (the rule is a job's name's).
void read_study_name(Validator& v, const toml::table& root, Study& s) {
  if (!root.get("name")) {
    v.problem(root.source(), "name", "is missing", name_rule("the study's folder"));
    return;
  }
  read_name(v, root, s.name, "the study's folder");
}

// base: the base job, relative to the study file, read without following a link; without it
// the embedded paper job.
void read_base(Validator& v, const toml::table& root, const std::filesystem::path& path, Study& s) {
  std::string base;
  v.string(root, "", "base", base, "a job file's path, relative to this file");
  if (!base.empty()) {
    const std::filesystem::path file = path.parent_path() / base;
    auto bytes = read_whole_file(file, /*follow_links=*/false, kMaxJobFileBytes);
    if (!bytes) {
      v.problem(root.get("base")->source(), "base", bytes.error(), "a readable job file");
      return;
    }
    // The base is parsed as a job file is (the depth guard, then toml++), its problems in its
    // own FILE:LINE:COL: the variants' texts are made from it.
    Validator base_file(file.string());
    if (!base_file.parse(*bytes)) {
      for (std::string& p : base_file.problems()) v.problems().push_back(std::move(p));
      return;
    }
    s.base_source = file.string();
    s.base_text = *bytes;
  } else {
    s.base_source = default_job_source();
    s.base_text = std::string(default_job_text());
  }
}

// outputs: "metrics" (always) and what `boomsim run` writes, as a job's outputs.
void read_outputs(Validator& v, const toml::table& root, Study& s) {
  std::vector<std::string> accepted_outputs = {"metrics"};
  for (Output o : kEveryOutput) accepted_outputs.emplace_back(to_string(o));
  s.outputs = {"metrics"};
  const toml::node* o = root.get("outputs");
  if (!o) return;
  if (const auto names = distinct_names(*o, accepted_outputs)) {
    const std::set<std::string> sorted(names->begin(), names->end());
    s.outputs.assign(sorted.begin(), sorted.end());
  } else {
    v.problem(o->source(), "outputs", "got values outside the list, or one twice",
              "distinct values of \"metrics\", " + enum_name_list<Output>());
  }
}

// metrics: the summary's columns, metrics.json paths.
void read_metrics(Validator& v, const toml::table& root, Study& s) {
  s.metrics = default_study_metrics();
  const toml::node* m = root.get("metrics");
  if (!m) return;
  const toml::array* arr = m->as_array();
  std::vector<std::string> list;
  bool ok = arr && !arr->empty();
  for (std::size_t i = 0; ok && i < arr->size(); ++i) {
    auto item = arr->get(i)->as_string();
    ok = item && dotted_name(item->get());
    if (ok) list.push_back(item->get());
  }
  if (!ok) {
    v.problem(m->source(), "metrics", "is not a non-empty array of metric paths",
              "metrics.json paths such as \"settling_time.theta2\"");
  } else {
    s.metrics = list;
  }
}

// What holds across the axes: random has an axis it can use, each job key is on one axis, the
// variants and the draws are within their bounds, video_for's indices name variants.
void check_axes(Validator& v, const toml::table& root, const Study& s) {
  if (root.get("random") && s.random.empty() && v.ok()) {
    v.problem(root.get("random")->source(), "random", "has no usable axis", "random.vary");
  }
  // One key, one axis.
  std::set<std::string> keys;
  for (const GridAxis& a : s.grid)
    if (!keys.insert(a.key).second)
      v.problem(a.where, a.origin, "sets " + a.key + " as an axis before it does",
                "each job key on one axis");
  for (const RandomAxis& a : s.random)
    if (!keys.insert(a.key).second)
      v.problem(a.where, a.origin, "sets " + a.key + " as an axis before it does",
                "each job key on one axis");
  double count = s.samples > 0 ? static_cast<double>(s.samples) : 1.0;
  for (const GridAxis& a : s.grid) count *= static_cast<double>(a.values.size());
  if (count > static_cast<double>(kMaxVariants)) {
    v.problem(root.source(), "(variants)", "the axes give " + format_number(count) + " variants",
              "at most " + std::to_string(kMaxVariants));
  }
  if (static_cast<double>(s.samples) * static_cast<double>(s.random.size()) > kMaxDraws) {
    v.problem(root.get("random")->source(), "random",
              "asks for " + std::to_string(s.samples) + " samples of " +
                  std::to_string(s.random.size()) + " axes",
              "at most " + format_number(kMaxDraws) + " draws (samples x axes)");
  }
  const bool counted = v.ok();  // the variant count is known
  for (std::size_t i = 0; counted && i < s.video_for.size(); ++i) {
    if (s.video_for[i].kind == VideoPick::Kind::index && s.video_for[i].index >= s.variant_count())
      v.problem(root.get("video_for")->as_array()->get(i)->source(),
                "video_for[" + std::to_string(i) + "]",
                "names variant " + std::to_string(s.video_for[i].index) + " of " +
                    std::to_string(s.variant_count()),
                "a variant index from 0 to " + std::to_string(s.variant_count() - 1));
  }
}

// The base with the overrides, without the axes, must be a job: false when it is not (each of
// its problems reported at [job], or at base without overrides).
bool check_base_job(Validator& v, const toml::table& root, const Study& s) {
  Study plain = s;
  plain.grid.clear();
  plain.random.clear();
  plain.samples = 0;
  plain.draws.clear();
  auto job = variant_job(plain, 0);
  if (job) return true;
  const toml::node* j = root.get("job");
  for (const std::string& p : job.error().problems) {
    const std::size_t at = p.find(": ");
    v.problem(j ? j->source() : root.source(), j ? "job" : "base",
              "the base job" + std::string(j ? " with these overrides" : "") +
                  " is not valid: " + (at == std::string::npos ? p : p.substr(at + 2)));
  }
  return false;
}

// An axis at one of its values, in the first variant that has it.
struct AxisValue {
  std::size_t variant;
  const std::string& origin;
  const toml::source_region& where;
  const std::string& key;
  double value;
};

// One problem of the variant (as the job parser words it: "variant N:L:C: KEY: what; accepted:
// ..."), reported at the axis value that made it; false when it is about another axis's key,
// which is that axis's to report (at its own value).
bool report_variant_problem(Validator& v, const std::set<std::string>& axis_keys,
                            const AxisValue& at, const std::string& p) {
  const std::size_t colon = p.find(": ");
  const std::string rest = colon == std::string::npos ? p : p.substr(colon + 2);
  const std::string problem_key = rest.substr(0, rest.find(": "));
  if (problem_key != at.key && axis_keys.count(problem_key)) return false;
  const std::size_t accepted = rest.find("; accepted: ");
  const std::string sets =
      "variant " + std::to_string(at.variant) + " sets " + at.key + " = " + format_number(at.value);
  if (problem_key == at.key && accepted != std::string::npos) {
    // "KEY: got -5" repeats the value: the variant says it; anything else is kept.
    const std::string what = rest.substr(problem_key.size() + 2, accepted - problem_key.size() - 2);
    v.problem(at.where, at.origin, what.rfind("got ", 0) == 0 ? sets : sets + ": " + what,
              rest.substr(accepted + 12));
  } else {
    v.problem(at.where, at.origin, sets + ", and then " + rest);
  }
  return true;
}

// The variant of `at` as a job: false when it reported a problem.
bool check_variant(Validator& v, const Study& s, const std::set<std::string>& axis_keys,
                   const AxisValue& at) {
  auto job = variant_job(s, at.variant);
  if (job) return true;
  bool reported = false;
  for (const std::string& p : job.error().problems)
    reported = report_variant_problem(v, axis_keys, at, p) || reported;
  return !reported;
}

// The values of a grid axis that are checked: every one of an axis of up to kMaxCheckedValues;
// of a longer one its extremes and values spread evenly between (a variant that is still invalid
// fails when it is built).
std::vector<std::size_t> checked_values(const std::vector<double>& values) {
  std::vector<std::size_t> which;
  if (values.size() <= kMaxCheckedValues) {
    for (std::size_t j = 0; j < values.size(); ++j) which.push_back(j);
  } else {
    which.push_back(std::min_element(values.begin(), values.end()) - values.begin());
    which.push_back(std::max_element(values.begin(), values.end()) - values.begin());
    for (std::size_t j = 0; j < kMaxCheckedValues; ++j)
      which.push_back(j * (values.size() - 1) / (kMaxCheckedValues - 1));
  }
  return which;
}

// Each axis value in the first variant that has it (every grid value; a random axis's smallest
// and largest draws), one problem an axis.
void check_axis_values(Validator& v, const Study& s) {
  std::set<std::string> axis_keys;
  for (const GridAxis& a : s.grid) axis_keys.insert(a.key);
  for (const RandomAxis& a : s.random) axis_keys.insert(a.key);
  std::size_t stride = s.samples > 0 ? static_cast<std::size_t>(s.samples) : 1;
  for (std::size_t k = s.grid.size(); k-- > 0;) {
    const GridAxis& a = s.grid[k];
    for (std::size_t j : checked_values(a.values)) {
      if (!check_variant(v, s, axis_keys, {j * stride, a.origin, a.where, a.key, a.values[j]}))
        break;  // one problem an axis
    }
    stride *= a.values.size();
  }
  for (std::size_t d = 0; d < s.random.size(); ++d) {
    const RandomAxis& a = s.random[d];
    const auto& x = s.draws[d];
    const auto lo = static_cast<std::size_t>(std::min_element(x.begin(), x.end()) - x.begin());
    const auto hi = static_cast<std::size_t>(std::max_element(x.begin(), x.end()) - x.begin());
    if (check_variant(v, s, axis_keys, {lo, a.origin, a.where, a.key, x[lo]}))
      check_variant(v, s, axis_keys, {hi, a.origin, a.where, a.key, x[hi]});
  }
}

}  // namespace

const std::vector<std::string>& default_study_metrics() {
  static const std::vector<std::string> m = {"settling_time.theta2",
                                             "max_abs_after_settle.platform", "final.platform",
                                             "peak_joint_torque.Q1", "peak_joint_torque.Q2"};
  return m;
}

std::string resolved_study_toml(const Study& study) {
  toml::table root;
  root.insert("name", study.name);
  root.insert("base", "base.toml");
  toml::array outputs, metrics, videos;
  for (const std::string& o : study.outputs) outputs.push_back(o);
  for (const std::string& m : study.metrics) metrics.push_back(m);
  for (const VideoPick& p : study.video_for) {
    if (p.kind == VideoPick::Kind::index)
      videos.push_back(static_cast<std::int64_t>(p.index));
    else
      videos.push_back(p.text);
  }
  root.insert("outputs", outputs);
  root.insert("metrics", metrics);
  if (!videos.empty()) root.insert("video_for", videos);
  if (!study.overrides.empty()) root.insert("job", study.overrides);
  toml::array grid;
  for (const GridAxis& a : study.grid) {
    toml::array values;
    for (double x : a.values) values.push_back(x);
    grid.push_back(toml::table{{"key", a.key}, {"values", values}});
  }
  if (!grid.empty()) root.insert("grid", grid);
  if (!study.random.empty()) {
    toml::table vary;
    for (const RandomAxis& a : study.random) {
      toml::table d;
      d.insert(to_string(a.distribution), toml::array{a.a, a.b});
      if (a.min) d.insert("min", *a.min);
      if (a.max) d.insert("max", *a.max);
      vary.insert(a.key, d);
    }
    root.insert("random", toml::table{{"samples", static_cast<std::int64_t>(study.samples)},
                                      {"seed", static_cast<std::int64_t>(study.seed)},
                                      {"method", to_string(study.method)},
                                      {"vary", vary}});
  }
  std::ostringstream out;
  out << root << "\n";
  return out.str();
}

// A controller plug-in's library, relative to the base job that names it (or to it, in the
// overrides), made absolute in the overrides: the resolved study's copy of the base lies in the
// study folder, and a Slurm task runs wherever it is started.
namespace {
void pin_plugin_library(Study& s) {
  if (s.base_source == default_job_source()) return;
  toml::table base;
  try {
    base = toml::parse(s.base_text);
  } catch (const toml::parse_error&) {
    return;  // read_base reported it
  }
  const toml::node* library = s.overrides.at_path("controller.library").node();
  if (!library) library = base.at_path("controller.library").node();
  const auto* text = library ? library->as_string() : nullptr;
  if (!text || std::filesystem::path(text->get()).is_absolute()) return;
  const std::filesystem::path folder = std::filesystem::absolute(s.base_source).parent_path();
  if (!s.overrides.contains("controller")) s.overrides.insert("controller", toml::table{});
  if (toml::table* controller = s.overrides["controller"].as_table())
    controller->insert_or_assign("library", (folder / text->get()).lexically_normal().string());
}
}  // namespace

tl::expected<Study, JobError> parse_study(
    std::string_view text, const std::filesystem::path& path,
    const std::optional<std::vector<std::filesystem::path>>& plugin_dirs) {
  Validator v(path.string());
  const std::optional<toml::table> parsed = v.parse(text, kMaxJobFileBytes);
  if (!parsed) return tl::unexpected(JobError{std::move(v.problems())});
  const toml::table& root = *parsed;
  Study s;
  s.source = path.string();
  s.plugin_dirs = plugin_dirs;
  v.reject_unknown_keys(
      root, "", {"name", "base", "outputs", "metrics", "video_for", "job", "grid", "random"});
  read_study_name(v, root, s);
  read_base(v, root, path, s);
  read_outputs(v, root, s);
  read_metrics(v, root, s);
  if (const toml::table* job = v.table(root, "", "job")) s.overrides = *job;
  pin_plugin_library(s);
  read_grid(v, root, s);
  read_random(v, root, s);
  read_video_for(v, root, s);
  check_axes(v, root, s);
  if (!v.ok()) return tl::unexpected(JobError{std::move(v.problems())});
  s.draws = draw_samples(s);
  // The base with the overrides must be a job; then each axis value.
  if (!check_base_job(v, root, s)) return tl::unexpected(JobError{std::move(v.problems())});
  check_axis_values(v, s);
  if (!v.ok()) return tl::unexpected(JobError{std::move(v.problems())});
  return s;
}

}  // namespace boomsim::server
