#include "server/cli/drawing_memory.h"

#include <sys/auxv.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <utility>

namespace boomsim::server {
namespace {

// The commands that load the render module: what draws figures, a report's pictures or a video.
bool draws(std::string_view command) {
  static constexpr std::array<std::string_view, 6> drawing = {"run",    "study",     "figures",
                                                              "report", "linearize", "stability"};
  for (std::string_view c : drawing)
    if (c == command) return true;
  return false;
}

}  // namespace

std::optional<std::string> drawing_tunables(std::string_view command, const char* tunables,
                                            const char* tune_malloc, std::string_view thp_enabled) {
  if (!draws(command) || (tune_malloc && std::string_view(tune_malloc) == "0")) return std::nullopt;
  // "[madvise]" or "[always]" selected: malloc's madvise is heard. "[never]", or no such file
  // (a kernel without transparent huge pages): it would not be.
  const bool huge_pages = thp_enabled.find("[madvise]") != std::string_view::npos ||
                          thp_enabled.find("[always]") != std::string_view::npos;
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 4> settings = {{
      {"glibc.malloc.hugetlb", "1"},
      {"glibc.malloc.mmap_threshold", "33554432"},
      {"glibc.malloc.trim_threshold", "1073741824"},
      {"glibc.malloc.top_pad", "67108864"},
  }};
  const std::string_view now = tunables ? tunables : "";
  std::string wanted(now);
  for (const auto& [name, value] : settings) {
    if (name == settings[0].first && !huge_pages) continue;
    if (now.find(name) != std::string_view::npos) continue;  // the user's own value stands
    if (!wanted.empty()) wanted += ':';
    wanted.append(name).append("=").append(value);
  }
  if (wanted == now) return std::nullopt;
  return wanted;
}

void restart_for_drawing(int argc, char** argv) {
  if (argc < 2 || getauxval(AT_SECURE) != 0) return;
  std::ifstream file("/sys/kernel/mm/transparent_hugepage/enabled");
  const std::string enabled{std::istreambuf_iterator<char>(file), {}};
  const auto tunables = drawing_tunables(argv[1], std::getenv("GLIBC_TUNABLES"),
                                         std::getenv("BOOMSIM_TUNE_MALLOC"), enabled);
  if (!tunables) return;
  if (setenv("GLIBC_TUNABLES", tunables->c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Not restarted (the binary is gone, or exec is not allowed here): run as we are.
}

}  // namespace boomsim::server
