// The descriptions of a study's CSV files, from the job key rows and the metric labels.
#include "server/study/summary_columns.h"

#include <string_view>

#include "server/study/study_labels.h"

namespace boomsim::server {
namespace {

// The units of boomsim's CSV files are ASCII SI symbols: a product is a space ("N m").
std::string ascii_unit(std::string_view unit) {
  // Built up rather than replace()d in place: g++ 12 warns (-Wstringop-overflow) on that.
  constexpr std::string_view kDot = "\u00b7";
  std::string out;
  for (std::size_t i = 0; i < unit.size(); ++i) {
    if (unit.substr(i, kDot.size()) == kDot) {
      out += ' ';
      i += kDot.size() - 1;
    } else {
      out += unit[i];
    }
  }
  return out;
}

CsvColumnDescription key_column(const std::string& key) {
  const KeyLabel label = key_label(key);
  return {key, ascii_unit(label.unit), "double",
          label.meaning.empty() ? "the value of job key " + key : label.meaning, "job:" + key};
}

CsvColumnDescription index_column() {
  return {"index", "", "integer", "the variant's index (runs/<index>/)", "study"};
}

}  // namespace

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::vector<CsvColumnDescription> variant_columns(const std::vector<std::string>& keys) {
  std::vector<CsvColumnDescription> columns = {index_column()};
  for (const std::string& key : keys) columns.push_back(key_column(key));
  return columns;
}

std::vector<CsvColumnDescription> summary_columns(
    const std::vector<std::string>& keys, const std::vector<std::string>& metrics,
    const std::vector<std::string>& metric_datatypes) {
  std::vector<CsvColumnDescription> columns = {index_column()};
  columns.push_back({"status", "", "string",
                     "ok, FAILED, ENVELOPE (the envelope stopped the run) or MISSING", "study"});
  for (const std::string& key : keys) columns.push_back(key_column(key));
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    const MetricLabel label = metric_label(metrics[i]);
    columns.push_back({metrics[i], ascii_unit(label.unit),
                       i < metric_datatypes.size() ? metric_datatypes[i] : "double", label.name,
                       "metrics.json:" + metrics[i]});
  }
  return columns;
}

std::string units_csv(const std::vector<CsvColumnDescription>& columns) {
  std::string text = "column,unit,source,meaning\n";
  for (const CsvColumnDescription& c : columns) {
    text += csv_field(c.name) + "," + csv_field(c.unit) + "," + csv_field(c.source) + "," +
            csv_field(c.meaning) + "\n";
  }
  return text;
}

tl::expected<void, std::string> write_summary_columns(
    const std::filesystem::path& dir, const std::vector<CsvColumnDescription>& columns) {
  if (auto w = write_csv_metadata(dir / "summary.csv", "boomsim study summary: one row per variant",
                                  columns);
      !w) {
    return w;
  }
  return write_file_atomically(dir / "summary.units.csv", units_csv(columns));
}

}  // namespace boomsim::server
