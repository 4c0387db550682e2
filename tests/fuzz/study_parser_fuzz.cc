// Fuzzes server/study/study.cc: any bytes either give problems with positions or a study whose
// first and last variants are job texts the job parser reads (valid or with problems). Never a
// crash, a hang or a sanitizer report.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "server/study/study.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace boomsim::server;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto study = parse_study(text, "fuzz.toml");
  if (!study) {
    if (study.error().problems.empty()) std::abort();  // an error must say what is wrong
    return 0;
  }
  const std::size_t n = study->variant_count();
  if (n == 0 || n > kMaxVariants) std::abort();
  for (std::size_t i : {std::size_t{0}, n - 1}) {
    auto job = variant_job(*study, i);
    if (!job && job.error().problems.empty()) std::abort();
  }
  return 0;
}
