// CSVW metadata of boomsim's CSV files, from the column tables that write them.
#include "server/outputs/csv_metadata.h"

#include <cctype>
#include <cstdio>

#include <nlohmann/json.hpp>

namespace boomsim::server {
namespace {

// A column's CSVW `name`: RFC 6570 variable characters (letters, digits, '_', '.' between them),
// anything else percent-encoded; the header's own text is its `titles`.
std::string variable_name(std::string_view name) {
  std::string out;
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '_' || (c == '.' && !out.empty())) {
      out += static_cast<char>(c);
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      out += hex;
    }
  }
  if (!out.empty() && out.front() == '_') out = "%5F" + out.substr(1);  // CSVW reserves "_"
  return out;
}

}  // namespace

std::vector<CsvColumnDescription> describe_columns(const std::vector<CsvColumn>& columns) {
  std::vector<CsvColumnDescription> out;
  for (const CsvColumn& c : columns) out.push_back({c.name, c.unit, "double", c.meaning, ""});
  return out;
}

// measured.csv: t and the measured x1, x2, described as trajectory.csv describes them.
std::vector<CsvColumnDescription> measured_csv_columns() {
  std::vector<CsvColumnDescription> out;
  for (const CsvColumnDescription& c : describe_columns(trajectory_columns())) {
    if (out.size() == 13) break;  // t, then the six coordinates and their six rates
    out.push_back(c);
    if (out.size() > 1) out.back().meaning += ", as the controller saw it";
  }
  return out;
}

std::vector<CsvColumnDescription> steps_csv_columns() {
  return {{"t", "s", "double", "where the integrator's internal step ended", ""},
          {"h", "s", "double", "its size", ""},
          {"order", "", "integer", "the method order it used", ""}};
}

std::string csv_metadata_json(std::string_view csv_name, std::string_view title,
                              const std::vector<CsvColumnDescription>& columns) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const CsvColumnDescription& c : columns) {
    nlohmann::ordered_json column = {
        {"name", variable_name(c.name)}, {"titles", c.name}, {"datatype", c.datatype}};
    if (!c.unit.empty()) column["schema:unitText"] = c.unit;
    if (!c.meaning.empty()) column["dc:description"] = c.meaning;
    if (!c.source.empty()) column["dc:source"] = c.source;
    list.push_back(std::move(column));
  }
  const nlohmann::ordered_json doc = {{"@context", "http://www.w3.org/ns/csvw"},
                                      {"url", std::string(csv_name)},
                                      {"dc:title", std::string(title)},
                                      {"dc:creator", "boomsim"},
                                      {"tableSchema", {{"columns", std::move(list)}}}};
  return doc.dump(1) + "\n";
}

std::filesystem::path csv_metadata_path(const std::filesystem::path& csv) {
  return csv.parent_path() / (csv.filename().string() + "-metadata.json");
}

tl::expected<void, std::string> write_csv_metadata(const std::filesystem::path& csv,
                                                   std::string_view title,
                                                   const std::vector<CsvColumnDescription>& columns,
                                                   Durability durability) {
  return write_file_atomically(csv_metadata_path(csv),
                               csv_metadata_json(csv.filename().string(), title, columns),
                               durability);
}

}  // namespace boomsim::server
