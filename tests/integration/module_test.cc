// Runs the real binaries to check the light process: commands that draw nothing never load the
// drawing stack, a run that draws loads the render module (the PNG module only for PNGs, the
// video module only for a video), a missing, broken or foreign module is a clear error naming
// its path (while CSV runs keep working), and an installed tree (cmake --install into a temp
// prefix) runs a drawing job with its own assets.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/temp_folder.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code;
  std::string out, err;
};

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `binary args` in `folder` with `env` added; stdout and stderr captured.
Result run(const fs::path& binary, const std::vector<std::string>& args, const fs::path& folder,
           const std::vector<std::string>& env = {}) {
  const fs::path out = folder / ".stdout", err = folder / ".stderr";
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(folder.c_str()) != 0) _exit(126);
    if (!freopen(out.c_str(), "w", stdout) || !freopen(err.c_str(), "w", stderr)) _exit(126);
    for (const std::string& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv{const_cast<char*>(binary.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  Result r{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), read(out), read(err)};
  fs::remove(out);
  fs::remove(err);
  return r;
}

// The shared objects the dynamic loader opened in that run (LD_DEBUG=files, one log per pid).
std::string loaded_objects(const fs::path& binary, const std::vector<std::string>& args,
                           const fs::path& folder, int* exit_code = nullptr) {
  const fs::path logs = folder / "ld";
  fs::create_directories(logs);
  const Result r =
      run(binary, args, folder, {"LD_DEBUG=files", "LD_DEBUG_OUTPUT=" + (logs / "log").string()});
  if (exit_code) *exit_code = r.exit_code;
  std::string all;
  for (const auto& e : fs::directory_iterator(logs)) all += read(e.path());
  fs::remove_all(logs);
  return all;
}

const char* const kDrawingLibraries[] = {"libOSMesa",        "libopencv_",  "libmgl",
                                         "libassimp",        "libavformat", "libLLVM",
                                         "boomsim-render.so"};

TEST(RenderModule, CommandsThatDrawNothingLoadNoDrawingLibrary) {
  boomsim::testing::TempFolder dir;
  const std::string job = std::string(BOOMSIM_SOURCE_DIR) + "/assets/jobs/paper.toml";
  fs::create_directories(dir.path / "spool" / "new");  // an empty spool (list refuses a non-spool)
  const std::vector<std::vector<std::string>> commands = {
      {"--version"},
      {"validate", job},
      {"run", "--only", "csv", "--out", "csv-run"},
      {"list", "--spool", (dir.path / "spool").string()},
  };
  for (const auto& args : commands) {
    int code = -1;
    const std::string log = loaded_objects(BOOMSIM_BINARY, args, dir.path, &code);
    EXPECT_EQ(code, 0) << args.front();
    ASSERT_NE(log.find("generating link map"), std::string::npos) << "LD_DEBUG gave no log";
    for (const char* library : kDrawingLibraries) {
      EXPECT_EQ(log.find(library), std::string::npos)
          << "boomsim " << args.front() << " loaded " << library;
    }
  }
  int code = -1;
  const std::string daemon = loaded_objects(BOOMSIMD_BINARY, {"--help"}, dir.path, &code);
  EXPECT_EQ(code, 0);
  for (const char* library : kDrawingLibraries) {
    EXPECT_EQ(daemon.find(library), std::string::npos) << "boomsimd loaded " << library;
  }
}

// The shared objects a short run drawing its figures in `format` ("png", "svg") opened; it
// must succeed and leave fig1 in that format.
std::string figures_run_objects(const fs::path& dir, const std::string& format) {
  std::ofstream(dir / "short.toml") << "[simulation]\nduration = 0.5\n[figures]\nformats = [\""
                                    << format << "\"]\nwidth = 400\nheight = 300\n";
  int code = -1;
  const std::string log = loaded_objects(
      BOOMSIM_BINARY, {"run", "short.toml", "--only", "figures", "--out", "out"}, dir, &code);
  EXPECT_EQ(code, 0);
  EXPECT_TRUE(fs::exists(dir / "out" / ("fig1_theta2_tracking." + format)));
  EXPECT_NE(log.find("boomsim-render.so"), std::string::npos);
  EXPECT_NE(log.find("libmgl"), std::string::npos);
  return log;
}

TEST(RenderModule, ARunThatDrawsLoadsTheModule) {
  boomsim::testing::TempFolder dir;
  const std::string log = figures_run_objects(dir.path, "png");
  EXPECT_NE(log.find("boomsim-png.so"), std::string::npos);
  EXPECT_NE(log.find("libopencv_imgcodecs"), std::string::npos);
  // Figures never load the video's stack (boomsim-video.so and its closure).
  for (const char* library : {"boomsim-video.so", "libOSMesa", "libLLVM", "libassimp",
                              "libavformat", "libopencv_videoio"}) {
    EXPECT_EQ(log.find(library), std::string::npos) << "figures loaded " << library;
  }
}

TEST(RenderModule, SvgFiguresNeverLoadThePngEncoder) {
  boomsim::testing::TempFolder dir;
  const std::string log = figures_run_objects(dir.path, "svg");
  for (const char* library : {"boomsim-png.so", "libopencv_", "libgdal"}) {
    EXPECT_EQ(log.find(library), std::string::npos) << "SVG figures loaded " << library;
  }
}

TEST(RenderModule, ARunWithAVideoLoadsTheVideoModule) {
  boomsim::testing::TempFolder dir;
  std::ofstream(dir.path / "short.toml") << "[simulation]\nduration = 0.2\n[video]\n"
                                            "width = 320\nheight = 240\nfps = 10\n";
  int code = -1;
  const std::string log = loaded_objects(
      BOOMSIM_BINARY, {"run", "short.toml", "--only", "video", "--out", "out"}, dir.path, &code);
  EXPECT_EQ(code, 0);
  EXPECT_NE(log.find("boomsim-video.so"), std::string::npos);
  EXPECT_NE(log.find("libOSMesa"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir.path / "out" / "video.mp4"));
}

// A copy of boomsim in a folder of its own: no module beside it, or the one the test puts there.
class LoneBinary : public ::testing::Test {
 protected:
  boomsim::testing::TempFolder dir;
  fs::path bin = dir.path / "bin" / "boomsim";
  void SetUp() override {
    fs::create_directories(bin.parent_path());
    fs::copy_file(BOOMSIM_BINARY, bin);
  }
  Result boomsim(const std::vector<std::string>& args) { return run(bin, args, dir.path); }
  // `r` failed saying that the `what` (`module` beside the binary) is missing, and `why`.
  void expect_missing(const Result& r, const std::string& what, const char* module,
                      const std::string& why) {
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("the " + what + " is missing (looked for " +
                         (bin.parent_path() / module).string()),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
  }
};

TEST_F(LoneBinary, WithoutTheModuleCsvRunsWorkAndDrawingIsAClearError) {
  EXPECT_EQ(boomsim({"--version"}).exit_code, 0);
  const Result csv = boomsim({"run", "--only", "csv", "--out", "csv"});
  EXPECT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_TRUE(fs::exists(dir.path / "csv" / "trajectory.csv"));

  const Result figures = boomsim({"run", "--only", "figures", "--out", "figures"});
  EXPECT_EQ(figures.exit_code, 1);
  EXPECT_NE(figures.err.find("the render module is missing"), std::string::npos) << figures.err;
  EXPECT_NE(figures.err.find((bin.parent_path() / "boomsim-render.so").string()), std::string::npos)
      << figures.err;
  EXPECT_NE(figures.err.find("figures"), std::string::npos) << figures.err;
  EXPECT_FALSE(fs::exists(dir.path / "figures")) << "nothing is written before the module loads";

  const Result video = boomsim({"run", "--only", "video", "--out", "video"});
  EXPECT_EQ(video.exit_code, 1);
  EXPECT_NE(video.err.find("needed for the video"), std::string::npos) << video.err;
}

TEST_F(LoneBinary, WithoutThePngModuleSvgFiguresWorkAndAPngIsAClearError) {
  fs::copy_file(fs::path(BOOMSIM_BINARY).parent_path() / "boomsim-render.so",
                bin.parent_path() / "boomsim-render.so");
  std::ofstream(dir.path / "svg.toml") << "[simulation]\nduration = 0.5\n[figures]\n"
                                          "formats = [\"svg\"]\nwidth = 400\nheight = 300\n";
  const Result svg = boomsim({"run", "svg.toml", "--only", "figures", "--out", "svg"});
  EXPECT_EQ(svg.exit_code, 0) << svg.err;
  EXPECT_TRUE(fs::exists(dir.path / "svg" / "fig1_theta2_tracking.svg"));

  expect_missing(boomsim({"run", "--only", "figures", "--out", "png"}), "PNG module",
                 "boomsim-png.so", "SVG ones work without it");
  EXPECT_FALSE(fs::exists(dir.path / "png"))
      << "nothing is written: the run stops before it simulates";
}

TEST_F(LoneBinary, WithoutTheVideoModuleFiguresWorkAndAVideoIsAClearError) {
  for (const char* module : {"boomsim-render.so", "boomsim-png.so"})
    fs::copy_file(fs::path(BOOMSIM_BINARY).parent_path() / module, bin.parent_path() / module);
  const Result figures = boomsim({"run", "--only", "figures", "--out", "figures"});
  EXPECT_EQ(figures.exit_code, 0) << figures.err;
  EXPECT_TRUE(fs::exists(dir.path / "figures" / "fig1_theta2_tracking.png"));

  expect_missing(boomsim({"run", "--only", "video", "--out", "video"}), "video module",
                 "boomsim-video.so", "needed for the video");
  EXPECT_FALSE(fs::exists(dir.path / "video")) << "nothing is written before the module loads";
}

TEST_F(LoneBinary, ABrokenOrForeignModuleIsAnErrorNamingIt) {
  const fs::path module = bin.parent_path() / "boomsim-render.so";
  std::ofstream(module) << "not an ELF file";
  Result r = boomsim({"run", "--only", "figures", "--out", "out"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot load the render module " + module.string()), std::string::npos)
      << r.err;

  // A real shared object that is not ours: libm has no boomsim_render_module.
  fs::remove(module);
  fs::copy_file("/lib/x86_64-linux-gnu/libm.so.6", module);
  r = boomsim({"run", "--only", "figures", "--out", "out"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(module.string() + " is not the render module of this boomsim"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(boomsim({"run", "--only", "csv", "--out", "csv"}).exit_code, 0);
}

TEST(Install, AnInstalledTreeRunsADrawingJobWithItsOwnAssets) {
  boomsim::testing::TempFolder dir;
  const fs::path prefix = dir.path / "prefix";
  const Result install =
      run(CMAKE_COMMAND, {"--install", BOOMSIM_BUILD_DIR, "--prefix", prefix}, dir.path);
  ASSERT_EQ(install.exit_code, 0) << install.out << install.err;
  const fs::path bin = prefix / "bin" / "boomsim";
  ASSERT_TRUE(fs::exists(bin));
  ASSERT_TRUE(fs::exists(prefix / "bin" / "boomsimd"));
  ASSERT_TRUE(fs::exists(prefix / "share" / "boomsim" / "assets" / "meshes" / "truck.obj"));
  ASSERT_TRUE(fs::exists(prefix / "share" / "boomsim" / "assets" / "jobs" / "paper.toml"));

  // The paper job as installed, shortened so that its video is quick.
  std::ofstream(dir.path / "paper-short.toml")
      << read(prefix / "share" / "boomsim" / "assets" / "jobs" / "paper.toml")
      << "\n# shortened for the test\n";
  std::string job = read(dir.path / "paper-short.toml");
  const std::string from = "duration = 20.0", to = "duration = 0.5";
  ASSERT_NE(job.find(from), std::string::npos) << "paper.toml names its duration";
  job.replace(job.find(from), from.size(), to);
  std::ofstream(dir.path / "paper-short.toml") << job;
  const Result r =
      run(bin, {"run", "paper-short.toml", "--out", "out"}, dir.path, {"BOOMSIM_ASSETS="});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* file :
       {"video.mp4", "fig1_theta2_tracking.png", "report.html", "manifest.json"}) {
    EXPECT_TRUE(fs::exists(dir.path / "out" / file)) << file;
  }
  const auto manifest = nlohmann::json::parse(read(dir.path / "out" / "manifest.json"));
  EXPECT_EQ(fs::path(manifest["video"]["assets"].get<std::string>()),
            fs::canonical(prefix / "share" / "boomsim" / "assets"));
}

}  // namespace
