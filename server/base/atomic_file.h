// Publishing files whole or not at all: write to a temp file beside the target, fdatasync,
// rename, fsync the folder. A temp file that was never committed is removed by its owner.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include <tl/expected.hpp>

namespace boomsim::server {

// How much survives a crash. Every level publishes by rename, so a reader never sees half a file.
enum class Durability {
  none,  // no fsync: a crash may leave the previous version (state rewritten often, rebuilt)
  data,  // the file's bytes are synced before the rename, the folder is not: the caller syncs the
         // folder once after a batch of files (fsync_folder), as the run pipeline does
  full,  // the file, then the folder
};

// Who may read the file: output files get 0666 & ~umask like any tool's; a private spool's state
// stays 0600; a shared spool's state is 0640, readable by the spool's group.
enum class FileMode { shared, owner_only, group_read };

class AtomicFile {
 public:
  // Opens a temp file in the target's folder; check ok() (or error()) before writing.
  explicit AtomicFile(std::filesystem::path target, Durability durability = Durability::full,
                      FileMode mode = FileMode::shared);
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
  Durability durability_;
};

tl::expected<void, std::string> write_file_atomically(const std::filesystem::path& target,
                                                      std::string_view bytes,
                                                      Durability durability = Durability::full,
                                                      FileMode mode = FileMode::shared);

// Publishes a file written by someone else (e.g. an encoder): fsync, rename onto `target` in
// the same folder, fsync the folder.
tl::expected<void, std::string> publish_file(const std::filesystem::path& written,
                                             const std::filesystem::path& target,
                                             Durability durability = Durability::full);

// Copies the regular file `source` (opened without following a link: a link is an error) to
// `target` through an AtomicFile: a link planted at `target` is replaced, never written through.
tl::expected<void, std::string> copy_file_atomically(const std::filesystem::path& source,
                                                     const std::filesystem::path& target,
                                                     Durability durability = Durability::full);

// fsync of a folder, so that names created or renamed in it survive a crash; an error names it.
tl::expected<void, std::string> fsync_folder(const std::filesystem::path& folder);

// A command's output folder DIR (figures, report, fetch), made with its parents when absent. A
// symbolic link at DIR is never followed: it is refused, or with `replace_link` removed and a
// folder made in its place; anything else there that is not a folder is refused.
tl::expected<void, std::string> make_output_folder(const std::filesystem::path& dir,
                                                   bool replace_link);

// Reading a whole file. `follow_links = false` for files in folders other users may write
// (output folders, the spool): a link there is refused, never followed. A folder, a FIFO or a
// file over `max_bytes` is an error, as is any read error; each names the file.
tl::expected<std::string, std::string> read_whole_file(const std::filesystem::path& path,
                                                       bool follow_links,
                                                       std::size_t max_bytes = 1u << 30);

// Whether `path` itself (a link is not followed) is a regular file.
bool is_plain_file(const std::filesystem::path& path);

// "WHAT: strerror(errno)", for errors of system calls.
std::string errno_text(const std::string& what);

// 0666 & ~umask: the mode a tool's output files get.
unsigned shared_file_mode();

}  // namespace boomsim::server
