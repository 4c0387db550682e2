// Reading a job file: a folder, an unreadable or an invalid file are errors naming it.
#include "server/job/job_file.h"

#include <filesystem>

#include "server/outputs/atomic_file.h"

namespace boomsim::server {

tl::expected<LoadedJob, std::string> load_job(const std::optional<std::string>& path) {
  std::string text(default_job_text());
  std::string source = "(embedded paper job)";
  if (path) {
    source = *path;
    std::error_code ec;
    if (std::filesystem::is_directory(*path, ec)) {
      return tl::unexpected("boomsim: " + *path + ": is a folder, expected a job file (TOML)\n");
    }
    // Bounded: a job file is at most kMaxJobFileBytes (a path like /dev/zero must not be read
    // for ever); parse_job reports a file over the limit with its size.
    auto bytes = read_whole_file(*path, /*follow_links=*/true, 64 * kMaxJobFileBytes);
    if (!bytes) return tl::unexpected("boomsim: cannot read job file: " + bytes.error() + "\n");
    text = std::move(*bytes);
  }
  auto job = parse_job(text, source);
  if (!job) {
    const std::size_t n = job.error().problems.size();
    return tl::unexpected(job.error().message() + "boomsim: " + source + ": invalid job (" +
                          std::to_string(n) + (n == 1 ? " problem)\n" : " problems)\n"));
  }
  return LoadedJob{*job, text, source};
}

}  // namespace boomsim::server
