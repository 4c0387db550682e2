// What each column of a study's summary.csv and variants.csv is: its unit, its datatype and its
// source, in the study's order. Written beside them as NAME.csv-metadata.json (CSVW,
// server/outputs/csv_metadata.h), and for summary.csv also as summary.units.csv, a table for
// pandas of one row per column: `column,unit,source,meaning`. A source is `job:KEY` (the job key
// the variant sets), `metrics.json:PATH` (the metric its run wrote) or `study` (index, status).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "server/outputs/csv_metadata.h"

namespace boomsim::server {

// A CSV cell: as it is, or quoted where it holds a comma, a quote or a line break.
std::string csv_field(const std::string& s);

// variants.csv's columns: index, then the varied keys.
std::vector<CsvColumnDescription> variant_columns(const std::vector<std::string>& keys);

// summary.csv's columns: index, status, the varied keys, the metrics; `metric_datatypes` gives
// each metric's CSVW datatype ("double", "boolean", "string") in the order of `metrics`.
std::vector<CsvColumnDescription> summary_columns(const std::vector<std::string>& keys,
                                                  const std::vector<std::string>& metrics,
                                                  const std::vector<std::string>& metric_datatypes);

// summary.units.csv's text.
std::string units_csv(const std::vector<CsvColumnDescription>& columns);

// DIR/summary.csv-metadata.json and DIR/summary.units.csv.
tl::expected<void, std::string> write_summary_columns(
    const std::filesystem::path& dir, const std::vector<CsvColumnDescription>& columns);

}  // namespace boomsim::server
