// Tests server/outputs/manifest.cc: SHA-256 against the FIPS 180-2 test vectors, the output list,
// the header's fields (the frequencies among them).
#include "server/outputs/manifest.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "server/outputs/frequencies.h"
#include "tests/temp_folder.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;

TEST(Sha256, MatchesTheStandardTestVectors) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Manifest, ListsOutputsButNotItselfOrTempFiles) {
  const boomsim::testing::TempFolder folder;
  const fs::path& dir = folder.path;
  std::string big(200000, 'x');
  std::ofstream(dir / "b.csv") << big;
  std::ofstream(dir / "a.json") << "{}";
  std::ofstream(dir / "manifest.json") << "old";
  std::ofstream(dir / "c.png.tmp.Ab12Cd") << "half";
  nlohmann::json m;
  ASSERT_TRUE(add_output_files(m, dir));
  ASSERT_EQ(m["outputs"].size(), 2u);
  EXPECT_EQ(m["outputs"][0]["name"], "a.json");
  EXPECT_EQ(m["outputs"][1]["name"], "b.csv");
  EXPECT_EQ(m["outputs"][1]["bytes"], 200000);
  EXPECT_EQ(m["outputs"][1]["sha256"], sha256_hex(big));
  EXPECT_EQ(*sha256_file(dir / "a.json"), sha256_hex("{}"));
}

// The header keeps its fields and adds "frequencies", the job's own (frequencies_test checks
// their values): a clamped-free job's with its booms' cantilever table.
TEST(Manifest, TheHeaderRecordsTheJobsFrequencies) {
  Job job;
  job.scenario.vehicle.model = sim::ModelVariant::full;
  job.scenario.vehicle.modes = sim::ModeFamily::clamped_free;
  job.scenario.controller.model = job.scenario.vehicle;
  const RunRecord record{"(test)", "", job, {}, {}, {}, {}, {}, {}, {}, {}};
  const nlohmann::json header = manifest_header(record);
  std::vector<std::string> keys;
  for (auto it = header.begin(); it != header.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"boomsim", "controller_plugin", "ended", "envelope",
                                            "finished", "frequencies", "glibc_tunables", "host", "job",
                                            "libraries", "shaper", "solver", "started", "video",
                                            "wall_seconds", "warnings"}));
  EXPECT_TRUE(header["controller_plugin"].is_null());  // a built-in law (plugin_cli_test: one)
  EXPECT_EQ(header["frequencies"], frequencies_json(job.scenario));
  EXPECT_TRUE(header["frequencies"]["cantilever"]["applies"].get<bool>());
  EXPECT_GT(header["frequencies"]["cantilever"]["boom1"]["f1_hz"].get<double>(), 0);
}

}  // namespace
}  // namespace boomsim::server
