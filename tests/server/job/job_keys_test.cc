// Tests server/job/job_keys.cc: the key reference in docs/ is the rows' own, the parser accepts
// exactly the rows' keys, and what the resolved job writes is a row, every row written by some job.
#include "server/job/job_keys.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <tuple>

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "server/job/job.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(JobKeys, TheReferenceInDocsIsMadeFromTheRows) {
  const fs::path docs = fs::path(BOOMSIM_SOURCE_DIR) / "docs" / "JOB-KEYS.md";
  const std::string expected = job_keys_markdown();
  if (read(docs) != expected) {
    const fs::path made = fs::current_path() / "JOB-KEYS.md";
    std::ofstream(made) << expected;
    FAIL() << docs << " does not match the rows of server/job/job_keys.cc: cp " << made << " "
           << docs;
  }
}

TEST(JobKeys, EveryRowHasADefaultAcceptedValuesAndAMeaning) {
  std::set<std::tuple<std::string_view, std::string_view, std::string_view>> seen;
  for (const JobKey& key : job_keys()) {
    EXPECT_FALSE(key.name.empty());
    EXPECT_FALSE(key.default_value.empty()) << key.section << "." << key.name;
    EXPECT_FALSE(accepted_text(key).empty()) << key.section << "." << key.name;
    EXPECT_FALSE(key.meaning.empty()) << key.section << "." << key.name;
    EXPECT_TRUE(seen.insert({key.section, key.name, key.kinds}).second)
        << key.section << "." << key.name << " has two rows for the same kinds";
  }
}

// An unknown key's message lists what the table accepts: the rows' keys, in their order.
TEST(JobKeys, TheParserAcceptsExactlyTheRowsKeys) {
  struct Case {
    std::string text, section, kind;
  };
  const Case cases[] = {
      {"nonsense = 1\n", "", ""},
      {"[vehicle]\nnonsense = 1\n", "vehicle", "top-level"},
      {"[controller.model]\nnonsense = 1\n", "vehicle", "model"},
      {"[initial]\nnonsense = 1\n", "initial", ""},
      {"[reference]\nnonsense = 1\n", "reference", "paper-ramp"},
      {"[reference]\nkind = \"ramp\"\nnonsense = 1\n", "reference", "ramp"},
      {"[reference]\nkind = \"quintic\"\nnonsense = 1\n", "reference", "quintic"},
      {"[reference]\nkind = \"platform-path\"\nwaypoints = [[8, 8], [9, 8]]\nnonsense = 1\n",
       "reference", "platform-path"},
      {"[controller]\nnonsense = 1\n", "controller", "backstepping"},
      {"[controller]\nkind = \"pd\"\nnonsense = 1\n", "controller", "pd"},
      {"[controller]\nkind = \"computed-torque\"\nnonsense = 1\n", "controller", "computed-torque"},
      {"[controller]\nkind = \"none\"\nnonsense = 1\n", "controller", "none"},
      {"[actuators]\nnonsense = 1\n", "actuators", "torque"},
      {"[actuators]\nkind = \"hydraulic\"\nnonsense = 1\n", "actuators", "hydraulic"},
      {"[sensors]\nnonsense = 1\n", "sensors", ""},
      {"[sensors]\nsigma = { nonsense = 1 }\n", "sensors.sigma", ""},
      {"[disturbance]\nnonsense = 1\n", "disturbance", ""},
      {"[disturbance]\npayload_steps = [{ nonsense = 1 }]\n", "disturbance.payload_steps", ""},
      {"[simulation]\nnonsense = 1\n", "simulation", ""},
      {"[figures]\nnonsense = 1\n", "figures", ""},
      {"[video]\nnonsense = 1\n", "video", ""},
  };
  for (const Case& c : cases) {
    std::string list;
    for (std::string_view key : accepted_keys(c.section, c.kind))
      list += (list.empty() ? "" : ", ") + std::string(key);
    auto job = parse_job(c.text, "job.toml");
    ASSERT_FALSE(job) << c.text;
    const std::string message = job.error().message();
    EXPECT_NE(message.find("nonsense: unknown key; accepted: one of the keys " + list + "\n"),
              std::string::npos)
        << c.text << "\n"
        << message;
  }
}

// The kind a table of the resolved job has, as the rows name kinds.
std::string kind_of(std::string_view section, const toml::table& table) {
  if (section == "vehicle") return "top-level";
  if (section == "actuators") return table["kind"].value_or(std::string("torque"));
  if (section == "reference" || section == "controller")
    return table["kind"].value_or(std::string(section == "reference" ? "paper-ramp" : ""));
  return "";
}

void collect(const toml::table& table, const std::string& section, const std::string& kind,
             std::set<std::tuple<std::string, std::string, std::string>>& written) {
  const std::vector<std::string_view> accepted = accepted_keys(section, kind);
  for (const auto& [key, node] : table) {
    const std::string name(key.str());
    EXPECT_NE(std::find(accepted.begin(), accepted.end(), name), accepted.end())
        << "the resolved job writes " << section << "." << name << " (kind " << kind
        << "), which is no row";
    written.insert({section, name, kind});
    const std::string inner = section.empty() ? name : section + "." + name;
    if (section == "controller" && name == "model") {
      collect(*node.as_table(), "vehicle", "model", written);
    } else if (section == "controller" && name == "parameters") {
      // A plug-in's own names: no rows.
    } else if (const toml::table* t = node.as_table()) {
      collect(*t, inner, section.empty() ? kind_of(name, *t) : "", written);
    } else if (const toml::array* a = node.as_array(); a && name == "payload_steps") {
      for (const toml::node& item : *a) collect(*item.as_table(), inner, "", written);
    }
  }
}

TEST(JobKeys, TheResolvedJobWritesRowsAndEveryRowIsWrittenBySomeJob) {
  std::vector<std::string> texts = {
      "",
      "[reference]\nkind = \"ramp\"\n",
      "[controller]\nkind = \"none\"\n[reference]\nkind = \"quintic\"\n",
      "[controller]\nkind = \"pd\"\nsample_period = 0.001\nki = [1, 1]\n[controller.model]\n"
      "load = 100\n[vehicle]\ntheta1_range = [0, 3]\ntheta2_range = [-1, 2]\njoint2_range = [-3, "
      "3]\n"
      "[sensors]\nsigma = { theta = 1e-4 }\n"
      "[disturbance]\npayload_steps = [{ time = 1, load = 200 }]\n",
      "[controller]\nkind = \"plugin\"\nlibrary = \"" BOOMSIM_PAPER_PD
      "\"\n[controller.parameters]\nkp1 = 1\nkp2 = 1\nkd1 = 1\nkd2 = 1\n",
  };
  for (const auto& entry :
       fs::recursive_directory_iterator(fs::path(BOOMSIM_SOURCE_DIR) / "assets" / "jobs")) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() == ".toml" && !name.ends_with(".expect.toml"))
      texts.push_back(read(entry.path()));
  }
  std::set<std::tuple<std::string, std::string, std::string>> written;
  for (const std::string& text : texts) {
    auto job = parse_job(text, "job.toml");
    ASSERT_TRUE(job) << job.error().message() << text;
    const toml::table resolved = toml::parse(resolved_job_toml(*job));
    collect(resolved, "", "", written);
  }
  // Keys that are absent unless a job gives them (the writer writes what the job holds), and the
  // initial pose's and deflection's (written as the angles and the q's they give).
  const std::set<std::string> optional = {"initial.platform", "initial.deflection",
                                          "reference.segment_times"};
  for (const JobKey& key : job_keys()) {
    const std::string full = key.section.empty()
                                 ? std::string(key.name)
                                 : std::string(key.section) + "." + std::string(key.name);
    std::string kinds = " ";  // piece by piece: g++ 12's -Wrestrict false positive
    kinds += key.kinds;
    kinds += ' ';
    bool found = false;
    for (const auto& [section, name, kind] : written) {
      found |= section == key.section && name == key.name &&
               (key.kinds.empty() || kinds.find(" " + kind + " ") != std::string::npos);
    }
    if (!optional.count(full)) {
      EXPECT_TRUE(found) << full << " (" << key.kinds << ") is never written";
    }
  }
}

}  // namespace
}  // namespace boomsim::server
