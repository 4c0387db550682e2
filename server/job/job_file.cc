// Reading a job file: a folder, an unreadable or an invalid file are errors naming it.
#include "server/job/job_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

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
    std::ifstream in(*path, std::ios::binary);
    if (!in) {
      return tl::unexpected("boomsim: cannot read job file " + *path + ": " + std::strerror(errno) +
                            "\n");
    }
    std::ostringstream buf;
    buf << in.rdbuf();
    text = buf.str();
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
