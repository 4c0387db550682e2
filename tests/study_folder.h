// What tests read back from a study folder.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/temp_folder.h"

namespace boomsim::testing {

// The start time of every variant in `runs` that has a manifest, by index: a variant that ran
// again has another.
inline std::map<std::size_t, std::string> started_times(const std::filesystem::path& runs) {
  std::map<std::size_t, std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(runs, ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.' || !std::filesystem::exists(e.path() / "manifest.json"))
      continue;
    const auto m = nlohmann::json::parse(read_text(e.path() / "manifest.json"), nullptr, false);
    if (m.is_object() && m.contains("started")) out[std::stoul(name)] = m["started"];
  }
  return out;
}

}  // namespace boomsim::testing
