// `boomsim study validate|list|run|submit|run-task|resume|status|collect`: one function a verb,
// found by name in a table.
#include "server/cli/study_cli.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <set>
#include <string_view>

#include <nlohmann/json.hpp>

#include "server/base/atomic_file.h"
#include "server/base/command_line.h"
#include "server/base/exit_codes.h"
#include "server/base/number_format.h"
#include "server/job/job.h"
#include "server/study/slurm.h"
#include "server/study/study.h"
#include "server/study/study_report.h"
#include "server/study/study_run.h"
#include "server/study/study_warnings.h"

namespace boomsim::server {

const char* const kStudyHelp =
    "usage: boomsim study validate STUDY [--strict]  check it, print the variant count\n"
    "       boomsim study list STUDY            index and values of every variant (CSV)\n"
    "       boomsim study run STUDY [--out DIR] [--jobs N] [--expect E.toml]\n"
    "       boomsim study report DIR [--expect E.toml]   the figures and report.html again\n"
    "       boomsim study resume DIR [--jobs N]\n"
    "       boomsim study status DIR [--json]\n"
    "       boomsim study collect DIR           write DIR/summary.csv and summary.json again\n"
    "       boomsim study submit STUDY --slurm [--out DIR] [SLURM OPTIONS] [-- SBATCH ARGS]\n"
    "       boomsim study resume DIR --slurm [SLURM OPTIONS] [-- SBATCH ARGS]\n"
    "       boomsim study run-task DIR --submission S --task K   (what an array task runs)\n"
    "run: every variant in this process on N threads (default: the CPUs it may use) into DIR\n"
    "(default ./boomsim-out/<name>/): DIR/runs/<index>/ per variant, published whole, a failed\n"
    "one recorded with its message; then DIR/summary.csv and summary.json. Into a DIR that\n"
    "holds the same study it runs only what is missing or failed (as resume does); a DIR\n"
    "holding another study is refused. Exit 0 when every variant has a result (failed ones\n"
    "included: `boomsim check DIR --expect` decides what passes), 1 when the study stopped.\n"
    "--expect (run, report): the report says who passes E.toml's expectations, outlines on\n"
    "each heatmap the cells where one holds for every value of the other axes, and draws its\n"
    "bounds across the scatter plots; a bad E.toml is exit 2 after the variants ran.\n"
    "submit: the variants as Slurm array tasks (--tasks M, default one per 64 variants;\n"
    "--throttle K: at most K at once; --time T and --partition P for each task;\n"
    "--cpus-per-task C, default 1) and a collect job (afterany) that writes the summary.\n"
    "DIR must be on a file system every node sees: a DIR under /tmp, /var/tmp, /dev/shm or\n"
    "/run is refused unless --allow-local. --parsable prints ARRAY_IDS;COLLECT_ID only.\n"
    "resume --slurm submits the missing and failed variants again; while the last submission\n"
    "is queued it is refused, and so it is when squeue does not answer, unless --force.\n"
    "status counts completed, failed, running, pending and missing variants (from the folders\n"
    "and squeue).\n"
    "validate prints a warning for an axis whose every value gives its own key a warning (e.g.\n"
    "a sample_period of [1, 2, 5]: ms? the unit is s); --strict makes them errors (exit 2).\n";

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

// The expectations file of --expect, read (its checks come after the variants), or why not.
struct ExpectFile {
  std::string path, text;
};
std::optional<ExpectFile> expect_option(const CommandLine& cl, bool& unreadable) {
  const std::optional<std::string> path = cl.get("--expect");
  if (!path) return std::nullopt;
  auto text = read_whole_file(*path, /*follow_links=*/true, kMaxJobFileBytes);
  if (!text) {
    std::cerr << "boomsim: expectations: " << text.error() << "\n";
    unreadable = true;
    return std::nullopt;
  }
  return ExpectFile{*path, *text};
}

// After the summary: the videos video_for asks for, then the figures and report.html, with
// who passes the expectations of `expect` where given (its problems printed, exit 2).
bool videos_and_report(const StudyFolder& folder, const std::optional<ExpectFile>& expect = {},
                       int* exit_code = nullptr) {
  if (auto v = render_study_videos(folder); !v) {
    std::cerr << "boomsim: video_for: " << v.error() << "\n";
    return false;
  }
  std::optional<ReportExpectations> shown;
  if (expect) {
    auto checked = check_study_verdicts(folder, expect->text, expect->path);
    if (!checked) {
      std::cerr << (checked.error().of_the_folder
                        ? "boomsim: " + checked.error().problems.front() + "\n"
                        : checked.error().message());
      if (exit_code) *exit_code = checked.error().of_the_folder ? kExitOther : kExitInvalidJob;
      return false;
    }
    std::cerr << "study " << folder.study.name << ": " << expect->path << ": "
              << checked->outcome.passed.size() << " expectations met, "
              << checked->outcome.failed.size() << " not met (boomsim check " << folder.dir.string()
              << " --expect " << expect->path << " says who passes)\n";
    shown = ReportExpectations{expect->path, std::move(*checked)};
  }
  if (auto r = write_study_report(folder, shown ? &*shown : nullptr); !r) {
    std::cerr << "boomsim: the study report: " << r.error() << "\n";
    return false;
  }
  return true;
}

// Runs what `folder` lacks, then the summary, the videos and the report; prints the folder.
int run_and_collect(const StudyFolder& folder, int jobs,
                    const std::optional<ExpectFile>& expect = {}) {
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
  int report_exit = kExitOther;
  if (!videos_and_report(folder, expect, &report_exit)) return report_exit;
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

// The Slurm options of submit and resume --slurm.
const std::set<std::string> kSlurmOptions = {"--partition", "--tasks", "--throttle", "--time",
                                             "--cpus-per-task"};
const std::set<std::string> kSlurmFlags = {"--slurm", "--parsable", "--allow-local", "--force"};

// The Slurm options of the command line, and sbatch's arguments after "--".
SubmitOptions submit_options(const CommandLine& cl, std::vector<std::string> extra) {
  SubmitOptions o;
  o.partition = cl.get("--partition").value_or("");
  o.time = cl.get("--time").value_or("");
  o.tasks = integer_option(cl, "--tasks", 1, 100'000'000).value_or(0);
  o.throttle = integer_option(cl, "--throttle", 1, 100'000'000).value_or(0);
  o.cpus_per_task = integer_option(cl, "--cpus-per-task", 1, 4096).value_or(1);
  o.allow_local = cl.has("--allow-local");
  o.extra = std::move(extra);
  return o;
}

// Submits what `folder` lacks (missing, and failed variants) to Slurm; prints the job ids.
int submit(const StudyFolder& folder, const CommandLine& cl, SubmitOptions o) {
  if (!cl.has("--slurm"))
    throw UsageError{
        "a study is submitted to Slurm: give --slurm (boomsim has no scheduler of its "
        "own; `study run` runs it on this machine)"};
  if (auto problem = submit_problem(folder.dir, o)) {
    std::cerr << "boomsim: " << *problem << "\n";
    return kExitOther;
  }
  const StudyStatus status = study_status(folder);
  if (!status.queued_jobs.empty()) {
    std::string ids;
    for (const std::string& id : status.queued_jobs) ids += (ids.empty() ? "" : ", ") + id;
    std::cerr << "boomsim: submission " << *status.submission << " of study " << folder.study.name
              << " is still queued or running (jobs " << ids
              << "): wait for it, or scancel it, before submitting again\n";
    return kExitOther;
  }
  // Not knowing what is queued is not "nothing is": its variants would run twice.
  if (!status.slurm_note.empty() && !cl.has("--force")) {
    std::cerr << "boomsim: cannot tell whether submission " << *status.submission << " of study "
              << folder.study.name << " is still queued: " << status.slurm_note
              << "; submitting now could run its variants twice: try again when squeue answers, "
              << "or give --force if you know that none of its jobs is queued\n";
    return kExitOther;
  }
  std::error_code ec;
  o.boomsim = fs::read_symlink("/proc/self/exe", ec);
  if (ec) {
    std::cerr << "boomsim: cannot find this executable: " << ec.message() << "\n";
    return kExitOther;
  }
  const std::vector<std::size_t> todo = variants_to_run(folder, /*include_failed=*/true);
  if (todo.empty()) {
    std::cerr << "study " << folder.study.name << ": every variant has a result; nothing to "
              << "submit\n";
    std::cout << folder.dir.string() << "\n";
    return kExitOk;
  }
  auto sub = submit_study(folder, todo, o);
  if (!sub) {
    std::cerr << "boomsim: " << sub.error() << "\n";
    return kExitOther;
  }
  std::string arrays;
  for (const std::string& id : sub->array_ids) arrays += (arrays.empty() ? "" : ",") + id;
  if (cl.has("--parsable")) {
    std::cout << arrays << ";" << sub->collect_id << "\n";
    return kExitOk;
  }
  std::cout << "study " << folder.study.name << ": submission " << sub->number << ", "
            << sub->variants << " variants as " << sub->tasks << " array tasks: job"
            << (sub->array_ids.size() > 1 ? "s " : " ") << arrays << "; collect job "
            << sub->collect_id << " (after any)\n"
            << "watch it with: boomsim study status " << shell_quote(folder.dir.string()) << "\n";
  return kExitOk;
}

// A study folder, or nullopt after saying why it is not one.
std::optional<StudyFolder> load_folder_or_print(const fs::path& dir) {
  auto folder = load_study_folder(dir);
  if (!folder) {
    std::cerr << "boomsim: " << folder.error() << "\n";
    return std::nullopt;
  }
  return std::move(*folder);
}

// The folder a study file runs into: --out, else ./boomsim-out/<name>/.
fs::path out_dir(const CommandLine& cl, const Study& study) {
  return cl.get("--out") ? fs::path(*cl.get("--out")) : fs::path("boomsim-out") / study.name;
}

// Each verb gets its arguments before "--" and, for submit and resume --slurm, sbatch's after it.
using Args = std::vector<std::string>;

// `study validate STUDY`: the variant count, the grid's shape and the samples.
int verb_validate(const Args& args, const Args&) {
  const CommandLine cl = parse_command_line(args, {}, {"--strict"});
  if (cl.positional.size() != 1) throw UsageError{"study validate takes one study file"};
  const fs::path path = cl.positional[0];
  std::string text;
  const std::optional<Study> study = load_study_or_print(path, text);
  if (!study) return kExitInvalidJob;
  const std::vector<JobWarning> warnings = study_warnings(*study);
  std::cerr << warnings_text(warnings);
  if (cl.has("--strict") && !warnings.empty()) {
    std::cerr << path.string() << ": " << warnings.size()
              << " warning(s), errors under --strict; nothing was run\n";
    return kExitInvalidJob;
  }
  std::cout << path.string() << ": valid study '" << study->name << "': " << study->variant_count()
            << " variants";
  std::string axes;
  for (const GridAxis& a : study->grid)
    axes += (axes.empty() ? "" : " x ") + std::to_string(a.values.size());
  if (!axes.empty()) std::cout << " (grid " << axes;
  if (study->samples > 0)
    std::cout << (axes.empty() ? " (" : ", ") << study->samples << " " << to_string(study->method)
              << " samples";
  if (!axes.empty() || study->samples > 0) std::cout << ")";
  std::cout << " of " << study->base_source << "\n";
  return kExitOk;
}

// `study list STUDY`: index and values of every variant, as CSV.
int verb_list(const Args& args, const Args&) {
  const CommandLine cl = parse_command_line(args, {});
  if (cl.positional.size() != 1) throw UsageError{"study list takes one study file"};
  std::string text;
  const std::optional<Study> study = load_study_or_print(cl.positional[0], text);
  if (!study) return kExitInvalidJob;
  std::cout << "index";
  for (const auto& [key, value] : study->values(0)) std::cout << "," << key;
  std::cout << "\n";
  for (std::size_t i = 0; i < study->variant_count(); ++i) {
    std::cout << i;
    for (const auto& [key, value] : study->values(i)) std::cout << "," << format_number(value);
    std::cout << "\n";
  }
  return kExitOk;
}

// `study run STUDY [--out DIR] [--jobs N]`: every variant in this process.
int verb_run(const Args& args, const Args&) {
  const CommandLine cl = parse_command_line(args, {"--out", "--jobs", "--expect"});
  if (cl.positional.size() != 1) throw UsageError{"study run takes one study file"};
  const int jobs = jobs_option(cl);
  bool unreadable = false;
  const std::optional<ExpectFile> expect = expect_option(cl, unreadable);
  if (unreadable) return kExitInvalidJob;
  std::string text;
  const std::optional<Study> study = load_study_or_print(cl.positional[0], text);
  if (!study) return kExitInvalidJob;
  auto folder = open_study_folder(*study, text, out_dir(cl, *study));
  if (!folder) {
    std::cerr << "boomsim: " << folder.error() << "\n";
    return kExitOther;
  }
  return run_and_collect(*folder, jobs, expect);
}

// `study report DIR [--expect E.toml]`: the figures and report.html again, from the summary.
int verb_report(const Args& args, const Args&) {
  const CommandLine cl = parse_command_line(args, {"--expect"});
  if (cl.positional.size() != 1) throw UsageError{"study report takes one study folder"};
  bool unreadable = false;
  const std::optional<ExpectFile> expect = expect_option(cl, unreadable);
  if (unreadable) return kExitInvalidJob;
  const std::optional<StudyFolder> folder = load_folder_or_print(cl.positional[0]);
  if (!folder) return kExitOther;
  int exit_code = kExitOther;
  if (!videos_and_report(*folder, expect, &exit_code)) return exit_code;
  std::cout << (folder->dir / "report.html").string() << "\n";
  return kExitOk;
}

// `study submit STUDY --slurm [--out DIR] [SLURM OPTIONS] [-- SBATCH ARGS]`.
int verb_submit(const Args& args, const Args& extra) {
  std::set<std::string> options = kSlurmOptions;
  options.insert("--out");
  const CommandLine cl = parse_command_line(args, options, kSlurmFlags);
  if (cl.positional.size() != 1) throw UsageError{"study submit takes one study file"};
  std::string text;
  const std::optional<Study> study = load_study_or_print(cl.positional[0], text);
  if (!study) return kExitInvalidJob;
  const SubmitOptions o = submit_options(cl, extra);
  if (!cl.has("--slurm")) return submit(StudyFolder{}, cl, o);  // the usage error
  const fs::path dir = out_dir(cl, *study);
  // Refused before the folder is made.
  if (auto problem = submit_problem(dir, o)) {
    std::cerr << "boomsim: " << *problem << "\n";
    return kExitOther;
  }
  auto folder = open_study_folder(*study, text, dir);
  if (!folder) {
    std::cerr << "boomsim: " << folder.error() << "\n";
    return kExitOther;
  }
  return submit(*folder, cl, o);
}

// `study run-task DIR --submission S --task K`: what an array task runs.
int verb_run_task(const Args& args, const Args&) {
  const CommandLine cl = parse_command_line(args, {"--submission", "--task", "--jobs"});
  const auto s = integer_option(cl, "--submission", 1, 1'000'000);
  const auto task = integer_option(cl, "--task", 0, 100'000'000);
  if (cl.positional.size() != 1 || !s || !task)
    throw UsageError{"study run-task takes DIR --submission S --task K"};
  const std::optional<StudyFolder> folder = load_folder_or_print(cl.positional[0]);
  if (!folder) return kExitOther;
  auto todo = task_variants(*folder, static_cast<int>(*s), *task);
  if (!todo) {
    std::cerr << "boomsim: " << todo.error() << "\n";
    return kExitOther;
  }
  // The CPUs Slurm gave this task, else those this process may use.
  int jobs = available_cpus();
  if (const char* c = std::getenv("SLURM_CPUS_PER_TASK"))
    jobs = static_cast<int>(parse_integer(c, 1, 4096).value_or(jobs));
  if (cl.get("--jobs")) jobs = jobs_option(cl);
  std::cerr << "study " << folder->study.name << ": submission " << *s << ", task " << *task << ": "
            << todo->size() << " variants on " << jobs << " threads\n";
  auto outcome = run_variants(*folder, *todo, jobs, /*progress=*/true);
  if (!outcome) {
    std::cerr << "boomsim: study " << folder->study.name << " stopped: " << outcome.error() << "\n";
    return kExitOther;
  }
  return kExitOk;
}

// `study resume DIR [--jobs N]`, or with --slurm as array tasks.
int verb_resume(const Args& args, const Args& extra) {
  std::set<std::string> options = kSlurmOptions;
  options.insert("--jobs");
  const CommandLine cl = parse_command_line(args, options, kSlurmFlags);
  if (cl.positional.size() != 1) throw UsageError{"study resume takes one study folder"};
  const std::optional<StudyFolder> folder = load_folder_or_print(cl.positional[0]);
  if (!folder) return kExitOther;
  if (cl.has("--slurm")) return submit(*folder, cl, submit_options(cl, extra));
  for (const std::string& o : kSlurmOptions)
    if (cl.get(o)) throw UsageError{o + " is a Slurm option: give --slurm with it"};
  return run_and_collect(*folder, jobs_option(cl));
}

// `study collect DIR [--submission S]`: the summary, the videos and the report again.
int verb_collect(const Args& args, const Args&) {
  const CommandLine cl = parse_command_line(args, {"--submission"}, {});
  if (cl.positional.size() != 1) throw UsageError{"study collect takes one study folder"};
  const std::optional<StudyFolder> folder = load_folder_or_print(cl.positional[0]);
  if (!folder) return kExitOther;
  auto counts = write_summary(*folder);
  if (!counts) {
    std::cerr << "boomsim: " << counts.error() << "\n";
    return kExitOther;
  }
  std::cerr << "study " << folder->study.name << ": " << folder->study.variant_count()
            << " variants: " << counts->completed << " completed, " << counts->failed << " failed, "
            << counts->missing << " missing\n";
  if (!videos_and_report(*folder)) return kExitOther;
  if (const auto s = integer_option(cl, "--submission", 1, 1'000'000)) {
    // What the collect job of submission S found, for status.
    const nlohmann::json done = {
        {"completed", counts->completed}, {"failed", counts->failed}, {"missing", counts->missing}};
    if (auto w = write_file_atomically(
            folder->dir / "slurm" / std::to_string(*s) / "collected.json", done.dump() + "\n");
        !w) {
      std::cerr << "boomsim: " << w.error() << "\n";
      return kExitOther;
    }
  }
  std::cout << folder->dir.string() << "\n";
  return kExitOk;
}

// What `study status` shows as missing: the variants without a result that Slurm does not hold.
std::size_t unqueued_missing(const StudyStatus& st) {
  const std::size_t queued = st.running + st.pending;
  return st.counts.missing - std::min(queued, st.counts.missing);
}

void print_status_json(const StudyFolder& folder, const StudyStatus& st) {
  nlohmann::json j = {
      {"study", folder.study.name},
      {"variants", folder.study.variant_count()},
      {"completed", st.counts.completed},
      {"failed", st.counts.failed},
      {"envelope", st.counts.envelope},
      {"running", st.running},
      {"pending", st.pending},
      {"missing", unqueued_missing(st)},
      {"submission", st.submission ? nlohmann::json(*st.submission) : nlohmann::json(nullptr)},
      {"queued_jobs", st.queued_jobs}};
  if (!st.slurm_note.empty()) j["note"] = st.slurm_note;
  std::cout << j.dump() << "\n";
}

void print_status(const StudyFolder& folder, const StudyStatus& st) {
  std::cout << folder.study.name << ": " << folder.study.variant_count()
            << " variants: " << st.counts.completed << " completed, " << st.counts.failed
            << " failed, ";
  if (st.counts.envelope) std::cout << st.counts.envelope << " left the envelope, ";
  if (st.submission) std::cout << st.running << " running, " << st.pending << " pending, ";
  std::cout << unqueued_missing(st) << " missing";
  if (st.submission) {
    std::cout << " (Slurm submission " << *st.submission;
    if (!st.queued_jobs.empty()) {
      std::cout << ", queued jobs";
      for (const std::string& id : st.queued_jobs) std::cout << " " << id;
    }
    std::cout << ")";
  }
  std::cout << "\n";
  if (!st.slurm_note.empty()) std::cout << "note: " << st.slurm_note << "\n";
}

// `study status DIR [--json]`: the counts, from the folders and squeue.
int verb_status(const Args& args, const Args&) {
  const CommandLine cl = parse_command_line(args, {}, {"--json"});
  if (cl.positional.size() != 1) throw UsageError{"study status takes one study folder"};
  const std::optional<StudyFolder> folder = load_folder_or_print(cl.positional[0]);
  if (!folder) return kExitOther;
  const StudyStatus st = study_status(*folder);
  if (cl.has("--json"))
    print_status_json(*folder, st);
  else
    print_status(*folder, st);
  return kExitOk;
}

struct StudyVerb {
  std::string_view name;
  int (*run)(const Args& args, const Args& extra);
};

constexpr std::array<StudyVerb, 9> kStudyVerbs = {{
    {"validate", verb_validate},
    {"list", verb_list},
    {"run", verb_run},
    {"submit", verb_submit},
    {"run-task", verb_run_task},
    {"resume", verb_resume},
    {"status", verb_status},
    {"collect", verb_collect},
    {"report", verb_report},
}};

}  // namespace

int command_study(const std::vector<std::string>& all) {
  if (all.empty())
    throw UsageError{"study takes validate, list, run, resume, status, collect or report"};
  const std::string verb = all[0];
  // After "--": sbatch's arguments (submit and resume --slurm).
  const auto dashes = std::find(all.begin() + 1, all.end(), "--");
  const Args args(all.begin() + 1, dashes);
  const Args extra(dashes == all.end() ? dashes : dashes + 1, all.end());
  if (!extra.empty() && verb != "submit" && verb != "resume")
    throw UsageError{"only submit and resume --slurm take sbatch arguments after --"};
  for (const StudyVerb& v : kStudyVerbs)
    if (v.name == verb) return v.run(args, extra);
  throw UsageError{"unknown study command '" + verb +
                   "'; accepted: validate, list, run, resume, status, collect, report"};
}

}  // namespace boomsim::server
