#include "server/base/drawing_memory.h"

#include <sys/auxv.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <utility>

#include "server/base/self_exec.h"

namespace boomsim::server {
namespace {

constexpr const char* kTunables = "GLIBC_TUNABLES";
// Set for the restarted process only: "-" where the user had no GLIBC_TUNABLES, else "+" and
// the user's value.
constexpr const char* kUsersTunables = "BOOMSIM_USERS_GLIBC_TUNABLES";

// What the restarted process's malloc took (set once, before any thread).
std::optional<std::string>& restarted_with() {
  static std::optional<std::string> value;
  return value;
}

bool any_of(std::string_view word, std::initializer_list<std::string_view> words) {
  return std::find(words.begin(), words.end(), word) != words.end();
}

std::string thp_enabled() {
  std::ifstream file("/sys/kernel/mm/transparent_hugepage/enabled");  // closed before any exec
  return {std::istreambuf_iterator<char>(file), {}};
}

// GLIBC_TUNABLES as `users` says it was ("-": unset; "+VALUE"), and no marker.
void put_back(std::string_view users) {
  if (users.starts_with('+'))
    setenv(kTunables, std::string(users.substr(1)).c_str(), 1);
  else
    unsetenv(kTunables);
  unsetenv(kUsersTunables);
}

}  // namespace

bool command_draws(const std::vector<std::string_view>& args) {
  if (args.empty()) return false;
  for (std::string_view a : args)
    if (a == "--help" || a == "-h") return false;
  const std::string_view command = args[0];
  if (command == "study")
    return args.size() > 1 && any_of(args[1], {"run", "resume", "report", "run-task"});
  if (command == "run") {
    for (std::size_t i = 1; i + 1 < args.size(); ++i) {
      if (args[i] != "--only") continue;
      const std::string_view list = args[i + 1];
      return list.find("figures") != std::string_view::npos ||
             list.find("video") != std::string_view::npos ||
             list.find("report") != std::string_view::npos;
    }
    return true;
  }
  return any_of(command, {"figures", "report", "linearize", "stability", "__study-variant"});
}

std::optional<std::string> drawing_tunables(const char* tunables, const char* tune_malloc,
                                            std::string_view thp_enabled) {
  if (tune_malloc && std::string_view(tune_malloc) == "0") return std::nullopt;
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
  if (const char* users = std::getenv(kUsersTunables)) {  // the restarted process
    const char* taken = std::getenv(kTunables);
    restarted_with() = taken ? std::optional<std::string>(taken) : std::nullopt;
    put_back(users);
    return;
  }
  if (argc < 2 || getauxval(AT_SECURE) != 0) return;
  if (!command_draws(std::vector<std::string_view>(argv + 1, argv + argc))) return;
  const char* now = std::getenv(kTunables);
  const auto tunables = drawing_tunables(now, std::getenv("BOOMSIM_TUNE_MALLOC"), thp_enabled());
  if (!tunables) return;
  const std::string users = now ? std::string("+") + now : std::string("-");
  if (setenv(kUsersTunables, users.c_str(), 1) != 0 ||
      setenv(kTunables, tunables->c_str(), 1) != 0) {
    put_back(users);
    return;
  }
  exec_self(argv);
  // Not restarted (exec is not allowed here): run as we are, the environment as it was.
  put_back(users);
}

std::optional<std::string> glibc_tunables_in_effect() {
  if (restarted_with()) return restarted_with();
  const char* now = std::getenv(kTunables);
  return now ? std::optional<std::string>(now) : std::nullopt;
}

}  // namespace boomsim::server
