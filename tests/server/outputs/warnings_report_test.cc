// Tests server/outputs/warnings_report.cc: the manifest's `warnings` (file, line, column, key,
// message) and the report's list of them, escaped; none gives an empty list and no section.
#include "server/outputs/warnings_report.h"

#include <gtest/gtest.h>

#include "server/outputs/manifest.h"

namespace boomsim::server {
namespace {

const JobWarning kWarning{"job<1>.toml", 3, 14, "initial.theta1",
                          "60 rad is beyond ±2π: degrees? the unit is rad"};

TEST(WarningsReport, TheManifestListsEachWarningWithItsPlace) {
  RunRecord record{"job<1>.toml", "", Job{}, {}, {}, {}, {}, {}, {}, {}, {kWarning}};
  const nlohmann::json m = manifest_header(record);
  ASSERT_EQ(m["warnings"].size(), 1u);
  const nlohmann::json& w = m["warnings"][0];
  EXPECT_EQ(w["file"], "job<1>.toml");
  EXPECT_EQ(w["line"], 3);
  EXPECT_EQ(w["column"], 14);
  EXPECT_EQ(w["key"], "initial.theta1");
  EXPECT_EQ(w["message"], kWarning.message);
  record.warnings.clear();
  EXPECT_EQ(manifest_header(record)["warnings"], nlohmann::json::array());
}

TEST(WarningsReport, TheReportListsThemAtTheTopEscaped) {
  ReportRun run{"paper", Job{}, {}, {{"warnings", warnings_json({kWarning, kWarning})}}};
  const std::string html = warnings_html({run});
  EXPECT_NE(html.find("2 warnings: probably a mistake in the job"), std::string::npos) << html;
  EXPECT_NE(html.find("<code>job&lt;1&gt;.toml:3:14</code> <b>initial.theta1</b>: 60 rad is"),
            std::string::npos)
      << html;
  run.provenance["warnings"] = nlohmann::json::array();
  EXPECT_EQ(warnings_html({run}), "");
  EXPECT_EQ(warnings_html({ReportRun{"old", Job{}, {}, {}}}), "");  // a manifest from before
}

}  // namespace
}  // namespace boomsim::server
