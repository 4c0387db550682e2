#include "server/cli/huge_pages.h"

#include <sys/auxv.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace boomsim::server {
namespace {

constexpr std::string_view kSetting = "glibc.malloc.hugetlb";

// The commands that load the render module: what draws figures, a report's pictures or a video.
bool draws(std::string_view command) {
  static constexpr std::array<std::string_view, 6> drawing = {"run",    "study",     "figures",
                                                              "report", "linearize", "stability"};
  for (std::string_view c : drawing)
    if (c == command) return true;
  return false;
}

}  // namespace

std::optional<std::string> huge_page_tunables(std::string_view command, const char* tunables,
                                              std::string_view thp_enabled) {
  if (!draws(command)) return std::nullopt;
  // "[madvise]" or "[always]" is selected: malloc's madvise is heard. "[never]", or no such file
  // (a kernel without transparent huge pages): it would not be.
  if (thp_enabled.find("[madvise]") == std::string_view::npos &&
      thp_enabled.find("[always]") == std::string_view::npos)
    return std::nullopt;
  const std::string_view now = tunables ? tunables : "";
  if (now.find(kSetting) != std::string_view::npos) return std::nullopt;
  std::string wanted(now);
  if (!wanted.empty()) wanted += ':';
  return wanted.append(kSetting).append("=1");
}

void restart_with_huge_pages(int argc, char** argv) {
  if (argc < 2 || getauxval(AT_SECURE) != 0) return;
  std::ifstream file("/sys/kernel/mm/transparent_hugepage/enabled");
  const std::string enabled{std::istreambuf_iterator<char>(file), {}};
  const auto tunables = huge_page_tunables(argv[1], std::getenv("GLIBC_TUNABLES"), enabled);
  if (!tunables) return;
  if (setenv("GLIBC_TUNABLES", tunables->c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Not restarted (the binary is gone, or exec is not allowed here): run as we are.
}

}  // namespace boomsim::server
