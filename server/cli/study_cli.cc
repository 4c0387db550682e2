// `boomsim study validate|list|run|resume|status|collect`.
#include "server/cli/study_cli.h"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <optional>

#include "server/cli/command_line.h"
#include "server/cli/exit_codes.h"
#include "server/job/job.h"
#include "server/job/number_format.h"
#include "server/outputs/atomic_file.h"
#include "server/study/study.h"
#include "server/study/study_run.h"

namespace boomsim::server {

const char* const kStudyHelp =
    "usage: boomsim study validate STUDY        check it, print the variant count\n"
    "       boomsim study list STUDY            index and values of every variant (CSV)\n"
    "       boomsim study run STUDY [--out DIR] [--jobs N]\n"
    "       boomsim study resume DIR [--jobs N]\n"
    "       boomsim study status DIR [--json]\n"
    "       boomsim study collect DIR           write DIR/summary.csv and summary.json again\n"
    "run: every variant in this process on N threads (default: the CPUs it may use) into DIR\n"
    "(default ./boomsim-out/<name>/): DIR/runs/<index>/ per variant, published whole, a failed\n"
    "one recorded with its message; then DIR/summary.csv and summary.json. Into a DIR that\n"
    "holds the same study it runs only what is missing or failed (as resume does); a DIR\n"
    "holding another study is refused. Exit 0 when every variant has a result (failed ones\n"
    "included: `boomsim check DIR --expect` decides what passes), 1 when the study stopped.\n";

namespace {

namespace fs = std::filesystem;

std::optional<Study> load_study_or_print(const fs::path& path, std::string& text) {
  auto bytes = read_whole_file(path, /*follow_links=*/true, kMaxJobFileBytes + 1);
  if (!bytes) {
    std::cerr << "boomsim: " << bytes.error() << "\n";
    return std::nullopt;
  }
  text = *bytes;
  auto study = parse_study(text, path);
  if (!study) {
    std::cerr << study.error().message() << path.string() << ": " << study.error().problems.size()
              << " problem(s); nothing was run\n";
    return std::nullopt;
  }
  return std::move(*study);
}

int jobs_option(const CommandLine& cl) {
  return static_cast<int>(integer_option(cl, "--jobs", 1, 4096).value_or(available_cpus()));
}

// Runs what `folder` lacks, then the summary; prints the folder.
int run_and_collect(const StudyFolder& folder, int jobs) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<std::size_t> todo = variants_to_run(folder, /*include_failed=*/true);
  const std::size_t n = folder.study.variant_count();
  if (todo.size() < n)
    std::cerr << "study " << folder.study.name << ": " << n - todo.size() << " of " << n
              << " variants already have results; running the other " << todo.size() << "\n";
  auto outcome = run_variants(folder, todo, jobs, /*progress=*/true);
  if (!outcome) {
    std::cerr << "boomsim: study " << folder.study.name << " stopped: " << outcome.error() << "\n";
    return kExitOther;
  }
  auto counts = write_summary(folder);
  if (!counts) {
    std::cerr << "boomsim: " << counts.error() << "\n";
    return kExitOther;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "study " << folder.study.name << ": " << n << " variants: " << counts->completed
            << " completed, " << counts->failed << " failed, " << counts->missing << " missing; "
            << outcome->completed + outcome->failed << " run now in "
            << format_number(std::round(seconds * 100) / 100) << " s";
  if (outcome->busy) std::cerr << " (" << outcome->busy << " held by another runner, left to it)";
  std::cerr << "\n";
  std::cout << folder.dir.string() << "\n";
  return counts->missing == 0 || outcome->busy ? kExitOk : kExitOther;
}

}  // namespace

int command_study(const std::vector<std::string>& all) {
  if (all.empty()) throw UsageError{"study takes validate, list, run, resume, status or collect"};
  const std::string verb = all[0];
  const std::vector<std::string> args(all.begin() + 1, all.end());
  if (verb == "validate" || verb == "list") {
    const CommandLine cl = parse_command_line(args, {});
    if (cl.positional.size() != 1) throw UsageError{"study " + verb + " takes one study file"};
    const fs::path path = cl.positional[0];
    std::string text;
    const std::optional<Study> study = load_study_or_print(path, text);
    if (!study) return kExitInvalidJob;
    const std::size_t n = study->variant_count();
    if (verb == "validate") {
      std::cout << path.string() << ": valid study '" << study->name << "': " << n << " variants";
      std::string axes;
      for (const GridAxis& a : study->grid)
        axes += (axes.empty() ? "" : " x ") + std::to_string(a.values.size());
      if (!axes.empty()) std::cout << " (grid " << axes;
      if (study->samples > 0)
        std::cout << (axes.empty() ? " (" : ", ") << study->samples << " "
                  << to_string(study->method) << " samples";
      if (!axes.empty() || study->samples > 0) std::cout << ")";
      std::cout << " of " << study->base_source << "\n";
      return kExitOk;
    }
    std::cout << "index";
    for (const auto& [key, value] : study->values(0)) std::cout << "," << key;
    std::cout << "\n";
    for (std::size_t i = 0; i < n; ++i) {
      std::cout << i;
      for (const auto& [key, value] : study->values(i)) std::cout << "," << format_number(value);
      std::cout << "\n";
    }
    return kExitOk;
  }
  if (verb == "run") {
    const CommandLine cl = parse_command_line(args, {"--out", "--jobs"});
    if (cl.positional.size() != 1) throw UsageError{"study run takes one study file"};
    const int jobs = jobs_option(cl);
    std::string text;
    const std::optional<Study> study = load_study_or_print(cl.positional[0], text);
    if (!study) return kExitInvalidJob;
    const fs::path dir =
        cl.get("--out") ? fs::path(*cl.get("--out")) : fs::path("boomsim-out") / study->name;
    auto folder = open_study_folder(*study, text, dir);
    if (!folder) {
      std::cerr << "boomsim: " << folder.error() << "\n";
      return kExitOther;
    }
    return run_and_collect(*folder, jobs);
  }
  if (verb == "resume" || verb == "status" || verb == "collect") {
    const CommandLine cl = parse_command_line(
        args, verb == "resume" ? std::set<std::string>{"--jobs"} : std::set<std::string>{},
        verb == "status" ? std::set<std::string>{"--json"} : std::set<std::string>{});
    if (cl.positional.size() != 1) throw UsageError{"study " + verb + " takes one study folder"};
    auto folder = load_study_folder(cl.positional[0]);
    if (!folder) {
      std::cerr << "boomsim: " << folder.error() << "\n";
      return kExitOther;
    }
    if (verb == "resume") return run_and_collect(*folder, jobs_option(cl));
    if (verb == "collect") {
      auto counts = write_summary(*folder);
      if (!counts) {
        std::cerr << "boomsim: " << counts.error() << "\n";
        return kExitOther;
      }
      std::cout << folder->dir.string() << "\n";
      return kExitOk;
    }
    const VariantCounts c = count_variants(*folder);
    if (cl.has("--json")) {
      std::cout << "{\"study\": \"" << folder->study.name
                << "\", \"variants\": " << folder->study.variant_count()
                << ", \"completed\": " << c.completed << ", \"failed\": " << c.failed
                << ", \"missing\": " << c.missing << "}\n";
    } else {
      std::cout << folder->study.name << ": " << folder->study.variant_count()
                << " variants: " << c.completed << " completed, " << c.failed << " failed, "
                << c.missing << " missing\n";
    }
    return kExitOk;
  }
  throw UsageError{"unknown study command '" + verb +
                   "'; accepted: validate, list, run, resume, status, collect"};
}

}  // namespace boomsim::server
