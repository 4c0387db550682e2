// A run's folder holds exactly that run. The outputs are built in a fresh private folder beside
// the target (PARENT/.NAME.boomsim-XXXXXX, made by mkdtemp: nobody else can plant a file or a
// link in it) and published in one rename; an earlier boomsim run in the target is replaced in
// that same rename (RENAME_EXCHANGE), anything else only with --force. While a run builds, it
// holds PARENT/.NAME.boomsim-lock (flock): a second run into the same target is refused.
// A run that fails leaves the target as it was; the building folder of a run that was killed is
// removed by the next run into the same target.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <tl/expected.hpp>

namespace boomsim::server {

// What RunFolder::open may replace at its target: an earlier run only (what `boomsim run` does
// without --force), or anything (a folder that is not a run, a file, a link: the link itself is
// replaced, never followed).
enum class Replace { earlier_run, anything };
// Whether open() first removes the building folders of killed runs into the same target (a
// listing of the parent folder; a study, with thousands of targets in one folder, does it once for
// all and keeps them here).
enum class StaleBuilds { remove, keep };
// Whether publish() syncs the parent folder (a study syncs many published variants at once).
enum class ParentSync { sync, later };

class RunFolder {
 public:
  // How open()'s error begins when another run holds the target's lock.
  static constexpr std::string_view kBusy = "another boomsim run is writing ";

  // Locks `target` and makes the folder to build in.
  static tl::expected<RunFolder, std::string> open(const std::filesystem::path& target,
                                                   Replace replace,
                                                   StaleBuilds stale = StaleBuilds::remove);
  RunFolder(RunFolder&& other) noexcept;
  RunFolder& operator=(RunFolder&&) = delete;
  RunFolder(const RunFolder&) = delete;
  ~RunFolder();  // removes the building folder if it was not published, then unlocks

  // Where the outputs are written.
  const std::filesystem::path& building() const { return building_; }
  // Moves the built folder to the target in one rename, replacing the earlier run (removed
  // afterwards), and syncs the parent folder unless told it is synced later.
  tl::expected<void, std::string> publish(ParentSync parent = ParentSync::sync);

  // Whether `folder` holds a boomsim run (a real folder with a manifest.json or
  // job.resolved.toml, or an empty folder): what a run may replace without --force.
  static bool is_run_folder(const std::filesystem::path& folder);

 private:
  RunFolder() = default;
  std::filesystem::path target_, building_, lock_path_;
  int lock_fd_ = -1;
  Replace replace_ = Replace::earlier_run;
  bool published_ = false;
};

}  // namespace boomsim::server
