// Fuzzes server/study/study.cc: any bytes either give problems with positions or a study whose
// first and last variants are job texts the job parser reads (valid or with problems). Never a
// crash, a hang or a sanitizer report. Bytes after a line "#base" are the study's base job: the
// study is read beside it as base.toml, so the fuzzer reaches the base's own parse and the
// variant texts merged from it.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "server/study/study.h"

namespace {

std::filesystem::path folder_of_this_process() {
  return std::filesystem::temp_directory_path() /
         ("boomsim-study-fuzz-" + std::to_string(::getpid()));
}

// A folder of this process's for the base job, made once and removed at exit.
const std::filesystem::path& base_folder() {
  static const std::filesystem::path folder = [] {
    std::filesystem::create_directories(folder_of_this_process());
    std::atexit([] {
      std::error_code ignored;  // at exit, nothing is left to report it to
      std::filesystem::remove_all(folder_of_this_process(), ignored);
    });
    return folder_of_this_process();
  }();
  return folder;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace boomsim::server;
  std::string_view text(reinterpret_cast<const char*>(data), size);
  std::filesystem::path path = "fuzz.toml";
  constexpr std::string_view kBase = "\n#base\n";
  if (const std::size_t at = text.find(kBase); at != std::string_view::npos) {
    std::ofstream(base_folder() / "base.toml", std::ios::binary | std::ios::trunc)
        << text.substr(at + kBase.size());
    text = text.substr(0, at);
    path = base_folder() / "fuzz.toml";
  }
  // No controller plug-in is loaded: the fuzzer must not dlopen what its inputs name.
  auto study = parse_study(text, path, std::vector<std::filesystem::path>{});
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
