// The warnings as JSON (the manifest) and as HTML (the report's list, above the cards).
#include "server/outputs/warnings_report.h"

#include <sstream>

namespace boomsim::server {

using nlohmann::json;

json warnings_json(const std::vector<JobWarning>& warnings) {
  json out = json::array();
  for (const JobWarning& w : warnings) {
    out.push_back({{"file", w.file},
                   {"line", w.line},
                   {"column", w.column},
                   {"key", w.key},
                   {"message", w.message}});
  }
  return out;
}

std::string warnings_html(const std::vector<ReportRun>& runs) {
  std::ostringstream items;
  std::size_t count = 0;
  for (const ReportRun& run : runs) {
    const json& p = run.provenance;
    if (!p.is_object() || !p.contains("warnings") || !p["warnings"].is_array()) continue;
    for (const json& w : p["warnings"]) {
      if (!w.is_object()) continue;
      items << "<li>" << (runs.size() > 1 ? "<b>" + html_escape(run.label) + "</b>: " : "")
            << "<code>" << html_escape(w.value("file", "")) << ":" << w.value("line", 0L) << ":"
            << w.value("column", 0L) << "</code> <b>" << html_escape(w.value("key", ""))
            << "</b>: " << html_escape(w.value("message", "")) << "</li>";
      ++count;
    }
  }
  if (count == 0) return "";
  return "<section class=warnings style=\"border: 1px solid var(--bad); border-radius: 8px; "
         "padding: 4px 14px; margin: 12px 0\"><h2>" +
         std::to_string(count) + (count == 1 ? " warning" : " warnings") +
         ": probably a mistake in the job</h2><ul>" + items.str() + "</ul></section>";
}

}  // namespace boomsim::server
