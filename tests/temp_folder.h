// A fresh folder under the system temp directory, removed with everything in it at scope exit;
// and a small tmpfs, a full disk for the tests (root only).
#pragma once

#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace boomsim::testing {

// A whole file's bytes ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct TempFolder {
  std::filesystem::path path;
  TempFolder() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "boomsim-test-XXXXXX").string();
    path = mkdtemp(tmpl.data());
  }
  ~TempFolder() { std::filesystem::remove_all(path); }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
};

// A tmpfs of `size` (e.g. "1m") mounted on `at` (created), unmounted at scope exit. `error` is
// empty when it is mounted.
struct SmallDisk {
  std::filesystem::path at;
  std::string error;
  SmallDisk(std::filesystem::path folder, const char* size) : at(std::move(folder)) {
    std::filesystem::create_directories(at);
    const std::string options = std::string("size=") + size;
    if (mount("tmpfs", at.c_str(), "tmpfs", 0, options.c_str()) != 0) error = std::strerror(errno);
  }
  // Gives the mounted tmpfs a new size (a disk made room on); false when it cannot.
  bool resize(const char* size) const {
    const std::string options = std::string("size=") + size;
    return mount("tmpfs", at.c_str(), "tmpfs", MS_REMOUNT, options.c_str()) == 0;
  }
  ~SmallDisk() {
    if (error.empty()) umount2(at.c_str(), MNT_DETACH);
  }
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;
};

}  // namespace boomsim::testing
