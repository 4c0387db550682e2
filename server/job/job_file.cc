// Reading a job file: a folder, an unreadable or an invalid file are errors naming it.
#include "server/job/job_file.h"

#include <sys/stat.h>

#include <filesystem>

#include "server/base/atomic_file.h"

namespace boomsim::server {

tl::expected<LoadedJob, std::string> load_job(
    const std::optional<std::string>& path,
    const std::optional<std::vector<std::filesystem::path>>& plugin_dirs) {
  std::string text(default_job_text());
  std::string source(default_job_source());
  if (path) {
    source = *path;
    std::error_code ec;
    if (std::filesystem::is_directory(*path, ec)) {
      return tl::unexpected("boomsim: " + *path + ": is a folder, expected a job file (TOML)\n");
    }
    // The size is checked before a byte is read (a 3 GB file took 39 s and 6.4 GB to refuse),
    // and the read is bounded too (a path like /dev/zero has no size).
    struct stat st {};
    if (stat(path->c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        static_cast<std::size_t>(st.st_size) > kMaxJobFileBytes) {
      return tl::unexpected(*path + ":1:1: (file): it has " + std::to_string(st.st_size) +
                            " bytes; accepted: at most " + std::to_string(kMaxJobFileBytes) +
                            " bytes\nboomsim: " + *path + ": invalid job (1 problem)\n");
    }
    auto bytes = read_whole_file(*path, /*follow_links=*/true, kMaxJobFileBytes);
    if (!bytes) return tl::unexpected("boomsim: cannot read job file: " + bytes.error() + "\n");
    text = std::move(*bytes);
  }
  JobContext context{{}, plugin_dirs};
  if (path) context.folder = std::filesystem::absolute(*path).parent_path();
  auto job = load_job_text(std::move(text), source, context);
  if (!job) {
    const std::size_t n = job.error().problems.size();
    return tl::unexpected(job.error().message() + "boomsim: " + source + ": invalid job (" +
                          std::to_string(n) + (n == 1 ? " problem)\n" : " problems)\n"));
  }
  return std::move(*job);
}

tl::expected<LoadedJob, JobError> load_job_text(std::string text, std::string source,
                                                const JobContext& context) {
  auto job = parse_job(text, source, context);
  if (!job) return tl::unexpected(std::move(job.error()));
  std::vector<JobWarning> warnings = job_warnings(text, source, *job);
  return LoadedJob{std::move(*job), std::move(text), std::move(source), std::move(warnings)};
}

}  // namespace boomsim::server
