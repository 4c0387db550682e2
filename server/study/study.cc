// Study files through the one Validator; variants as job texts parsed by the job parser, so a
// variant is exactly what `boomsim run` of that text would be.
#include "server/study/study.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <sstream>

#include "server/job/job_file.h"
#include "server/base/number_format.h"
#include "server/job/validator.h"
#include "server/base/atomic_file.h"

namespace boomsim::server {
namespace {

// Random draws a study may hold (samples x random axes), and the values of one grid axis
// validated one by one before anything runs.
constexpr double kMaxDraws = 1e7;
constexpr std::size_t kMaxCheckedValues = 1000;

// Uniform on [0, 1) from the top 53 bits (the standard fixes mt19937_64's output).
double unit(std::mt19937_64& g) {
  return static_cast<double>(g() >> 11) * 0x1p-53;
}

// Uniform on [0, n) without modulo bias.
std::uint64_t below(std::mt19937_64& g, std::uint64_t n) {
  const std::uint64_t limit =
      std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t x;
  do x = g();
  while (x >= limit);
  return x % n;
}

double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::numbers::sqrt2);
}

// u in [0, 1) to the axis's distribution, truncated to [min, max] exactly.
double from_unit(const RandomAxis& a, double u) {
  switch (a.distribution) {
    case Distribution::uniform: {
      const double lo = std::max(a.a, a.min.value_or(a.a)), hi = std::min(a.b, a.max.value_or(a.b));
      return lo + u * (hi - lo);
    }
    case Distribution::normal:
    case Distribution::lognormal: {
      const bool log = a.distribution == Distribution::lognormal;
      const double mu = log ? std::log(a.a) : a.a, sd = a.b;
      const auto z = [&](double x) { return ((log ? std::log(x) : x) - mu) / sd; };
      const double lo = a.min ? normal_cdf(z(*a.min)) : 0.0,
                   hi = a.max ? normal_cdf(z(*a.max)) : 1.0;
      const double p = std::clamp(lo + u * (hi - lo), 1e-300, 1 - 1e-16);
      const double x = mu + sd * inverse_normal_cdf(p);
      return log ? std::exp(x) : x;
    }
  }
  return 0;
}

std::vector<std::vector<double>> draw(const Study& s) {
  std::vector<std::vector<double>> out;
  const auto n = static_cast<std::size_t>(s.samples);
  for (std::size_t d = 0; d < s.random.size(); ++d) {
    // One stream per axis: an axis's values do not change when another is added after it.
    std::seed_seq seq{static_cast<std::uint32_t>(s.seed), static_cast<std::uint32_t>(s.seed >> 32),
                      static_cast<std::uint32_t>(d)};
    std::mt19937_64 g(seq);
    std::vector<double> u(n);
    if (s.method == SamplingMethod::latin_hypercube) {
      std::vector<std::size_t> strata(n);
      for (std::size_t i = 0; i < n; ++i) strata[i] = i;
      for (std::size_t i = n; i > 1; --i) std::swap(strata[i - 1], strata[below(g, i)]);
      for (std::size_t i = 0; i < n; ++i) u[i] = (static_cast<double>(strata[i]) + unit(g)) / n;
    } else {
      for (double& x : u) x = unit(g);
    }
    std::vector<double> values(n);
    for (std::size_t i = 0; i < n; ++i) values[i] = from_unit(s.random[d], u[i]);
    out.push_back(std::move(values));
  }
  return out;
}

void merge(toml::table& into, const toml::table& from) {
  for (const auto& [key, node] : from) {
    toml::node* there = into.get(key.str());
    if (there && there->is_table() && node.is_table()) {
      merge(*there->as_table(), *node.as_table());
    } else {
      into.insert_or_assign(key.str(), node);
    }
  }
}

void set_path(toml::table& t, std::string_view dotted, double value) {
  const std::size_t dot = dotted.find('.');
  const std::string head(dotted.substr(0, dot));
  if (dot == std::string_view::npos) {
    if (std::abs(value) < 9e15 && value == std::floor(value))
      t.insert_or_assign(head, static_cast<std::int64_t>(value));
    else
      t.insert_or_assign(head, value);
    return;
  }
  toml::node* next = t.get(head);
  if (!next || !next->is_table()) {
    t.insert_or_assign(head, toml::table{});
    next = t.get(head);
  }
  set_path(*next->as_table(), dotted.substr(dot + 1), value);
}

bool dotted_name(std::string_view s) {
  if (s.empty() || s.front() == '.' || s.back() == '.' || s.find("..") != std::string_view::npos)
    return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
  });
}

std::optional<double> finite_number(const toml::node& n) {
  if (auto f = n.as_floating_point(); f && std::isfinite(f->get())) return f->get();
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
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
    const std::string path = "grid[" + std::to_string(i) + "]";
    const toml::table* t = arr->get(i)->as_table();
    if (!t) {
      v.problem(arr->get(i)->source(), path, "is not a table", "[[grid]] with key and values");
      continue;
    }
    v.reject_unknown_keys(*t, path, {"key", "values", "range"});
    GridAxis axis;
    v.string(*t, path, "key", axis.key, "a job key by its dotted path, e.g. \"controller.c1\"");
    if (!t->get("key") || !dotted_name(axis.key)) {
      v.problem(t->get("key") ? t->get("key")->source() : t->source(), path + ".key",
                t->get("key") ? "got \"" + axis.key + "\"" : std::string("is missing"),
                "a job key by its dotted path, e.g. \"controller.c1\"");
      continue;
    }
    const toml::node* values = t->get("values");
    const toml::node* range = t->get("range");
    if (!!values == !!range) {
      v.problem(t->source(), path,
                values ? "has both values and range" : "has neither values nor range",
                "values = [..] or range = { from, to, count | step, log }");
      continue;
    }
    if (values) {
      axis.origin = path + ".values";
      axis.where = values->source();
      const toml::array* list = values->as_array();
      if (!list || list->empty()) {
        v.problem(values->source(), axis.origin, list ? "is empty" : "is not an array",
                  "a non-empty array of numbers");
        continue;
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
      if (!ok) continue;
    } else {
      axis.origin = path + ".range";
      axis.where = range->source();
      const toml::table* r = range->as_table();
      if (!r) {
        v.problem(range->source(), axis.origin, "is not a table",
                  "{ from, to, count | step, log }");
        continue;
      }
      v.reject_unknown_keys(*r, axis.origin, {"from", "to", "count", "step", "log"});
      double from = 0, to = 0, step = 0;
      long count = 0;
      bool log = false;
      const bool have = r->get("from") && r->get("to");
      v.number(*r, axis.origin, "from", from, {-1e300, 1e300});
      v.number(*r, axis.origin, "to", to, {-1e300, 1e300});
      v.integer(*r, axis.origin, "count", count, 1, static_cast<long>(kMaxVariants));
      v.number(*r, axis.origin, "step", step, {0, 1e300, true});
      v.boolean(*r, axis.origin, "log", log);
      if (!have || (!!r->get("count") == !!r->get("step"))) {
        v.problem(range->source(), axis.origin,
                  !have ? "needs from and to" : "needs exactly one of count and step",
                  "{ from, to, count | step, log }");
        continue;
      }
      if (log && !(from > 0 && to > 0)) {
        v.problem(range->source(), axis.origin, "log = true with a bound <= 0",
                  "from and to > 0 for a log range");
        continue;
      }
      if (r->get("step")) {
        const double span = log ? std::log10(to / from) : to - from;
        const double n = std::floor(std::abs(span) / step + 1e-9) + 1;
        if (n > static_cast<double>(kMaxVariants)) {
          v.problem(range->source(), axis.origin, "gives " + format_number(n) + " values",
                    "at most " + std::to_string(kMaxVariants));
          continue;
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
    }
    s.grid.push_back(std::move(axis));
  }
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
  v.integer(*r, "random", "seed", seed, 0, std::numeric_limits<long>::max());
  s.seed = static_cast<std::uint64_t>(seed);
  v.choice(*r, "random", "method", s.method);
  const toml::table* vary = v.table(*r, "random", "vary");
  if (!vary || vary->empty()) {
    v.problem(vary ? vary->source() : r->source(), "random.vary", "has no axis",
              "a table of job keys, each { uniform | normal | lognormal = [a, b], min, max }");
    return;
  }
  for (const auto& [key, node] : *vary) {
    RandomAxis axis;
    axis.key = std::string(key.str());
    axis.origin = "random.vary.\"" + axis.key + "\"";
    axis.where = node.source();
    const toml::table* t = node.as_table();
    const std::string accepted =
        "{ uniform = [lo, hi] | normal = [mean, sd] | lognormal = [median, sd of the log], "
        "min, max }";
    if (!dotted_name(axis.key) || !t) {
      v.problem(node.source(), axis.origin,
                !t ? std::string("is not a table") : "is not a job key by its dotted path",
                accepted);
      continue;
    }
    v.reject_unknown_keys(*t, axis.origin, {"uniform", "normal", "lognormal", "min", "max"});
    int kinds = 0;
    for (auto [d, name] : EnumNames<Distribution>::names) {
      const toml::node* p = t->get(name);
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
        v.problem(p->source(), axis.origin + "." + name,
                  "got " + std::string(pair ? "an array of " + std::to_string(pair->size())
                                            : type_name(p->type())),
                  d == Distribution::uniform  ? "[lo, hi] with lo < hi"
                  : d == Distribution::normal ? "[mean, sd] with sd > 0"
                                              : "[median, sd] with median > 0 and sd > 0");
        kinds = -10;
        continue;
      }
      axis.a = *a;
      axis.b = *b;
    }
    const bool unknown = std::any_of(t->begin(), t->end(), [](const auto& kv) {
      const std::string_view k = kv.first.str();
      return k != "uniform" && k != "normal" && k != "lognormal" && k != "min" && k != "max";
    });
    if (kinds != 1) {
      if (kinds >= 0 && !unknown)
        v.problem(node.source(), axis.origin,
                  kinds == 0 ? "names no distribution" : "names several", accepted);
      continue;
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
      continue;
    }
    s.random.push_back(std::move(axis));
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

}  // namespace

double inverse_normal_cdf(double p) {
  // Acklam's coefficients.
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - 0.02425) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  // One Halley step on Φ(x) − p.
  const double e = normal_cdf(x) - p;
  const double u = e * std::sqrt(2 * std::numbers::pi) * std::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

const std::vector<std::string>& default_study_metrics() {
  static const std::vector<std::string> m = {"settling_time.theta2",
                                             "max_abs_after_settle.platform", "final.platform",
                                             "peak_joint_torque.Q1", "peak_joint_torque.Q2"};
  return m;
}

std::size_t Study::variant_count() const {
  std::size_t n = samples > 0 ? static_cast<std::size_t>(samples) : 1;
  for (const GridAxis& a : grid) n *= a.values.size();
  return n;
}

std::vector<std::pair<std::string, double>> Study::values(std::size_t i) const {
  const std::size_t per_point = samples > 0 ? static_cast<std::size_t>(samples) : 1;
  std::size_t point = i / per_point;
  const std::size_t sample = i % per_point;
  std::vector<std::pair<std::string, double>> out(grid.size());
  for (std::size_t k = grid.size(); k-- > 0;) {
    out[k] = {grid[k].key, grid[k].values[point % grid[k].values.size()]};
    point /= grid[k].values.size();
  }
  for (std::size_t d = 0; d < random.size(); ++d) out.push_back({random[d].key, draws[d][sample]});
  return out;
}

std::string Study::variant_text(std::size_t i) const {
  toml::table job = toml::parse(base_text);
  merge(job, overrides);
  for (const auto& [key, value] : values(i)) set_path(job, key, value);
  std::ostringstream out;
  out << job << "\n";
  return out.str();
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

tl::expected<Job, JobError> variant_job(const Study& study, std::size_t i) {
  return parse_job(study.variant_text(i), "variant " + std::to_string(i));
}

tl::expected<Study, JobError> parse_study(std::string_view text,
                                          const std::filesystem::path& path) {
  Validator v(path.string());
  const std::optional<toml::table> parsed = v.parse(text, kMaxJobFileBytes);
  if (!parsed) return tl::unexpected(JobError{std::move(v.problems())});
  const toml::table& root = *parsed;
  Study s;
  s.source = path.string();
  v.reject_unknown_keys(
      root, "", {"name", "base", "outputs", "metrics", "video_for", "job", "grid", "random"});
  const std::string name_rule =
      "a string of 1 to 64 letters, digits, '-', '_' or '.', not starting with '.' or '-' (it "
      "names the study's folder)";
  v.string(root, "", "name", s.name, name_rule);
  if (!root.get("name") || !valid_name(s.name))
    v.problem(root.get("name") ? root.get("name")->source() : root.source(), "name",
              root.get("name") ? "got \"" + s.name + "\"" : std::string("is missing"), name_rule);
  // The base job, relative to the study file; read without following a link.
  std::string base;
  v.string(root, "", "base", base, "a job file's path, relative to this file");
  if (!base.empty()) {
    const std::filesystem::path file = path.parent_path() / base;
    auto bytes = read_whole_file(file, /*follow_links=*/false, kMaxJobFileBytes);
    if (!bytes) {
      v.problem(root.get("base")->source(), "base", bytes.error(), "a readable job file");
    } else {
      s.base_source = file.string();
      s.base_text = *bytes;
    }
  } else {
    s.base_source = "(embedded paper job)";
    s.base_text = std::string(default_job_text());
  }
  // outputs: "metrics" (always) and what `boomsim run` writes.
  std::vector<std::string> accepted_outputs = {"metrics"};
  for (const std::string& o : output_names()) accepted_outputs.push_back(o);
  s.outputs = {"metrics"};
  if (const toml::node* o = root.get("outputs")) {
    const toml::array* arr = o->as_array();
    std::set<std::string> seen;
    bool ok = arr != nullptr;
    for (std::size_t i = 0; arr && i < arr->size(); ++i) {
      auto item = arr->get(i)->as_string();
      ok = ok && item &&
           std::find(accepted_outputs.begin(), accepted_outputs.end(), item->get()) !=
               accepted_outputs.end() &&
           seen.insert(item->get()).second;
    }
    if (!ok) {
      v.problem(o->source(), "outputs", "got values outside the list, or one twice",
                "distinct values of \"metrics\", \"csv\", \"figures\", \"video\", \"report\"");
    } else {
      s.outputs.assign(seen.begin(), seen.end());
    }
  }
  s.metrics = default_study_metrics();
  if (const toml::node* m = root.get("metrics")) {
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
  if (const toml::table* job = v.table(root, "", "job")) s.overrides = *job;
  read_grid(v, root, s);
  read_random(v, root, s);
  read_video_for(v, root, s);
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
  if (!v.ok()) return tl::unexpected(JobError{std::move(v.problems())});
  s.draws = draw(s);

  // The base with the overrides must be a job; then each axis value, in the first variant that
  // has it (every grid value; a random axis's smallest and largest draws).
  std::vector<std::string> problems;
  std::set<std::string> axis_keys;
  for (const GridAxis& a : s.grid) axis_keys.insert(a.key);
  for (const RandomAxis& a : s.random) axis_keys.insert(a.key);
  // A problem of another axis's key is that axis's to report (at its own value).
  auto check = [&](std::size_t index, const std::string& origin, const toml::source_region& where,
                   const std::string& key, double value) {
    auto job = variant_job(s, index);
    if (job) return true;
    bool reported = false;
    for (const std::string& p : job.error().problems) {
      // "variant N:L:C: KEY: what; accepted: ...".
      const std::size_t at = p.find(": ");
      const std::string rest = at == std::string::npos ? p : p.substr(at + 2);
      const std::string problem_key = rest.substr(0, rest.find(": "));
      if (problem_key != key && axis_keys.count(problem_key)) continue;
      const std::size_t accepted = rest.find("; accepted: ");
      const std::string sets =
          "variant " + std::to_string(index) + " sets " + key + " = " + format_number(value);
      if (problem_key == key && accepted != std::string::npos) {
        // "KEY: got -5" repeats the value: the variant says it; anything else is kept.
        const std::string what =
            rest.substr(problem_key.size() + 2, accepted - problem_key.size() - 2);
        v.problem(where, origin, what.rfind("got ", 0) == 0 ? sets : sets + ": " + what,
                  rest.substr(accepted + 12));
      } else {
        v.problem(where, origin, sets + ", and then " + rest);
      }
      reported = true;
    }
    return !reported;
  };
  {
    Study plain = s;
    plain.grid.clear();
    plain.random.clear();
    plain.samples = 0;
    plain.draws.clear();
    auto job = variant_job(plain, 0);
    if (!job) {
      const toml::node* j = root.get("job");
      for (const std::string& p : job.error().problems) {
        const std::size_t at = p.find(": ");
        v.problem(j ? j->source() : root.source(), j ? "job" : "base",
                  "the base job" + std::string(j ? " with these overrides" : "") +
                      " is not valid: " + (at == std::string::npos ? p : p.substr(at + 2)));
      }
      return tl::unexpected(JobError{std::move(v.problems())});
    }
  }
  const std::size_t per_point = s.samples > 0 ? static_cast<std::size_t>(s.samples) : 1;
  std::size_t stride = per_point;
  for (std::size_t k = s.grid.size(); k-- > 0;) {
    // Every value of an axis of up to kMaxCheckedValues; of a longer one its extremes and values
    // spread evenly between (a variant that is still invalid fails when it is built).
    const std::vector<double>& values = s.grid[k].values;
    std::vector<std::size_t> which;
    if (values.size() <= kMaxCheckedValues) {
      for (std::size_t j = 0; j < values.size(); ++j) which.push_back(j);
    } else {
      which.push_back(std::min_element(values.begin(), values.end()) - values.begin());
      which.push_back(std::max_element(values.begin(), values.end()) - values.begin());
      for (std::size_t j = 0; j < kMaxCheckedValues; ++j)
        which.push_back(j * (values.size() - 1) / (kMaxCheckedValues - 1));
    }
    for (std::size_t j : which) {
      if (!check(j * stride, s.grid[k].origin, s.grid[k].where, s.grid[k].key, values[j]))
        break;  // one problem an axis
    }
    stride *= s.grid[k].values.size();
  }
  for (std::size_t d = 0; d < s.random.size(); ++d) {
    const auto& x = s.draws[d];
    const auto lo = std::min_element(x.begin(), x.end()) - x.begin();
    const auto hi = std::max_element(x.begin(), x.end()) - x.begin();
    if (check(static_cast<std::size_t>(lo), s.random[d].origin, s.random[d].where, s.random[d].key,
              x[lo]))
      check(static_cast<std::size_t>(hi), s.random[d].origin, s.random[d].where, s.random[d].key,
            x[hi]);
  }
  if (!v.ok()) return tl::unexpected(JobError{std::move(v.problems())});
  return s;
}

}  // namespace boomsim::server
