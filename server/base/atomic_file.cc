// AtomicFile: temp + fsync + rename + fsync(folder), as Redis publishes its dump.
#include "server/base/atomic_file.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace boomsim::server {

std::string errno_text(const std::string& what) {
  return what + ": " + std::strerror(errno);
}

namespace {

std::string describe_errno(const std::string& what, const std::string& path) {
  return errno_text(what + " " + path);
}

// rename(2) then fsync of the folder, so the new name survives a crash.
tl::expected<void, std::string> rename_durably(const std::string& from,
                                               const std::filesystem::path& to, bool sync_folder) {
  if (std::rename(from.c_str(), to.c_str()) != 0) {
    return tl::unexpected(describe_errno("cannot rename into", to.string()));
  }
  if (!sync_folder) return {};
  const std::filesystem::path folder = to.parent_path();
  return fsync_folder(folder.empty() ? "." : folder);
}

}  // namespace

tl::expected<std::string, std::string> read_whole_file(const std::filesystem::path& path,
                                                       bool follow_links, std::size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below.
  const int fd =
      open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | (follow_links ? 0 : O_NOFOLLOW));
  if (fd < 0) return tl::unexpected(describe_errno("cannot read", path.string()));
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd);
    return tl::unexpected(path.string() + " is not a regular file");
  }
  if (static_cast<std::size_t>(st.st_size) > max_bytes) {
    close(fd);
    return tl::unexpected(path.string() + " is larger than " + std::to_string(max_bytes) +
                          " bytes");
  }
  std::string out;
  out.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  ssize_t n;
  while ((n = read(fd, buf, sizeof buf)) > 0 && out.size() <= max_bytes) {
    out.append(buf, static_cast<std::size_t>(n));
  }
  const int error = n < 0 ? errno : 0;
  close(fd);
  if (error) {
    errno = error;
    return tl::unexpected(describe_errno("cannot read", path.string()));
  }
  if (out.size() > max_bytes) {
    return tl::unexpected(path.string() + " is larger than " + std::to_string(max_bytes) +
                          " bytes");
  }
  return out;
}

tl::expected<void, std::string> make_output_folder(const std::filesystem::path& dir,
                                                   bool replace_link) {
  struct stat st {};
  if (lstat(dir.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    if (!replace_link) {
      return tl::unexpected(dir.string() +
                            " is a symbolic link, which is not followed (give a folder, or "
                            "--force to replace the link with one)");
    }
    if (unlink(dir.c_str()) != 0)
      return tl::unexpected(describe_errno("cannot remove", dir.string()));
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  // Made, or there: it must be a folder itself (not a link that appeared meanwhile).
  if (ec || lstat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    return tl::unexpected(
        "cannot make the output folder " + dir.string() + ": " +
        (ec ? ec.message() : std::string("something other than a folder is there")));
  }
  return {};
}

bool is_plain_file(const std::filesystem::path& path) {
  struct stat st {};
  return lstat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

unsigned shared_file_mode() {
  // umask can only be read by setting it; once, before the threads that write files start.
  static const unsigned mode = [] {
    const mode_t mask = umask(022);
    umask(mask);
    return 0666u & ~static_cast<unsigned>(mask);
  }();
  return mode;
}

tl::expected<void, std::string> fsync_folder(const std::filesystem::path& folder) {
  const int fd = open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return tl::unexpected(describe_errno("cannot open the folder", folder.string()));
  const bool synced = fsync(fd) == 0;
  const int error = errno;
  close(fd);
  if (!synced) {
    errno = error;
    return tl::unexpected(describe_errno("cannot flush the folder", folder.string()));
  }
  return {};
}

AtomicFile::AtomicFile(std::filesystem::path target, Durability durability, FileMode mode)
    : target_(std::move(target)), durability_(durability) {
  std::string pattern = target_.string() + ".tmp.XXXXXX";
  const int fd = mkstemp(pattern.data());
  if (fd < 0) {
    error_ = describe_errno("cannot create a temp file for", target_.string());
    return;
  }
  temp_path_ = pattern;
  if (mode != FileMode::owner_only &&
      fchmod(fd, mode == FileMode::shared ? shared_file_mode() : 0640) != 0) {
    error_ = describe_errno("cannot set the mode of", temp_path_);
    close(fd);
    return;
  }
  file_ = fdopen(fd, "wb");
  if (!file_) {
    error_ = describe_errno("cannot open", temp_path_);
    close(fd);
    return;
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 16);
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (!committed_ && !temp_path_.empty()) unlink(temp_path_.c_str());
}

void AtomicFile::write(std::string_view bytes) {
  if (!ok()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    error_ = describe_errno("cannot write", temp_path_);
  }
}

tl::expected<void, std::string> AtomicFile::commit() {
  if (!ok()) return tl::unexpected(error_);
  if (std::fflush(file_) != 0 ||
      (durability_ != Durability::none && fdatasync(fileno(file_)) != 0)) {
    return tl::unexpected(describe_errno("cannot flush", temp_path_));
  }
  const int closed = std::fclose(file_);
  file_ = nullptr;
  if (closed != 0) return tl::unexpected(describe_errno("cannot close", temp_path_));
  auto renamed = rename_durably(temp_path_, target_, durability_ == Durability::full);
  committed_ = renamed.has_value();
  return renamed;
}

tl::expected<void, std::string> publish_file(const std::filesystem::path& written,
                                             const std::filesystem::path& target,
                                             Durability durability) {
  const int fd = open(written.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return tl::unexpected(describe_errno("cannot open", written.string()));
  const bool synced = durability == Durability::none || fdatasync(fd) == 0;
  const int error = errno;
  close(fd);
  if (!synced) {
    errno = error;
    return tl::unexpected(describe_errno("cannot flush", written.string()));
  }
  return rename_durably(written.string(), target, durability == Durability::full);
}

tl::expected<void, std::string> copy_file_atomically(const std::filesystem::path& source,
                                                     const std::filesystem::path& target,
                                                     Durability durability) {
  const int fd = open(source.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return tl::unexpected(describe_errno("cannot read", source.string()));
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd);
    return tl::unexpected(source.string() + " is not a regular file");
  }
  AtomicFile out(target, durability);
  char buffer[1 << 16];
  ssize_t n = 0;
  while (out.ok() && (n = read(fd, buffer, sizeof buffer)) > 0) {
    out.write(std::string_view(buffer, static_cast<std::size_t>(n)));
  }
  const int error = n < 0 ? errno : 0;
  close(fd);
  if (error) {
    errno = error;
    return tl::unexpected(describe_errno("cannot read", source.string()));
  }
  return out.commit();
}

tl::expected<void, std::string> write_file_atomically(const std::filesystem::path& target,
                                                      std::string_view bytes, Durability durability,
                                                      FileMode mode) {
  AtomicFile file(target, durability, mode);
  file.write(bytes);
  return file.commit();
}

}  // namespace boomsim::server
