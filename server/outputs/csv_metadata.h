// The W3C CSV on the Web (CSVW) metadata beside each CSV file boomsim writes: NAME.csv gets
// NAME.csv-metadata.json (the name CSVW's "locating metadata" looks for) describing each column
// in the header's order: `name` and `titles` (the header's cell), `datatype`, `dc:description`
// (its meaning in words), and its unit as `schema:unitText` (schema.org's text of a unit, in the
// SI symbols the CSV's own tables use: "N m", "rad/s", "m/s^2"; "1" a fraction; left out where a
// column has no single unit). `dc:source` names where a value comes from (a study's job keys and
// metrics.json paths).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <tl/expected.hpp>

#include "server/base/atomic_file.h"
#include "server/outputs/trajectory_csv.h"

namespace boomsim::server {

struct CsvColumnDescription {
  std::string name;
  std::string unit;                 // empty: none
  std::string datatype = "double";  // CSVW's: "double", "integer", "boolean", "string"
  std::string meaning;
  std::string source;  // empty: none given
};

// What a run's CSV files hold: a trajectory.csv of these columns, measured.csv, steps.csv.
std::vector<CsvColumnDescription> describe_columns(const std::vector<CsvColumn>& columns);
std::vector<CsvColumnDescription> measured_csv_columns();
std::vector<CsvColumnDescription> steps_csv_columns();

// The metadata document of the CSV file `csv_name` (its file name: the metadata's `url`).
std::string csv_metadata_json(std::string_view csv_name, std::string_view title,
                              const std::vector<CsvColumnDescription>& columns);

// NAME.csv-metadata.json beside `csv`, written atomically.
std::filesystem::path csv_metadata_path(const std::filesystem::path& csv);
tl::expected<void, std::string> write_csv_metadata(const std::filesystem::path& csv,
                                                   std::string_view title,
                                                   const std::vector<CsvColumnDescription>& columns,
                                                   Durability durability = Durability::full);

}  // namespace boomsim::server
