// A study's folder and its runner (see study_run.h).
#include "server/study/study_run.h"

#include <fcntl.h>
#include <sched.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "render/module.h"
#include "server/base/atomic_file.h"
#include "server/base/number_format.h"
#include "server/job/job_file.h"
#include "server/outputs/envelope.h"
#include "server/outputs/manifest.h"
#include "server/outputs/metrics.h"
#include "server/run/progress.h"
#include "server/run/run.h"
#include "server/run/run_folder.h"
#include "server/study/slurm.h"
#include "server/study/study_child.h"
#include "server/study/study_progress.h"
#include "server/study/summary_columns.h"
#include "sim/guarded.h"

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kStudyFolderFormat = 1;
constexpr std::size_t kMaxStateBytes = 64u << 20;

bool is_real_folder(const fs::path& p) {
  struct stat st {};
  return lstat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool exists_at_all(const fs::path& p) {
  struct stat st {};
  return lstat(p.c_str(), &st) == 0;
}

std::string identity_of(const std::string& resolved, const std::string& base) {
  return sha256_hex(resolved + '\0' + base);
}

// What a summary column's values have been so far: "double", "boolean" or "string".
void note_datatype(std::string& datatype, const json& v) {
  const char* type = v.is_number() ? "double" : v.is_boolean() ? "boolean" : "string";
  if (v.is_null()) return;
  if (datatype.empty()) {
    datatype = type;
  } else if (datatype != type) {
    datatype = "string";
  }
}

std::string csv_value(const json& v) {
  if (v.is_number()) return csv_number(v.get<double>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_string()) return csv_field(v.get<std::string>());
  return "";  // null, or not a single value
}

// variants.csv, row by row (memory does not grow with the variants).
tl::expected<void, std::string> write_variants_csv(const Study& study, const fs::path& file) {
  AtomicFile out(file, Durability::data);
  if (!out.ok()) return tl::unexpected(out.error());
  std::string line = "index";
  for (const auto& [key, value] : study.values(0)) line += "," + key;
  out.write(line + "\n");
  char buf[32];
  for (std::size_t i = 0; i < study.variant_count(); ++i) {
    line = std::to_string(i);
    for (const auto& [key, value] : study.values(i)) {
      line += ',';
      line.append(buf, write_csv_number(buf, value));
    }
    out.write(line + "\n");
  }
  return out.commit();
}

}  // namespace

json values_json(const Study& study, std::size_t i) {
  json values = json::object();
  for (const auto& [key, value] : study.values(i)) values[key] = value;
  return values;
}

// What a variant's run writes: the study's outputs (its list also names "metrics", which every
// run writes) and `extra`.
OutputSet variant_outputs(const Study& study, OutputSet extra) {
  OutputSet outputs = extra;
  for (const std::string& name : study.outputs) {
    if (auto o = enum_from_name<Output>(name)) outputs.insert(*o);
  }
  return outputs;
}

tl::expected<const render::RenderModule*, std::string> variant_modules(
    const Study& study, const OutputSet& extra, const std::string& needed_by,
    const std::string& video_needed_by) {
  const OutputSet outputs = variant_outputs(study, extra);
  if (!outputs.draws()) return nullptr;
  auto loaded = render::load_render_module(needed_by);
  if (!loaded) return tl::unexpected(loaded.error());
  // Before the workers start (the Python package forks plug-in variants from them): a missing
  // PNG module is an error before any variant runs, and no worker loads it while another forks.
  if (outputs.has(Output::figures)) {
    if (auto png = (*loaded)->load_png_encoder(); !png) return tl::unexpected(png.error());
  }
  if (outputs.has(Output::video)) {
    if (auto video = (*loaded)->load_video(video_needed_by); !video)
      return tl::unexpected(video.error());
  }
  return *loaded;
}

std::optional<json> read_json_file(const fs::path& path, std::string* why) {
  auto bytes = read_whole_file(path, /*follow_links=*/false, kMaxStateBytes);
  if (!bytes) {
    if (why) *why = bytes.error();
    return std::nullopt;
  }
  json j = json::parse(*bytes, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    if (why) *why = path.string() + " is not JSON";
    return std::nullopt;
  }
  return j;
}

tl::expected<std::map<std::string, json>, std::string> variant_metrics(const StudyFolder& folder,
                                                                       std::size_t i) {
  const fs::path file = folder.dir / "runs" / std::to_string(i) / "metrics.json";
  struct stat st {};
  if (lstat(file.c_str(), &st) != 0 && (errno == ENOENT || errno == ENOTDIR))
    return std::map<std::string, json>{};  // the variant has none: it failed, or is missing
  std::string why;
  const auto metrics = read_json_file(file, &why);
  if (!metrics) return tl::unexpected(why);
  if (!metrics->is_object()) return tl::unexpected(file.string() + " is not a JSON object");
  return flatten_metrics(*metrics);
}

int available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

tl::expected<StudyFolder, std::string> open_study_folder(const Study& study,
                                                         std::string_view study_text,
                                                         const fs::path& dir) {
  const std::string resolved = resolved_study_toml(study);
  const std::string identity = identity_of(resolved, study.base_text);
  // What DIR holds now: nullopt when it may be made (absent, or an empty folder).
  auto held = [&]() -> std::optional<tl::expected<StudyFolder, std::string>> {
    struct stat st {};
    if (lstat(dir.c_str(), &st) != 0) return std::nullopt;
    if (!S_ISDIR(st.st_mode)) {
      return tl::unexpected(dir.string() + " is " +
                            (S_ISLNK(st.st_mode) ? "a symbolic link" : "not a folder") +
                            "; a study writes only into a folder of its own: choose another --out");
    }
    if (exists_at_all(dir / "study.json")) {
      std::string why;
      auto description = read_json_file(dir / "study.json", &why);
      if (!description || !description->contains("identity") ||
          !(*description)["identity"].is_string()) {
        return tl::unexpected(dir.string() + " holds a study.json boomsim cannot read (" + why +
                              "); choose another --out");
      }
      const std::string other = (*description)["identity"].get<std::string>();
      if (other != identity) {
        return tl::unexpected(
            dir.string() + " holds another study ('" +
            description->value("name", std::string("?")) + "' from " +
            description->value("study_source", std::string("?")) + ", identity " +
            other.substr(0, 12) + "), not " + study.source + " (identity " +
            identity.substr(0, 12) +
            "): a study folder holds one study; choose another --out, or remove " + dir.string());
      }
      return load_study_folder(dir);
    }
    std::error_code ec;
    if (!fs::is_empty(dir, ec) || ec) {
      return tl::unexpected(dir.string() +
                            " is a folder that holds no boomsim study; a study writes only into a "
                            "new or empty folder, or one holding the same study: choose another "
                            "--out");
    }
    return std::nullopt;
  };
  if (auto h = held()) return *h;
  // Made whole beside DIR and published in one rename, as a run is: a kill while it is made
  // leaves DIR as it was. Under the lock, another `study run` may have made it meanwhile.
  auto made = RunFolder::open(dir, Replace::anything);
  if (!made) return tl::unexpected(made.error());
  if (auto h = held()) return *h;
  const fs::path& out = made->building();
  if (mkdir((out / "runs").c_str(), 0777) != 0)
    return tl::unexpected(errno_text("cannot create " + (out / "runs").string()));
  const std::string header = "# The study " + study.name + " as run (" + study.source +
                             ", sha256 " + sha256_hex(study_text) +
                             "), every default spelt out.\n# Its base job is base.toml beside "
                             "it (a copy of " +
                             study.base_source + ").\n";
  const json description = {
      {"format", kStudyFolderFormat},
      {"name", study.name},
      {"identity", identity},
      {"study_source", study.source},
      {"study_sha256", sha256_hex(study_text)},
      {"base_source", study.base_source},
      {"base_sha256", sha256_hex(study.base_text)},
      {"variants", study.variant_count()},
      {"created", iso_utc(std::chrono::system_clock::now())},
  };
  for (const auto& [name, bytes] : std::vector<std::pair<std::string, std::string>>{
           {"base.toml", study.base_text},
           {"study.resolved.toml", header + resolved},
           {"study.json", description.dump(2) + "\n"}}) {
    if (auto w = write_file_atomically(out / name, bytes, Durability::data); !w)
      return tl::unexpected(w.error());
  }
  if (auto w = write_variants_csv(study, out / "variants.csv"); !w)
    return tl::unexpected(w.error());
  std::vector<std::string> keys;
  for (const auto& [key, value] : study.values(0)) keys.push_back(key);
  if (auto w = write_csv_metadata(out / "variants.csv", "boomsim study variants: what each sets",
                                  variant_columns(keys), Durability::data);
      !w)
    return tl::unexpected(w.error());
  if (auto p = made->publish(); !p) return tl::unexpected(p.error());
  return load_study_folder(dir);
}

tl::expected<StudyFolder, std::string> load_study_folder(const fs::path& dir) {
  if (!is_real_folder(dir)) return tl::unexpected(dir.string() + " is not a study folder");
  std::string why;
  auto description = read_json_file(dir / "study.json", &why);
  if (!description) {
    return tl::unexpected(dir.string() + " is not a study folder (" + why + ")");
  }
  if (!description->is_object() || description->value("format", 0) != kStudyFolderFormat ||
      !(*description)["identity"].is_string())
    return tl::unexpected((dir / "study.json").string() + ": not a study folder of this boomsim");
  const fs::path resolved_path = dir / "study.resolved.toml";
  auto text = read_whole_file(resolved_path, /*follow_links=*/false, kMaxJobFileBytes);
  if (!text) return tl::unexpected(text.error());
  auto study = parse_study(*text, resolved_path);
  if (!study) return tl::unexpected(study.error().message());
  StudyFolder folder{dir, std::move(*study), ""};
  // The identity of the body (the header comment is provenance, not content).
  std::string body = *text;
  while (body.starts_with("#")) body.erase(0, body.find('\n') + 1);
  folder.identity = identity_of(body, folder.study.base_text);
  if (folder.identity != (*description)["identity"].get<std::string>()) {
    return tl::unexpected(dir.string() +
                          ": study.resolved.toml or base.toml changed after the study was "
                          "created (its identity no longer matches study.json); run the study "
                          "into a new folder");
  }
  if (!is_real_folder(dir / "runs"))
    return tl::unexpected((dir / "runs").string() + " is not a folder");
  return folder;
}

VariantState variant_state(const StudyFolder& folder, std::size_t i, std::string* message) {
  const fs::path run = folder.dir / "runs" / std::to_string(i);
  if (!is_real_folder(run)) return VariantState::missing;
  auto names_this = [&](const json& j) {
    return j.is_object() && j.contains("variant") && j["variant"].is_object() &&
           j["variant"].value("identity", std::string()) == folder.identity &&
           j["variant"].value("index", static_cast<std::size_t>(-1)) == i;
  };
  if (auto failure = read_json_file(run / "failure.json")) {
    if (!names_this(*failure)) return VariantState::missing;
    if (message) *message = failure->value("message", std::string());
    return VariantState::failed;
  }
  auto manifest = read_json_file(run / "manifest.json");
  if (!manifest || !names_this(*manifest) || !(*manifest)["outputs"].is_array())
    return VariantState::missing;
  for (const json& f : (*manifest)["outputs"]) {
    if (!f.is_object() || !f["name"].is_string() || !f["bytes"].is_number_unsigned())
      return VariantState::missing;
    const std::string name = f["name"].get<std::string>();
    if (name.find('/') != std::string::npos || name == ".." || name == ".")
      return VariantState::missing;
    struct stat st {};
    if (lstat((run / name).c_str(), &st) != 0 || !S_ISREG(st.st_mode) ||
        static_cast<std::uint64_t>(st.st_size) != f["bytes"].get<std::uint64_t>())
      return VariantState::missing;
  }
  if (manifest->value("ended", std::string()) == "envelope") {
    if (message) *message = what_stopped(*manifest);
    return VariantState::envelope;
  }
  return VariantState::completed;
}

VariantCounts count_variants(const StudyFolder& folder) {
  VariantCounts c;
  for (std::size_t i = 0; i < folder.study.variant_count(); ++i) {
    ++c.of(variant_state(folder, i));
  }
  return c;
}

std::vector<std::size_t> variants_to_run(const StudyFolder& folder, bool include_failed) {
  // Only the names runs/ holds are looked at: a fresh study costs one listing.
  std::set<std::string> present;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder.dir / "runs", ec))
    present.insert(e.path().filename().string());
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < folder.study.variant_count(); ++i) {
    if (!present.count(std::to_string(i))) {
      todo.push_back(i);
      continue;
    }
    const VariantState s = variant_state(folder, i);
    if (s == VariantState::missing || (include_failed && s == VariantState::failed))
      todo.push_back(i);
  }
  return todo;
}

namespace {

enum class VariantOutcome { completed, failed, busy, skipped };

// Which variants run_variant runs, and what it adds to their outputs.
struct VariantRun {
  bool include_failed = true;  // run a variant that failed before (else: skipped)
  bool again = false;          // run it even when it has a result (to add outputs to it)
  OutputSet extra = {};
};

// Why the study stops when variant i's files cannot be written.
std::string unwritable(const StudyFolder& folder, std::size_t i, const std::string& why) {
  return "the files of variant " + std::to_string(i) + " could not be written (" + why +
         "); it is left missing, not counted as failed: make room and run `boomsim study resume " +
         shell_quote(folder.dir.string()) + "`";
}

// One variant into DIR/runs/<i>: the run, or its failure, published whole.
tl::expected<VariantOutcome, std::string> run_variant(const StudyFolder& folder, std::size_t i,
                                                      const render::RenderModule* module,
                                                      const VariantRun& how) {
  const Study& study = folder.study;
  // runs/ is the study's own: whatever stands at runs/<i> without being its result (a folder
  // from a crash, a planted link) is replaced whole, never followed.
  // What killed runners left is removed before and after (remove_leftovers), not per variant.
  auto run_folder = RunFolder::open(folder.dir / "runs" / std::to_string(i), Replace::anything,
                                    StaleBuilds::keep);
  if (!run_folder) {
    if (run_folder.error().starts_with(RunFolder::kBusy)) return VariantOutcome::busy;
    return tl::unexpected(run_folder.error());
  }
  // Another runner may have finished it since the folder was scanned.
  if (const VariantState s = variant_state(folder, i);
      !how.again &&
      (s == VariantState::completed || (s == VariantState::failed && !how.include_failed)))
    return VariantOutcome::skipped;
  const fs::path& out = run_folder->building();
  const json variant = {{"study", study.name},
                        {"identity", folder.identity},
                        {"index", i},
                        {"values", values_json(study, i)}};
  const auto started = std::chrono::system_clock::now();
  const std::string source = "variant " + std::to_string(i) + " of " + study.name;
  std::string text;
  std::optional<RunFailure> failure;
  if (auto e = exception_from([&] {
        text = study.variant_text(i);
        auto job = parse_job(text, source, study_job_context(study));
        if (!job) {
          failure = RunFailure{FailureKind::invalid_job, job.error().message()};
          return;
        }
        const sim::ControllerSettings controller = job->scenario.controller;
        auto run = [&]() -> std::optional<RunFailure> {
          return write_variant(folder, i, std::move(*job), text, out, module, how.extra);
        };
        // A plug-in's crash must cost its variant only.
        failure = controller.kind == sim::ControllerKind::plugin
                      ? run_in_child(run, "the controller plug-in " + controller.plugin.library,
                                     VariantChild{folder.dir, i, out, how.extra})
                      : run();
      })) {
    failure = RunFailure{FailureKind::other, "an exception: " + *e};
  }
  // A file of the study's own that cannot be written (a full disk) is the machine's failure,
  // not the variant's: it stays missing, and the study stops with the cause.
  if (failure && failure->kind == FailureKind::output)
    return tl::unexpected(unwritable(folder, i, failure->message));
  if (failure) {
    // Only the record of the failure, and the job that failed.
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out, ec)) fs::remove_all(e.path(), ec);
    if (!text.empty()) {
      if (auto w = write_file_atomically(out / "job.toml", text, Durability::none); !w)
        return tl::unexpected(unwritable(folder, i, w.error()));
    }
    json record = {{"variant", variant},
                   {"status", "failed"},
                   {"exit_code", exit_code_of(failure->kind)},
                   {"message", failure->message},
                   {"started", iso_utc(started)},
                   {"finished", iso_utc(std::chrono::system_clock::now())}};
    if (auto w =
            write_file_atomically(out / "failure.json", record.dump(2) + "\n", Durability::none);
        !w)
      return tl::unexpected(unwritable(folder, i, w.error()));
  }
  if (auto p = run_folder->publish(ParentSync::later); !p)
    return tl::unexpected(unwritable(folder, i, p.error()));
  return failure ? VariantOutcome::failed : VariantOutcome::completed;
}

// The study's metrics that a variant's metrics.json lacks, each with the paths it may have meant
// (those sharing its first or last part).
void warn_missing_metrics(const StudyFolder& folder, std::size_t i) {
  const Study& study = folder.study;
  const fs::path metrics_file = folder.dir / "runs" / std::to_string(i) / "metrics.json";
  // A metrics.json that cannot be read is the summary's to report (write_summary).
  const auto metrics = variant_metrics(folder, i);
  if (!metrics || metrics->empty()) return;
  const std::map<std::string, json>& flat = *metrics;
  for (const std::string& m : study.metrics) {
    if (flat.count(m)) continue;
    const std::string first = m.substr(0, m.find('.')), last = m.substr(m.rfind('.') + 1);
    std::string near;
    int shown = 0;
    for (const auto& [path, value] : flat) {
      if (shown < 6 && (path.starts_with(first + ".") || path.ends_with("." + last))) {
        near += (shown++ ? ", " : "") + path;
      }
    }
    std::fprintf(stderr,
                 "boomsim: warning: %s: metrics: \"%s\" is not in the first variant's "
                 "metrics.json (%s); its summary column stays empty where a variant lacks it%s%s\n",
                 study.source.c_str(), m.c_str(), metrics_file.string().c_str(),
                 near.empty() ? "" : "; did you mean one of: ", near.c_str());
  }
}

// What runners killed between publishing a variant and unlocking it leave in runs/ (the lock
// file .N.boomsim-lock), or before publishing (a building folder .N.boomsim-XXXXXX): opening
// and closing a RunFolder for N removes both, unless a live runner holds N. A best-effort
// cleanup: what it cannot remove stays, with a warning on stderr (`warned`: each given once).
void remove_leftovers(const fs::path& runs, std::set<std::string>& warned) {
  auto warn = [&](const std::string& what) {
    if (warned.insert(what).second)
      std::fprintf(stderr, "boomsim: warning: %s; left as it is\n", what.c_str());
  };
  std::set<std::string> indices;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(runs, ec)) {
    const std::string name = e.path().filename().string();
    const std::size_t end = name.find(".boomsim-");
    if (name.size() > 1 && name[0] == '.' && end != std::string::npos && end > 1 &&
        name.find_first_not_of("0123456789", 1) == end)
      indices.insert(name.substr(1, end - 1));
  }
  if (ec)
    warn("cannot list " + runs.string() + " for what killed runners left in it: " + ec.message());
  for (const std::string& i : indices) {
    auto opened = RunFolder::open(runs / i, Replace::anything);
    // A live runner holds N: what is there is its own.
    if (!opened && !opened.error().starts_with(RunFolder::kBusy))
      warn("cannot remove what a killed runner left of variant " + i + " in " + runs.string() +
           ": " + opened.error());
  }
}

// syncfs of the file system DIR is on: one sync for every variant published since the last.
tl::expected<void, std::string> sync_study(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return tl::unexpected(errno_text("cannot open the study folder " + dir.string()));
  const bool synced = syncfs(fd) == 0;
  const int error = errno;
  close(fd);
  if (!synced) {
    errno = error;
    return tl::unexpected(errno_text("cannot flush the file system of " + dir.string() +
                                     " (the variants published since the last sync may be lost)"));
  }
  return {};
}

}  // namespace

tl::expected<bool, std::string> run_variant_again(const StudyFolder& folder, std::size_t i,
                                                  OutputSet extra) {
  const auto module = variant_modules(folder.study, extra, "a study's video", "a study's video");
  if (!module) return tl::unexpected(module.error());
  auto r = run_variant(folder, i, *module, {.include_failed = true, .again = true, .extra = extra});
  if (!r) return tl::unexpected(r.error());
  if (*r == VariantOutcome::busy)
    return tl::unexpected("variant " + std::to_string(i) + " is being run by another runner");
  if (auto synced = sync_study(folder.dir); !synced) return tl::unexpected(synced.error());
  return *r == VariantOutcome::completed;
}

tl::expected<StudyRunOutcome, std::string> run_variants(const StudyFolder& folder,
                                                        const std::vector<std::size_t>& todo,
                                                        int jobs, bool progress) {
  const Study& study = folder.study;
  // The video module too before the workers start.
  const auto loaded =
      variant_modules(study, {}, "the study's figures or videos", "the study's videos");
  if (!loaded) return tl::unexpected(loaded.error());
  const render::RenderModule* module = *loaded;
  const bool include_failed = true;  // a runner is given only what it must run
  std::atomic<std::size_t> next{0}, completed{0}, failed{0}, busy{0}, running{0};
  std::atomic<bool> stop{false};
  std::mutex error_mutex;
  std::string error;
  std::once_flag metrics_checked;
  std::set<std::string> warned;  // remove_leftovers' warnings, each given once
  remove_leftovers(folder.dir / "runs", warned);
  StudyProgress bar(study.name, todo.size(), progress);
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(todo.size())));
  {
    std::vector<std::jthread> workers;
    for (int t = 0; t < threads; ++t) {
      workers.emplace_back([&] {
        while (!stop) {
          const std::size_t k = next++;
          if (k >= todo.size()) return;
          ++running;
          tl::expected<VariantOutcome, std::string> r;
          if (auto e = exception_from([&] {
                r = run_variant(folder, todo[k], module, {.include_failed = include_failed});
              }))
            r = tl::unexpected(*e);
          --running;
          if (!r) {
            std::lock_guard lock(error_mutex);
            if (error.empty()) error = r.error();
            stop = true;
            return;
          }
          switch (*r) {
            case VariantOutcome::completed:
              ++completed;
              std::call_once(metrics_checked, [&] { warn_missing_metrics(folder, todo[k]); });
              break;
            case VariantOutcome::failed:
              ++failed;
              break;
            case VariantOutcome::busy:
              ++busy;
              break;
            case VariantOutcome::skipped:
              break;
          }
        }
      });
    }
    // The main thread shows progress and syncs what was published, every so often.
    auto last_sync = std::chrono::steady_clock::now();
    while (completed + failed + busy < todo.size() && !stop) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      bar.show(completed, failed, running, false);
      if (std::chrono::steady_clock::now() - last_sync > std::chrono::seconds(2)) {
        // Files that cannot be made durable stop the study, as a worker's error does.
        if (auto synced = sync_study(folder.dir); !synced) {
          std::lock_guard lock(error_mutex);
          if (error.empty()) error = synced.error();
          stop = true;
        }
        last_sync = std::chrono::steady_clock::now();
      }
      // Skipped variants do not count: stop waiting once the workers are done.
      if (next >= todo.size() && running == 0) break;
    }
  }
  remove_leftovers(folder.dir / "runs", warned);
  const auto synced = sync_study(folder.dir);
  bar.show(completed, failed, 0, true);
  if (!error.empty()) return tl::unexpected(error);
  if (!synced) return tl::unexpected(synced.error());
  return StudyRunOutcome{completed, failed, busy};
}

tl::expected<VariantCounts, std::string> write_summary(const StudyFolder& folder) {
  // Both files are written row by row: memory does not grow with the variants.
  const Study& study = folder.study;
  const std::size_t n = study.variant_count();
  std::vector<std::string> keys;
  for (const auto& [key, value] : study.values(0)) keys.push_back(key);
  AtomicFile csv(folder.dir / "summary.csv"), js(folder.dir / "summary.json");
  if (!csv.ok()) return tl::unexpected(csv.error());
  if (!js.ok()) return tl::unexpected(js.error());
  std::string line = "index,status";
  for (const std::string& k : keys) line += "," + csv_field(k);
  for (const std::string& m : study.metrics) line += "," + csv_field(m);
  csv.write(line + "\n");
  js.write("{\n \"study\": " + json(study.name).dump() + ",\n \"identity\": \"" + folder.identity +
           "\",\n \"varied\": " + json(keys).dump() +
           ",\n \"metrics\": " + json(study.metrics).dump() + ",\n \"rows\": [");
  VariantCounts counts;
  std::set<std::string> seen_metrics;
  // Each metric's CSVW datatype: "double" until a value says otherwise, "string" where they mix.
  std::vector<std::string> datatypes(study.metrics.size());
  char buf[32];
  for (std::size_t i = 0; i < n; ++i) {
    std::string message;
    const VariantState state = variant_state(folder, i, &message);
    json row = {{"index", i}, {"values", values_json(study, i)}};
    std::map<std::string, json> flat;
    if (state == VariantState::completed || state == VariantState::envelope) {
      auto metrics = variant_metrics(folder, i);
      if (!metrics) return tl::unexpected(metrics.error());
      flat = std::move(*metrics);
    }
    const char* status = state == VariantState::completed  ? "ok"
                         : state == VariantState::failed   ? "FAILED"
                         : state == VariantState::envelope ? "ENVELOPE"
                                                           : "MISSING";
    ++counts.of(state);
    row["status"] = status;
    if (state == VariantState::failed || state == VariantState::envelope) row["message"] = message;
    line = std::to_string(i) + "," + status;
    for (const auto& [key, value] : study.values(i)) {
      line += ',';
      line.append(buf, write_csv_number(buf, value));
    }
    json metrics_row = json::object();
    for (const std::string& m : study.metrics) {
      const auto it = flat.find(m);
      const json v = it == flat.end() ? json(nullptr) : it->second;
      if (it != flat.end()) seen_metrics.insert(m);
      note_datatype(datatypes[&m - study.metrics.data()], v);
      line += ',';  // piece by piece: "," + std::string trips g++ 12's -Wrestrict false positive
      line += csv_value(v);
      metrics_row[m] = v;
    }
    row["metrics"] = std::move(metrics_row);
    csv.write(line + "\n");
    js.write((i ? ",\n  " : "\n  ") + row.dump());
  }
  json absent = json::array();
  for (const std::string& m : study.metrics)
    if (counts.completed > 0 && !seen_metrics.count(m)) absent.push_back(m);
  js.write("\n ],\n \"variants\": " + std::to_string(n) + ",\n \"completed\": " +
           std::to_string(counts.completed) + ",\n \"failed\": " + std::to_string(counts.failed) +
           ",\n \"missing\": " + std::to_string(counts.missing) +
           ",\n \"metrics_in_no_variant\": " + absent.dump() + "\n}\n");
  if (auto c = csv.commit(); !c) return tl::unexpected(c.error());
  if (auto c = js.commit(); !c) return tl::unexpected(c.error());
  for (std::string& d : datatypes)
    if (d.empty()) d = "double";
  if (auto w = write_summary_columns(folder.dir, summary_columns(keys, study.metrics, datatypes));
      !w) {
    return tl::unexpected(w.error());
  }
  for (const json& m : absent)
    std::fprintf(stderr,
                 "boomsim: warning: %s is in no variant's metrics.json; its summary column is "
                 "empty (see a variant's metrics.json for the paths)\n",
                 m.get<std::string>().c_str());
  return counts;
}

}  // namespace boomsim::server
