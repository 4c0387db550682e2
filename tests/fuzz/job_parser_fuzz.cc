// Fuzzes server/job/job.cc: any bytes either give problems with positions or a job whose resolved
// TOML parses back to the same job. Never a crash, a hang or a sanitizer report.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string_view>
#include <vector>

#include "server/job/job.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace boomsim::server;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // No controller plug-in is loaded: the fuzzer must not dlopen what its inputs name.
  const JobContext no_plugins{{}, std::vector<std::filesystem::path>{}};
  auto job = parse_job(text, "fuzz.toml", no_plugins);
  if (!job) {
    if (job.error().problems.empty()) std::abort();  // an error must say what is wrong
    return 0;
  }
  auto again = parse_job(resolved_job_toml(*job), "resolved.toml", no_plugins);
  if (!again || !(*again == *job)) {
    std::fprintf(stderr, "resolved job does not read back:\n%s\n", resolved_job_toml(*job).c_str());
    std::abort();
  }
  return 0;
}
