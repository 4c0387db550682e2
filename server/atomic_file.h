// Publishing files whole or not at all: write to a temp file beside the target, fsync, rename,
// fsync the folder. A temp file that was never committed is removed by its owner.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include <tl/expected.hpp>

namespace boomsim::server {

class AtomicFile {
 public:
  // Opens a temp file in the target's folder; check ok() (or error()) before writing.
  // With durable = false the file still appears whole or not at all, but a crash may leave the
  // previous version (no fsync): for state that is rewritten often and can be rebuilt.
  explicit AtomicFile(std::filesystem::path target, bool durable = true);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  bool ok() const { return file_ != nullptr && error_.empty(); }
  const std::string& error() const { return error_; }
  void write(std::string_view bytes);
  // Flushes, fsyncs and renames into place; returns an error naming the file on failure.
  tl::expected<void, std::string> commit();

 private:
  std::filesystem::path target_;
  std::string temp_path_;
  std::FILE* file_ = nullptr;
  std::string error_;
  bool committed_ = false;
  bool durable_ = true;
};

tl::expected<void, std::string> write_file_atomically(const std::filesystem::path& target,
                                                      std::string_view bytes, bool durable = true);

// Publishes a file written by someone else (e.g. an encoder): fsync, rename onto `target` in
// the same folder, fsync the folder.
tl::expected<void, std::string> publish_file(const std::filesystem::path& written,
                                             const std::filesystem::path& target);

// fsync of a folder, so that names created or renamed in it survive a crash.
void fsync_folder(const std::filesystem::path& folder);

}  // namespace boomsim::server
