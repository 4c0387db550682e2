// Fuzzes the other parsers of the one validator (server/job/validator.cc): the daemon config and
// expectations files. Any bytes either give a config or outcome, or problems that each name a
// position. Never a crash, a hang or a sanitizer report.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "server/daemon/daemon.h"
#include "server/outputs/check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace boomsim::server;
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto config = parse_daemon_config(text, "fuzz.toml");
  if (!config && config.error().rfind("fuzz.toml:", 0) != 0) std::abort();
  static const nlohmann::json metrics = {
      {"settling_time", {{"theta2", 0.29}}},
      {"lyapunov_check", {{"passed", true}, {"worst_violation", 0.0}}},
      {"final", {{"x", -1e-9}, {"y", nullptr}}}};
  auto outcome = check_metrics(metrics, text, "fuzz.toml");
  if (!outcome) {
    if (outcome.error().problems.empty()) std::abort();
    for (const std::string& p : outcome.error().problems) {
      if (p.rfind("fuzz.toml:", 0) != 0) std::abort();
    }
  }
  return 0;
}
