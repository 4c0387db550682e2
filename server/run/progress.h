// The progress protocol between `boomsim run` and boomsimd: one line "STAGE FRACTION\n" per
// change, on the file descriptor that $BOOMSIM_PROGRESS_FD names; and the terminal's progress
// line. Writer and reader both use this header.
#pragma once

#include <charconv>
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include <tl/expected.hpp>

namespace boomsim::server {

inline constexpr const char* kProgressFdVariable = "BOOMSIM_PROGRESS_FD";

struct ProgressUpdate {
  std::string stage;  // simulate, figures, video, ...
  double fraction;    // 0..1 within the stage
};

// "simulate 0.250\n"
inline std::string progress_line(std::string_view stage, double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, " %.3f\n", fraction);
  return std::string(stage) + buf;
}

// One line without its newline; nullopt for anything that is not STAGE FRACTION with a stage of
// lower-case letters and a fraction from 0 to 1 (a worker's pipe is not trusted).
inline std::optional<ProgressUpdate> parse_progress_line(std::string_view line) {
  const std::size_t space = line.find(' ');
  if (space == 0 || space == std::string_view::npos || space > 32) return std::nullopt;
  for (char c : line.substr(0, space)) {
    if (c < 'a' || c > 'z') return std::nullopt;
  }
  double fraction = 0;
  const char* first = line.data() + space + 1;
  const char* last = line.data() + line.size();
  const auto [end, ec] = std::from_chars(first, last, fraction);
  if (ec != std::errc() || end != last || !(fraction >= 0 && fraction <= 1)) return std::nullopt;
  return ProgressUpdate{std::string(line.substr(0, space)), fraction};
}

// Progress on a terminal as one rewritten line, and for boomsimd as protocol lines on the file
// descriptor $BOOMSIM_PROGRESS_FD names (checked: an open descriptor, else an error).
class ProgressLine {
 public:
  // Reads and unsets $BOOMSIM_PROGRESS_FD.
  static tl::expected<std::unique_ptr<ProgressLine>, std::string> open();
  // Terminal only.
  ProgressLine();
  // Silent: neither a terminal line nor summaries (a study's variants, run many at once).
  struct Quiet {};
  explicit ProgressLine(Quiet);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  void update(const char* stage, double fraction);
  void done(const char* stage, const std::string& summary);

 private:
  std::mutex mutex_;  // figures and video report from their own threads
  bool tty_;
  bool quiet_ = false;
  std::FILE* machine_ = nullptr;
  int last_percent_ = -1;
  std::string last_stage_;
};

}  // namespace boomsim::server
