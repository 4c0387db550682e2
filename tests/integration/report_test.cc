// Runs the real `boomsim`: manifest hashes against sha256sum, `boomsim check` pass and fail, the
// report opened in headless Chromium (screenshot not blank, text holds the metrics), comparisons.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "server/outputs/report.h"

namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs a shell command in `dir`; returns its exit code and standard output.
std::pair<int, std::string> shell(const fs::path& dir, const std::string& command) {
  const std::string full = "cd '" + dir.string() + "' && " + command + " 2>/dev/null";
  FILE* pipe = popen(full.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128, out};
}

class Report : public ::testing::Test {
 protected:
  static fs::path dir;
  static void SetUpTestSuite() {
    std::string tmpl = (fs::temp_directory_path() / "boomsim-report-XXXXXX").string();
    dir = mkdtemp(tmpl.data());
    // The paper job with a smaller video (each test of the suite runs this again).
    std::ofstream(dir / "paper.toml") << "name = \"paper\"\n[video]\nwidth = 640\nheight = 360\n"
                                         "fps = 10\n";
    ASSERT_EQ(shell(dir, std::string(BOOMSIM_BINARY) + " run paper.toml --out paper").first, 0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }
};
fs::path Report::dir;

TEST_F(Report, ManifestListsEveryOutputWithItsSha256) {
  const nlohmann::json m = nlohmann::json::parse(read(dir / "paper" / "manifest.json"));
  std::set<std::string> listed;
  for (const auto& f : m["outputs"]) {
    const std::string name = f["name"];
    listed.insert(name);
    const auto [rc, out] = shell(dir / "paper", "sha256sum '" + name + "'");
    ASSERT_EQ(rc, 0);
    EXPECT_EQ(out.substr(0, 64), f["sha256"].get<std::string>()) << name;
    EXPECT_EQ(f["bytes"].get<std::uintmax_t>(), fs::file_size(dir / "paper" / name)) << name;
  }
  for (const char* name : {"trajectory.csv", "metrics.json", "report.html", "job.resolved.toml",
                           "fig1_theta2_tracking.png", "steps.csv"}) {
    EXPECT_TRUE(listed.count(name)) << name;
  }
  // The job file's own hash, for a job given as a file.
  std::ofstream(dir / "hashed.toml") << "name = \"hashed\"\n[simulation]\nduration = 1\n";
  ASSERT_EQ(
      shell(dir, std::string(BOOMSIM_BINARY) + " run hashed.toml --out hashed --only csv").first,
      0);
  const nlohmann::json h = nlohmann::json::parse(read(dir / "hashed" / "manifest.json"));
  EXPECT_EQ(h["job"]["sha256"].get<std::string>(),
            shell(dir, "sha256sum hashed.toml").second.substr(0, 64));
  EXPECT_EQ(h["outputs"].size(), 6u) << "--only csv: job.resolved.toml, metrics.json, steps.csv, "
                                        "trajectory.csv and their two metadata files";
  EXPECT_EQ(m["libraries"]["sundials"], "6.4.1");
  EXPECT_FALSE(m["boomsim"]["commit"].get<std::string>().empty());
  EXPECT_GT(m["solver"]["steps"].get<long>(), 0);
  EXPECT_TRUE(m["wall_seconds"]["stages"].contains("simulate"));
}

TEST_F(Report, CheckPassesThePaperJobAndFailsAWorseOneByName) {
  const std::string expect = BOOMSIM_SOURCE_DIR "/assets/jobs/paper.expect.toml";
  const std::string bin = BOOMSIM_BINARY;
  EXPECT_EQ(shell(dir, bin + " check paper --expect " + expect).first, 0);
  std::ofstream(dir / "slow.toml") << "name = \"slow\"\n[controller]\nc1 = 0.5\nc2 = 0.5\n";
  ASSERT_EQ(shell(dir, bin + " run slow.toml --out slow --only csv").first, 0);
  const auto [rc, out] = shell(dir, bin + " check slow --expect " + expect);
  EXPECT_EQ(rc, 4);
  EXPECT_NE(out.find("FAIL  settling_time.theta2"), std::string::npos) << out;
  // --json: the same lines, for scripts.
  const auto [json_rc, json_out] = shell(dir, bin + " check slow --expect " + expect + " --json");
  EXPECT_EQ(json_rc, 4);
  const auto j = nlohmann::json::parse(json_out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << json_out;
  EXPECT_EQ(j["dir"], "slow");
  EXPECT_EQ(j["not_met"].get<std::size_t>(), j["failed"].size());
  ASSERT_FALSE(j["failed"].empty());
  bool named = false;
  for (const auto& line : j["failed"])
    named |= line.get<std::string>().starts_with("settling_time.theta2");
  EXPECT_TRUE(named) << json_out;
}

TEST_F(Report, ChromiumShowsTheReportWithTheMetrics) {
  ASSERT_TRUE(fs::exists("/usr/bin/chromium"))
      << "Debian's chromium (.ci/install-deps --tests installs it)";
  const std::string flags =
      "/usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--user-data-dir=" +
      (dir / "profile").string() + " --hide-scrollbars ";
  const std::string page = "file://" + (dir / "paper" / "report.html").string();
  ASSERT_EQ(shell(dir, flags + "--window-size=1280,1600 --screenshot=" +
                           (dir / "shot.png").string() + " " + page)
                .first,
            0);
  const cv::Mat shot = cv::imread((dir / "shot.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(shot.empty());
  EXPECT_EQ(shot.cols, 1280);
  cv::Mat ink;
  cv::threshold(shot, ink, 200, 255, cv::THRESH_BINARY_INV);
  EXPECT_GT(cv::countNonZero(ink), shot.total() / 100) << "the screenshot is blank";

  const auto [rc, dom] = shell(dir, flags + "--dump-dom " + page);
  ASSERT_EQ(rc, 0);
  const nlohmann::json m = nlohmann::json::parse(read(dir / "paper" / "metrics.json"));
  using boomsim::server::format_metric;
  for (const double v :
       {m["settling_time"]["theta2"].get<double>(), m["rms"]["theta2"].get<double>(),
        m["max_abs"]["x"].get<double>(), m["final"]["platform"].get<double>(),
        m["peak_joint_torque"]["Q2"].get<double>(),
        m["peak_deflection"]["boom1"]["value"].get<double>(),
        m["lyapunov_check"]["rate"].get<double>()}) {
    EXPECT_NE(dom.find(format_metric(v)), std::string::npos) << format_metric(v);
  }
  EXPECT_NE(dom.find("data:image/png;base64,"), std::string::npos) << "figures are inline";
  EXPECT_NE(
      dom.find(
          "<video controls=\"\" preload=\"metadata\" src=\"video.mp4\" poster=\"data:image/png"),
      std::string::npos)
      << "the video is linked with a still as poster";
  EXPECT_NE(dom.find("200 frames"), std::string::npos);
  EXPECT_EQ(dom.find("http://"), std::string::npos) << "no external resources";
}

// The browser itself decodes the MP4: a page beside it loads the video and writes what Chromium
// found (its size, duration and a decoded frame's readiness) into the DOM.
TEST_F(Report, ChromiumPlaysTheVideo) {
  std::ofstream(dir / "paper" / "play.html")
      << "<!doctype html><video id=v muted src=video.mp4></video><pre id=out>waiting</pre><script>"
         "const v = document.getElementById('v'), out = document.getElementById('out');"
         "v.addEventListener('error', () => out.textContent = 'error ' + v.error.code);"
         "v.addEventListener('loadeddata', () => out.textContent = 'played ' + v.videoWidth + "
         "'x' + v.videoHeight + ' ' + v.duration.toFixed(2) + ' ' + v.readyState);"
         "</script>";
  const std::string flags =
      "/usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--allow-file-access-from-files --autoplay-policy=no-user-gesture-required "
      "--virtual-time-budget=10000 --user-data-dir=" +
      (dir / "profile-play").string() + " ";
  const auto [rc, dom] =
      shell(dir, flags + "--dump-dom file://" + (dir / "paper" / "play.html").string());
  ASSERT_EQ(rc, 0);
  EXPECT_NE(dom.find("played 640x360 20.00"), std::string::npos) << dom;
}

TEST_F(Report, AComparisonReportSetsRunsSideBySide) {
  const std::string bin = BOOMSIM_BINARY;
  std::ofstream(dir / "heavy.toml") << "name = \"heavy\"\n[vehicle]\nload = 200\n"
                                       "[controller.model]\nload = 150\n";
  ASSERT_EQ(shell(dir, bin + " run heavy.toml --out heavy --only csv").first, 0);
  ASSERT_EQ(shell(dir, bin + " report paper heavy --out cmp").first, 0);
  const std::string html = read(dir / "cmp" / "report.html");
  EXPECT_NE(html.find("<b>paper</b>, <b>heavy</b>"), std::string::npos);
  EXPECT_NE(html.find("Δ heavy"), std::string::npos);
  EXPECT_NE(html.find("settling_time.theta2"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "cmp" / "fig1_theta2_tracking.png"));
}

}  // namespace
