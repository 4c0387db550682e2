#include "server/cli/job_argument.h"

#include <iostream>

namespace boomsim::server {

std::optional<LoadedJob> load_job_argument(const CommandLine& cl) {
  if (cl.positional.size() > 1) {
    throw UsageError{"only one job file may be given, got '" + cl.positional[0] + "' and '" +
                     cl.positional[1] + "'"};
  }
  auto loaded =
      load_job(cl.positional.empty() ? std::nullopt : std::optional<std::string>(cl.positional[0]));
  if (!loaded) {
    std::cerr << loaded.error();
    return std::nullopt;
  }
  return std::move(*loaded);
}

}  // namespace boomsim::server
