// The progress line: terminal output and the machine-readable protocol for boomsimd.
#include "server/run/progress.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>

namespace boomsim::server {

ProgressLine::ProgressLine() : tty_(isatty(STDERR_FILENO) == 1) {}

ProgressLine::ProgressLine(Quiet) : tty_(false), quiet_(true) {}

tl::expected<std::unique_ptr<ProgressLine>, std::string> ProgressLine::open() {
  auto line = std::make_unique<ProgressLine>();
  const char* value = std::getenv(kProgressFdVariable);
  if (!value) return line;
  const std::string text = value;
  unsetenv(kProgressFdVariable);
  int fd = -1;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), fd);
  if (ec != std::errc() || end != text.data() + text.size() || fd < 3 || fcntl(fd, F_GETFD) == -1) {
    return tl::unexpected(std::string(kProgressFdVariable) + "=" + text +
                          ": expected the number (3 or more) of an open file descriptor");
  }
  line->machine_ = fdopen(fd, "w");
  if (!line->machine_) {
    return tl::unexpected(std::string(kProgressFdVariable) + "=" + text +
                          ": the descriptor cannot be written");
  }
  return line;
}

ProgressLine::~ProgressLine() {
  if (machine_) std::fclose(machine_);
}

void ProgressLine::update(const char* stage, double fraction) {
  if (quiet_) return;
  std::lock_guard lock(mutex_);
  const int percent = static_cast<int>(100 * fraction);
  if (machine_ && (percent != last_percent_ || stage != last_stage_)) {
    std::fputs(progress_line(stage, fraction).c_str(), machine_);
    std::fflush(machine_);
    last_percent_ = percent;
    last_stage_ = stage;
  }
  if (!tty_) return;
  std::fprintf(stderr, "\r%-10s %3d%%", stage, percent);
  std::fflush(stderr);
}

void ProgressLine::done(const char* stage, const std::string& summary) {
  if (quiet_) return;
  std::lock_guard lock(mutex_);
  if (machine_) {
    std::fputs(progress_line(stage, 1).c_str(), machine_);
    std::fflush(machine_);
  }
  if (tty_) std::fprintf(stderr, "\r");
  std::fprintf(stderr, "%-10s %s\n", stage, summary.c_str());
}

}  // namespace boomsim::server
