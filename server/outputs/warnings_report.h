// A job's warnings where a run's outputs show them: manifest.json's `warnings` and the list at the
// top of report.html (read back from the manifest's header, so `boomsim report` shows them too).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/job/warnings.h"
#include "server/outputs/report.h"

namespace boomsim::server {

// [{file, line, column, key, message}, ...]: what the manifest lists.
nlohmann::json warnings_json(const std::vector<JobWarning>& warnings);

// The report's list of every run's warnings (each run's provenance["warnings"]), labelled by run
// when there are several; "" when there are none.
std::string warnings_html(const std::vector<ReportRun>& runs);

}  // namespace boomsim::server
