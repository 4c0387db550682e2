// The run folder's life: lock, build beside, publish in one rename (see run_folder.h).
#include "server/run/run_folder.h"

#include <fcntl.h>
#include <stdio.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "server/base/atomic_file.h"

namespace boomsim::server {
namespace fs = std::filesystem;
namespace {

// Why `target` may not be replaced, or "" when it may (absent, or an earlier run).
std::string refusal(const fs::path& target, Replace replace) {
  struct stat st {};
  if (lstat(target.c_str(), &st) != 0 || replace == Replace::anything) return "";
  if (RunFolder::is_run_folder(target)) return "";
  const char* what = S_ISLNK(st.st_mode)   ? "a symbolic link"
                     : S_ISDIR(st.st_mode) ? "a folder that holds no boomsim run"
                                           : "not a folder";
  return target.string() + " is " + what +
         "; a run replaces only an earlier run: choose another --out, or give --force to "
         "replace it";
}

}  // namespace

bool RunFolder::is_run_folder(const fs::path& folder) {
  struct stat st {};
  if (lstat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return false;
  if (is_plain_file(folder / "manifest.json") || is_plain_file(folder / "job.resolved.toml"))
    return true;
  std::error_code ec;
  return fs::is_empty(folder, ec) && !ec;
}

tl::expected<RunFolder, std::string> RunFolder::open(const fs::path& target, Replace replace,
                                                     StaleBuilds stale_builds) {
  RunFolder f;
  // "results/" names the folder results.
  f.target_ = target.has_filename() || !target.has_parent_path() ? target : target.parent_path();
  f.replace_ = replace;
  const fs::path name = f.target_.filename();
  if (name.empty() || name == "." || name == ".." || f.target_ == f.target_.root_path()) {
    return tl::unexpected("--out " + target.string() +
                          ": name the run's own folder (a run replaces its folder whole, so it "
                          "cannot be . or .. or /)");
  }
  const fs::path parent = f.target_.has_parent_path() ? f.target_.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) return tl::unexpected("cannot create " + parent.string() + ": " + ec.message());
  // The lock: created without following links, opened read-only (nothing is written through
  // it), and checked after flock to still be the file at its path (a run that finished unlinks
  // it while holding it).
  const std::string hidden = std::string(".").append(name.string());
  f.lock_path_ = parent / (hidden + ".boomsim-lock");
  for (int attempt = 0;; ++attempt) {
    f.lock_fd_ = ::open(f.lock_path_.c_str(), O_RDONLY | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (f.lock_fd_ < 0) return tl::unexpected(errno_text("cannot lock " + f.lock_path_.string()));
    if (flock(f.lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      close(f.lock_fd_);
      f.lock_fd_ = -1;
      if (error == EWOULDBLOCK) {
        return tl::unexpected(std::string(kBusy) + f.target_.string() + " (it holds " +
                              f.lock_path_.string() + "); wait for it or choose another --out");
      }
      errno = error;
      return tl::unexpected(errno_text("cannot lock " + f.lock_path_.string()));
    }
    struct stat held {
    }, at_path{};
    if (fstat(f.lock_fd_, &held) == 0 && lstat(f.lock_path_.c_str(), &at_path) == 0 &&
        held.st_ino == at_path.st_ino && held.st_dev == at_path.st_dev) {
      break;
    }
    close(f.lock_fd_);
    f.lock_fd_ = -1;
    if (attempt == 16) return tl::unexpected("cannot lock " + f.lock_path_.string());
  }
  if (std::string why = refusal(f.target_, replace); !why.empty()) return tl::unexpected(why);
  // Building folders of runs into this target that were killed: with the lock held, no other
  // run owns one.
  const std::string stale = hidden + ".boomsim-";
  std::vector<fs::path> left;
  if (stale_builds == StaleBuilds::remove) {
    for (const auto& e : fs::directory_iterator(parent, ec)) {
      const std::string entry = e.path().filename().string();
      if (entry.starts_with(stale) && entry.size() == stale.size() + 6) left.push_back(e.path());
    }
  }
  for (const fs::path& p : left) fs::remove_all(p, ec);
  std::string pattern = (parent / (hidden + ".boomsim-XXXXXX")).string();
  if (!mkdtemp(pattern.data())) {
    return tl::unexpected(errno_text("cannot create a folder beside " + f.target_.string()));
  }
  f.building_ = pattern;
  return f;
}

RunFolder::RunFolder(RunFolder&& other) noexcept
    : target_(std::move(other.target_)),
      building_(std::move(other.building_)),
      lock_path_(std::move(other.lock_path_)),
      lock_fd_(other.lock_fd_),
      replace_(other.replace_),
      published_(other.published_) {
  other.lock_fd_ = -1;
  other.building_.clear();
}

RunFolder::~RunFolder() {
  std::error_code ec;
  if (!building_.empty() && !published_) fs::remove_all(building_, ec);
  if (lock_fd_ >= 0) {
    unlink(lock_path_.c_str());  // while still held: see open()
    close(lock_fd_);
  }
}

tl::expected<void, std::string> RunFolder::publish(ParentSync parent_sync) {
  // A folder's mode as mkdir would give it (mkdtemp made it 0700).
  const mode_t mask = umask(022);
  umask(mask);
  if (chmod(building_.c_str(), 0777 & ~mask) != 0) {
    return tl::unexpected(errno_text("cannot set the mode of " + building_.string()));
  }
  if (std::string why = refusal(target_, replace_); !why.empty()) return tl::unexpected(why);
  bool replaced = false;
  if (renameat2(AT_FDCWD, building_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) != 0) {
    if (errno != EEXIST ||
        renameat2(AT_FDCWD, building_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
      return tl::unexpected(errno_text("cannot publish " + target_.string()));
    }
    replaced = true;
  }
  published_ = true;
  const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  auto synced =
      parent_sync == ParentSync::sync ? fsync_folder(parent) : tl::expected<void, std::string>{};
  // The earlier run now has the building folder's name: removed (a link is removed, not followed).
  std::error_code ec;
  if (replaced) fs::remove_all(building_, ec);
  if (!synced) return tl::unexpected(synced.error());
  return {};
}

}  // namespace boomsim::server
