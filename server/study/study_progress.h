// A study's progress on stderr: a bar rewritten in place on a terminal, a line every 10 %
// otherwise (the study runner's; one per run).
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace boomsim::server {

class StudyProgress {
 public:
  StudyProgress(std::string name, std::size_t total, bool enabled)
      : name_(std::move(name)),
        total_(total),
        enabled_(enabled),
        tty_(isatty(STDERR_FILENO) == 1),
        start_(std::chrono::steady_clock::now()) {}

  void show(std::size_t done, std::size_t failed, std::size_t running, bool last) {
    if (!enabled_) return;
    const std::size_t finished = done + failed;
    const int decile = total_ ? static_cast<int>(10 * finished / total_) : 10;
    if (!tty_ && !last && (decile == last_decile_ || finished == total_)) return;
    last_decile_ = decile;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::string eta = "ETA --";
    if (last) {
      char b[48];
      std::snprintf(b, sizeof b, "in %.1f s", elapsed);
      eta = b;
    } else if (finished > 0) {
      char b[48];
      std::snprintf(
          b, sizeof b, "ETA %.0f s",
          elapsed / static_cast<double>(finished) * static_cast<double>(total_ - finished));
      eta = b;
    }
    constexpr int kWidth = 24;
    const int filled = total_ ? static_cast<int>(kWidth * finished / total_) : kWidth;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "%sstudy %s [%s] %zu/%zu done, %zu failed, %zu running, %s%s",
                 tty_ ? "\r" : "", name_.c_str(), bar.c_str(), finished, total_, failed, running,
                 eta.c_str(), tty_ && !last ? "   " : "\n");
    std::fflush(stderr);
  }

 private:
  std::string name_;
  std::size_t total_;
  bool enabled_, tty_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace boomsim::server
