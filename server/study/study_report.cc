// The study's report and figures, from DIR/summary.json (see study_report.h).
#include "server/study/study_report.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include <nlohmann/json.hpp>

#include "render/module.h"
#include "render/study_figure_spec.h"
#include "server/base/atomic_file.h"
#include "server/base/number_format.h"
#include "server/outputs/report.h"
#include "server/outputs/report_sway.h"
#include "server/run/run.h"
#include "server/study/study_answers.h"
#include "server/study/study_heatmaps.h"
#include "server/study/study_labels.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The summary's rows as numbers: NaN where a variant has none.
struct Table {
  std::vector<std::string> keys, metrics;
  std::vector<std::string> status;
  std::vector<std::string> message;
  std::vector<std::vector<double>> values, results;
};

// summary.json as write_summary writes it: a header, then one row a line (read line by line,
// so that memory grows only by the numbers kept).
tl::expected<Table, std::string> read_table(const StudyFolder& folder) {
  const fs::path file = folder.dir / "summary.json";
  const std::string not_ours =
      file.string() + " is not this study's summary: run `boomsim study collect` first";
  if (!is_plain_file(file)) return tl::unexpected(not_ours);
  std::ifstream in(file);
  Table t;
  bool identity = false, rows = false;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == ',') line.pop_back();
    if (!rows) {
      if (line == " \"rows\": [") {
        rows = true;
        continue;
      }
      if (!line.starts_with(" \"")) continue;
      const json field = json::parse("{" + line + "}", nullptr, false);
      if (field.is_discarded()) return tl::unexpected(not_ours);
      if (field.contains("identity")) identity = field["identity"] == folder.identity;
      if (field.contains("varied") && field["varied"].is_array())
        t.keys = field["varied"].get<std::vector<std::string>>();
      if (field.contains("metrics") && field["metrics"].is_array())
        t.metrics = field["metrics"].get<std::vector<std::string>>();
      continue;
    }
    if (!line.starts_with("  {")) break;  // " ]": the rows are over
    const json row = json::parse(line, nullptr, false);
    if (row.is_discarded() || !row.is_object() || !row["values"].is_object() ||
        !row["metrics"].is_object() || !row["status"].is_string())
      return tl::unexpected(not_ours);
    t.status.push_back(row["status"]);
    t.message.push_back(row.value("message", std::string()));
    std::vector<double> v, r;
    for (const std::string& k : t.keys)
      v.push_back(row["values"].value(k, std::numeric_limits<double>::quiet_NaN()));
    for (const std::string& m : t.metrics) {
      const json& x = row["metrics"][m];
      r.push_back(x.is_number() ? x.get<double>() : NAN);
    }
    t.values.push_back(std::move(v));
    t.results.push_back(std::move(r));
  }
  if (!identity || !rows || t.status.size() != folder.study.variant_count())
    return tl::unexpected(not_ours);
  return t;
}

std::vector<double> ranks(const std::vector<double>& x) {
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> r(x.size());
  for (std::size_t k = 0; k < order.size();) {
    std::size_t e = k;
    while (e + 1 < order.size() && x[order[e + 1]] == x[order[k]]) ++e;
    const double mean = 0.5 * static_cast<double>(k + e) + 1;  // ranks from 1
    for (std::size_t j = k; j <= e; ++j) r[order[j]] = mean;
    k = e + 1;
  }
  return r;
}

std::string num(double v) {
  return std::isfinite(v) ? format_metric(v) : std::string("—");
}

}  // namespace

double spearman(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> a, b;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      a.push_back(x[i]);
      b.push_back(y[i]);
    }
  }
  if (a.size() < 3) return NAN;
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(ra.begin(), ra.end(), 0.0) / n;
  const double mb = std::accumulate(rb.begin(), rb.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  if (saa == 0 || sbb == 0) return NAN;
  return sab / std::sqrt(saa * sbb);
}

tl::expected<std::optional<std::size_t>, std::string> resolve_pick(const StudyFolder& folder,
                                                                   const VideoPick& pick) {
  if (pick.kind == VideoPick::Kind::index) return pick.index;
  auto table = read_table(folder);
  if (!table) return std::nullopt;
  // The pick's metric: among the summary's columns, else read from each variant.
  std::optional<std::size_t> best;
  double best_value = 0;
  const bool worst = pick.kind == VideoPick::Kind::worst;
  const auto column = std::find(table->metrics.begin(), table->metrics.end(), pick.metric);
  for (std::size_t i = 0; i < table->status.size(); ++i) {
    if (table->status[i] != "ok") continue;
    double v = NAN;
    if (column != table->metrics.end()) {
      v = table->results[i][static_cast<std::size_t>(column - table->metrics.begin())];
    } else {
      const auto flat = variant_metrics(folder, i);
      if (!flat) return tl::unexpected(flat.error());
      const auto it = flat->find(pick.metric);
      if (it != flat->end() && it->second.is_number()) v = it->second.get<double>();
    }
    if (!std::isfinite(v)) continue;
    if (!best || (worst ? v > best_value : v < best_value)) {
      best = i;
      best_value = v;
    }
  }
  return best;
}

tl::expected<void, std::string> render_study_videos(const StudyFolder& folder) {
  for (const VideoPick& pick : folder.study.video_for) {
    const auto picked = resolve_pick(folder, pick);
    if (!picked) return tl::unexpected(picked.error());
    const std::optional<std::size_t> i = *picked;
    if (!i) {
      std::fprintf(stderr, "study %s: video_for %s: no completed variant has a number for it\n",
                   folder.study.name.c_str(), pick.text.c_str());
      continue;
    }
    const fs::path run = folder.dir / "runs" / std::to_string(*i);
    if (is_plain_file(run / "video.mp4") && variant_state(folder, *i) == VariantState::completed)
      continue;
    std::fprintf(stderr, "study %s: video_for %s: variant %zu, run again with its video\n",
                 folder.study.name.c_str(), pick.text.c_str(), *i);
    auto r = run_variant_again(folder, *i, {Output::video});
    if (!r) return tl::unexpected(r.error());
    if (!*r)
      std::fprintf(stderr, "study %s: variant %zu failed when run with its video (see %s)\n",
                   folder.study.name.c_str(), *i, (run / "failure.json").c_str());
  }
  return {};
}

namespace {

// How many variants completed, failed, or are missing, as summary.json says.
struct StatusCounts {
  std::size_t completed = 0, failed = 0, missing = 0, envelope = 0;
};

StatusCounts count_statuses(const Table& t) {
  StatusCounts c;
  for (const std::string& s : t.status)
    (s == "ok"         ? c.completed
     : s == "FAILED"   ? c.failed
     : s == "ENVELOPE" ? c.envelope
                       : c.missing)++;
  return c;
}

// The figures drawn into DIR/figures/ by the render module, or why there are none.
struct Figures {
  std::vector<std::string> names;
  std::string note;  // "No figures: ..." without the render module
};

// The metrics the figures show: the summary's columns, then any an expectation names that the
// summary lacks (its values from the check, which read every variant's metrics.json).
Table with_expected_metrics(const Table& t, const ReportExpectations* expect) {
  Table out = t;
  if (!expect) return out;
  for (const ConditionVerdict& v : expect->check.verdicts) {
    if (std::find(out.metrics.begin(), out.metrics.end(), v.metric) != out.metrics.end()) continue;
    out.metrics.push_back(v.metric);
    for (std::size_t i = 0; i < out.results.size(); ++i)
      out.results[i].push_back(
          i < v.values.size() && v.values[i].is_number() ? v.values[i].get<double>() : NAN);
  }
  return out;
}

tl::expected<Figures, std::string> draw_figures(const StudyFolder& folder, const Table& shown,
                                                const ReportExpectations* expect) {
  const Study& study = folder.study;
  const Table t = with_expected_metrics(shown, expect);
  Figures figures;
  const fs::path dir = folder.dir / "figures";
  struct stat st {};
  if (lstat(dir.c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
    return tl::unexpected(dir.string() + " is not a folder (a link is not followed)");
  if (mkdir(dir.c_str(), 0777) != 0 && errno != EEXIST)
    return tl::unexpected(errno_text("cannot create " + dir.string()));
  auto module = render::load_render_module("the study's figures");
  if (!module) {
    figures.note = "No figures: " + module.error();
    return figures;
  }
  render::StudyFigureData data;
  data.study = study.name;
  data.keys = t.keys;
  data.grid_axes = study.grid.size();
  data.random = !study.random.empty();
  for (const GridAxis& a : study.grid) data.grid_values.push_back(a.values);
  data.metrics = t.metrics;
  for (const std::string& k : t.keys) data.key_titles.push_back(key_title(k));
  for (const std::string& m : t.metrics) {
    data.metric_titles.push_back(metric_label(m).with_unit());
    data.thresholds.emplace_back();
    if (!expect) continue;
    for (const ConditionVerdict& v : expect->check.verdicts)
      if (v.metric == m && v.condition.kind != MetricCondition::Kind::all_equal)
        data.thresholds.back().push_back(v.condition.limit);
  }
  data.heatmaps = study_heatmaps(study, t.metrics, t.results, expect ? &expect->check : nullptr);
  data.values = t.values;
  data.results = t.results;
  data.spec.canvas = {1600, 1000, 200};
  auto drawn = (*module)->draw_study_figures(data, folder_sink(dir, Durability::full));
  if (!drawn) return tl::unexpected("study figures: " + drawn.error());
  for (const render::DrawnFigure& f : *drawn) figures.names.push_back(f.name);
  return figures;
}

// The head, the title and the cards of the counts.
void write_heading(std::ostringstream& h, const StudyFolder& folder, std::size_t n,
                   const StatusCounts& c) {
  const Study& study = folder.study;
  h << "<!doctype html><html lang=en><head><meta charset=utf-8>"
    << "<meta name=viewport content=\"width=device-width, initial-scale=1\">"
    << "<title>boomsim study: " << html_escape(study.name) << "</title><style>" << report_style()
    << "</style></head><body><main>";
  h << "<h1>Study " << html_escape(study.name) << "</h1><p class=sub>" << n << " variants of "
    << html_escape(study.base_source) << "; identity " << folder.identity.substr(0, 12) << "</p>";
  h << "<div class=cards>"
    << "<div class=\"card " << (c.completed == n ? "ok" : "") << "\"><div class=k>completed</div>"
    << "<div class=v>" << c.completed << " of " << n << "</div></div>"
    << "<div class=\"card " << (c.failed ? "bad" : "") << "\"><div class=k>failed</div>"
    << "<div class=v>" << c.failed << "</div></div>"
    << "<div class=\"card " << (c.envelope ? "bad" : "")
    << "\"><div class=k>left the envelope</div>"
    << "<div class=v>" << c.envelope << "</div></div>"
    << "<div class=\"card " << (c.missing ? "bad" : "") << "\"><div class=k>missing</div>"
    << "<div class=v>" << c.missing << "</div></div></div>";
}

// Each axis: its job key, grid or random, its values or distribution.
void write_axes(std::ostringstream& h, const Study& study) {
  h << "<h2>Axes</h2><table><tr><th>job key</th><th>axis</th><th>values</th></tr>";
  for (const GridAxis& a : study.grid) {
    std::string values;
    for (std::size_t k = 0; k < a.values.size() && k < 12; ++k)
      values += (k ? ", " : "") + format_number(a.values[k]);
    if (a.values.size() > 12) values += ", ... (" + std::to_string(a.values.size()) + ")";
    h << "<tr><td>" << html_escape(a.key) << "</td><td>grid</td><td>" << values << "</td></tr>";
  }
  for (const RandomAxis& a : study.random) {
    h << "<tr><td>" << html_escape(a.key) << "</td><td>random (" << to_string(study.method) << ", "
      << study.samples << " samples, seed " << study.seed << ")</td><td>"
      << to_string(a.distribution) << " [" << format_number(a.a) << ", " << format_number(a.b)
      << "]";
    if (a.min) h << ", min " << format_number(*a.min);
    if (a.max) h << ", max " << format_number(*a.max);
    h << "</td></tr>";
  }
  h << "</table>";
}

// Who passes: per condition of the expectations file, the counts, the axis values and the cells
// of each pair of grid axes for which it holds for every value of the others, and the passing
// variants (the first 100).
void write_expectations(std::ostringstream& h, const StudyFolder& folder,
                        const ReportExpectations& expect) {
  const Study& study = folder.study;
  h << "<h2>Expectations: who passes</h2><p class=note>From " << html_escape(expect.source)
    << ", as <code>boomsim check " << html_escape(folder.dir.string()) << " --expect "
    << html_escape(expect.source)
    << "</code> says it. A variant without a result or a number fails. For every value of the "
       "other axes: the condition holds over all the variants with that value (or cell), whatever "
       "the other axes are; those cells are outlined on the heatmaps.</p>";
  for (const std::string& line : expect.check.outcome.failed)
    if (line.starts_with("variants:")) h << "<p class=bad>FAIL " << html_escape(line) << "</p>";
  for (const ConditionVerdict& v : expect.check.verdicts) {
    const MetricLabel label = metric_label(v.metric);
    h << "<h3>" << html_escape(label.with_unit()) << ": " << html_escape(v.condition.text())
      << "</h3><p class=note>" << html_escape(v.metric)
      << "</p><p class=" << (v.holds ? "ok" : "bad") << ">" << (v.holds ? "pass " : "FAIL ")
      << html_escape(v.line) << "</p><p>" << v.passing.size() << " of " << v.values.size()
      << " variants pass, " << v.failing.size() << " fail.</p>";
    const ConditionAnswer answer = condition_answer(study, v);
    if (!answer.axis_values.empty()) {
      h << "<table><tr><th>grid axis</th><th>values for which it holds for every value of the "
           "other axes</th></tr>";
      for (std::size_t k = 0; k < answer.axis_values.size(); ++k)
        h << "<tr><td>" << html_escape(study.grid[k].key) << "</td><td>"
          << values_text(answer.axis_values[k]) << "</td></tr>";
      h << "</table>";
    }
    for (const ConditionAnswer::Pair& pair : answer.pairs) {
      h << "<p><b>(" << html_escape(study.grid[pair.a].key) << ", "
        << html_escape(study.grid[pair.b].key) << ") for every " << html_escape(pair.for_every)
        << "</b>: ";
      if (pair.cells.empty()) h << "no cell";
      for (std::size_t k = 0; k < pair.cells.size(); ++k)
        h << (k ? ", " : "") << "(" << format_number(pair.cells[k].first) << ", "
          << format_number(pair.cells[k].second) << ")";
      h << "</p>";
    }
    h << "<p class=note>Passing variants" << (v.passing.size() > 100 ? " (the first 100)" : "")
      << ": ";
    if (v.passing.empty()) h << "none";
    for (std::size_t k = 0; k < v.passing.size() && k < 100; ++k) {
      const std::string idx = std::to_string(v.passing[k]);
      h << (k ? "; " : "") << "<a href=\"runs/" << idx << "/\">" << idx << "</a> ("
        << html_escape(variant_values_text(study, v.passing[k])) << ")";
    }
    h << "</p>";
  }
}

// Best and worst: the smallest and largest number of each metric.
void write_best_and_worst(std::ostringstream& h, const Table& t) {
  const std::size_t n = t.status.size();
  h << "<h2>Best and worst variant per metric</h2><p class=note>Best is the smallest value, "
       "worst the largest, over the completed variants with a number.</p>"
    << "<table><tr><th>metric</th><th>variants with a number</th><th>best</th><th>worst</th></tr>";
  for (std::size_t m = 0; m < t.metrics.size(); ++m) {
    std::optional<std::size_t> lo, hi;
    std::size_t with = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = t.results[i][m];
      if (!std::isfinite(v)) continue;
      ++with;
      if (!lo || v < t.results[*lo][m]) lo = i;
      if (!hi || v > t.results[*hi][m]) hi = i;
    }
    auto link = [&](std::optional<std::size_t> i) {
      if (!i) return std::string("<td class=na>—</td>");
      const std::string idx = std::to_string(*i);
      return "<td><a href=\"runs/" + idx + "/\">variant " + idx + "</a>: " + num(t.results[*i][m]) +
             "</td>";
    };
    h << "<tr><td>" << html_escape(t.metrics[m]) << "</td><td class=num>" << with << "</td>"
      << link(lo) << link(hi) << "</tr>";
  }
  h << "</table>";
}

// Which parameter matters: Spearman's rho of each metric with each varied key.
void write_correlations(std::ostringstream& h, const Table& t) {
  const std::size_t n = t.status.size();
  h << "<h2>Rank correlations (Spearman)</h2><p class=note>ρ of each metric with each varied "
       "key over the completed variants with a number: +1 the metric grows with the key, −1 it "
       "falls, near 0 the key does not matter (monotonically).</p><table><tr><th>metric</th>";
  for (const std::string& k : t.keys) h << "<th>" << html_escape(k) << "</th>";
  h << "</tr>";
  for (std::size_t m = 0; m < t.metrics.size(); ++m) {
    h << "<tr><td>" << html_escape(t.metrics[m]) << "</td>";
    std::vector<double> y(n);
    for (std::size_t i = 0; i < n; ++i) y[i] = t.results[i][m];
    for (std::size_t k = 0; k < t.keys.size(); ++k) {
      std::vector<double> x(n);
      for (std::size_t i = 0; i < n; ++i) x[i] = t.values[i][k];
      const double rho = spearman(x, y);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%+.3f", rho);
      const int shade = std::isfinite(rho) ? static_cast<int>(255 - 110 * std::abs(rho)) : 255;
      h << "<td class=num style=\"background: rgb(" << shade << "," << shade << ",255)\">"
        << (std::isfinite(rho) ? buf : "—") << "</td>";
    }
    h << "</tr>";
  }
  h << "</table>";
}

// The videos video_for asks for, where their variant has one.
tl::expected<void, std::string> write_videos(std::ostringstream& h, const StudyFolder& folder) {
  h << "<h2>Videos</h2><div class=figs>";
  for (const VideoPick& pick : folder.study.video_for) {
    const auto picked = resolve_pick(folder, pick);
    if (!picked) return tl::unexpected(picked.error());
    const std::optional<std::size_t> i = *picked;
    if (!i || !is_plain_file(folder.dir / "runs" / std::to_string(*i) / "video.mp4")) {
      h << "<p class=note>" << html_escape(pick.text) << ": no video (no variant qualifies, "
        << "or it failed)</p>";
      continue;
    }
    const std::string idx = std::to_string(*i);
    h << "<figure><video controls preload=metadata src=\"runs/" << idx
      << "/video.mp4\"></video><figcaption>" << html_escape(pick.text) << ": <a href=\"runs/" << idx
      << "/\">variant " << idx << "</a></figcaption></figure>";
  }
  h << "</div>";
  return {};
}

// The figures inlined as PNG, each linked to its SVG.
void write_figures(std::ostringstream& h, const StudyFolder& folder, const Figures& figures) {
  h << "<h2>Figures</h2>";
  if (!figures.note.empty()) h << "<p class=note>" << html_escape(figures.note) << "</p>";
  h << "<div class=figs>";
  for (const std::string& f : figures.names) {
    auto bytes = read_whole_file(folder.dir / "figures" / (f + ".png"), false, 64u << 20);
    if (!bytes) continue;
    h << "<figure><img alt=\"" << html_escape(f) << "\" src=\"data:image/png;base64,"
      << base64(*bytes) << "\"><figcaption>" << html_escape(f) << " (<a href=\"figures/"
      << html_escape(f) << ".svg\">SVG</a>)</figcaption></figure>";
  }
  h << "</div>";
}

// The platform's sway and the frequencies of each variant with a result (the first 500), from
// its metrics.json and manifest.json: the numbers for clamped-free booms, "does not apply" for
// pinned-pinned ones (their platform does not sway), as a report of one run has them.
void write_sway(std::ostringstream& h, const StudyFolder& folder, const Table& t) {
  constexpr std::size_t kShown = 500;
  std::vector<std::pair<std::size_t, std::vector<std::string>>> rows;
  bool any = false;
  std::string why_not;
  for (std::size_t i = 0; i < t.status.size() && rows.size() < kShown; ++i) {
    if (t.status[i] != "ok" && t.status[i] != "ENVELOPE") continue;
    const fs::path run = folder.dir / "runs" / std::to_string(i);
    const auto metrics = read_json_file(run / "metrics.json");
    if (!metrics || !metrics->is_object()) continue;
    const auto manifest = read_json_file(run / "manifest.json");
    if (sway_applies(*metrics)) {
      any = true;
    } else if (metrics->contains("platform_sway")) {
      why_not = (*metrics)["platform_sway"].value("why", std::string());
    }
    rows.emplace_back(i, sway_cells(*metrics, manifest.value_or(json())));
  }
  h << "<h2>Platform sway and frequencies</h2>";
  if (rows.empty()) {
    h << "<p class=note>No variant has a result to read them from.</p>";
    return;
  }
  if (!any) {
    h << "<p class=note>The platform's sway does not apply to these variants"
      << (why_not.empty() ? std::string() : ": " + html_escape(why_not))
      << ". Each variant's manifest.json lists its loop's lightly damped modes.</p>";
    return;
  }
  h << "<p class=note>"
    << (rows.size() == kShown ? "The first 500 variants with a result"
                              : "Every variant with a result")
    << ": the platform's displacement from the rigid kinematics of θ1, θ2 (each variant's "
       "metrics.json, platform_sway; the residual is the largest distance of the sway from its "
       "mean over the window after the last move) and the frequencies of its manifest.json. A "
       "variant with pinned-pinned booms does not sway: its cells say so.</p><table "
       "class=sway><tr><th>index</th>";
  for (const std::string& k : t.keys) h << "<th>" << html_escape(k) << "</th>";
  for (const SwayColumn& c : sway_columns())
    h << "<th>" << html_escape(c.label) << (*c.unit ? std::string(" [") + c.unit + "]" : "")
      << "</th>";
  h << "</tr>";
  for (const auto& [i, cells] : rows) {
    const std::string idx = std::to_string(i);
    h << "<tr><td><a href=\"runs/" << idx << "/\">" << idx << "</a></td>";
    for (double v : t.values[i]) h << "<td class=num>" << format_number(v) << "</td>";
    for (const std::string& c : cells) h << c;
    h << "</tr>";
  }
  h << "</table>";
}

// The summary table, or its beginning, and the end of the page.
void write_summary_table(std::ostringstream& h, const Table& t) {
  const std::size_t n = t.status.size();
  constexpr std::size_t kShown = 500;
  h << "<h2>Summary</h2><p class=note>" << (n > kShown ? "The first 500 of " : "All ") << n
    << " variants; the whole table is <a href=\"summary.csv\">summary.csv</a> (and "
       "summary.json, with the failures' messages).</p><table><tr><th>index</th><th>status</th>";
  for (const std::string& k : t.keys) h << "<th>" << html_escape(k) << "</th>";
  for (const std::string& m : t.metrics) h << "<th>" << html_escape(m) << "</th>";
  h << "</tr>";
  for (std::size_t i = 0; i < n && i < kShown; ++i) {
    const std::string idx = std::to_string(i);
    h << "<tr><td><a href=\"runs/" << idx << "/\">" << idx
      << "</a></td><td class=" << (t.status[i] == "ok" ? "ok" : "bad") << " title=\""
      << html_escape(t.message[i]) << "\">" << t.status[i] << "</td>";
    for (double v : t.values[i]) h << "<td class=num>" << format_number(v) << "</td>";
    for (double v : t.results[i]) h << "<td class=num>" << num(v) << "</td>";
    h << "</tr>";
  }
  h << "</table></main></body></html>\n";
}

}  // namespace

tl::expected<void, std::string> write_study_report(const StudyFolder& folder,
                                                   const ReportExpectations* expect) {
  auto table = read_table(folder);
  if (!table) return tl::unexpected(table.error());
  const Table& t = *table;
  const StatusCounts counts = count_statuses(t);
  auto figures = draw_figures(folder, t, expect);
  if (!figures) return tl::unexpected(figures.error());
  std::ostringstream h;
  write_heading(h, folder, t.status.size(), counts);
  write_axes(h, folder.study);
  if (expect) write_expectations(h, folder, *expect);
  write_best_and_worst(h, t);
  if (!t.keys.empty() && counts.completed >= 3) write_correlations(h, t);
  if (!folder.study.video_for.empty()) {
    if (auto v = write_videos(h, folder); !v) return tl::unexpected(v.error());
  }
  write_sway(h, folder, t);
  write_figures(h, folder, *figures);
  write_summary_table(h, t);
  return write_file_atomically(folder.dir / "report.html", h.str());
}

}  // namespace boomsim::server
