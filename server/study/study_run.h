// Running a study: its folder, its variants in-process on worker threads, its summary.
//
//   DIR/study.json            what the folder holds: the study's identity, counts, provenance
//   DIR/study.resolved.toml   the study with every default; parsed beside DIR/base.toml (a copy of
//                             the base job) it gives the same variants
//   DIR/variants.csv          index and values of every variant
//   DIR/runs/<index>/         one variant, published whole by one rename: the files `boomsim
//                             run` writes (manifest.json last) or, for a failed one, failure.json
//   DIR/summary.csv, summary.json
//
// A variant folder counts as done only when its manifest.json (or failure.json) names this
// study and this index and every file the manifest lists has its recorded size: a folder from a
// crash, another study or a hand never passes for a result. Published folders are synced in
// batches (one syncfs for many variants), so a kill -9 loses at most the variants in flight.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tl/expected.hpp>

#include "render/module.h"
#include "server/job/job.h"
#include "server/job/outputs.h"
#include "server/run/run.h"
#include "server/study/study.h"

namespace boomsim::server {

struct StudyFolder {
  std::filesystem::path dir;
  Study study;           // as DIR/study.resolved.toml gives it
  std::string identity;  // SHA-256 of the resolved study and the base job's text
};

// Creates DIR for `study` (its files written before any variant runs), or opens it when it
// already holds this very study. Refuses a link, a folder that holds something else, and a
// folder holding another study (naming both). `study_text` is the study file's bytes.
tl::expected<StudyFolder, std::string> open_study_folder(const Study& study,
                                                         std::string_view study_text,
                                                         const std::filesystem::path& dir);

// Opens an existing study folder as it is (resume, status, summary).
tl::expected<StudyFolder, std::string> load_study_folder(const std::filesystem::path& dir);

// Variant i's values, {key: value}, as variants.csv and the manifests give them.
nlohmann::json values_json(const Study& study, std::size_t i);

// What a variant's run writes: the study's outputs (its list also names "metrics", which every
// run writes) and `extra`.
OutputSet variant_outputs(const Study& study, OutputSet extra = {});

// The render module (and, for a video, the video module, loaded before any thread needs it) that
// the variants' outputs with `extra` draw with; null where they draw nothing. `needed_by` and
// `video_needed_by` say who needs them in the error of a missing one.
tl::expected<const render::RenderModule*, std::string> variant_modules(
    const Study& study, const OutputSet& extra, const std::string& needed_by,
    const std::string& video_needed_by);

// Variant i's run, `job` parsed from its `text`, into `out` (the building folder of runs/<i>)
// with the study's outputs and `extra`: the failure, or none.
std::optional<RunFailure> write_variant(const StudyFolder& folder, std::size_t i, Job job,
                                        const std::string& text, const std::filesystem::path& out,
                                        const render::RenderModule* module, const OutputSet& extra);

// `boomsim __study-variant DIR INDEX OUT OUTPUTS`: a variant in a process of its own
// (server/study/study_child.h), its answer on stdout; 0, or 1 where stdout failed.
int variant_child_main(const std::vector<std::string>& args);

// A JSON file of a study folder, read without following a link (at most 64 MiB); nullopt when it
// is absent, unreadable or not JSON, with the reason in `why`.
std::optional<nlohmann::json> read_json_file(const std::filesystem::path& path,
                                             std::string* why = nullptr);

// Variant i's metrics.json flattened to dotted paths (flatten_metrics); empty when it has none
// (it failed, or is missing); an error naming the file when it is there but cannot be read, is
// not JSON or not an object.
tl::expected<std::map<std::string, nlohmann::json>, std::string> variant_metrics(
    const StudyFolder& folder, std::size_t i);

// envelope: a result whose run the envelope stopped (manifest.json's "ended"); neither ok nor
// failed.
enum class VariantState { missing, completed, failed, envelope };

// What DIR/runs/<i> holds (see above); `message` gets a failure's message.
VariantState variant_state(const StudyFolder& folder, std::size_t i,
                           std::string* message = nullptr);

struct VariantCounts {
  std::size_t completed = 0, failed = 0, missing = 0, envelope = 0;
  std::size_t& of(VariantState s) {
    return s == VariantState::completed  ? completed
           : s == VariantState::failed   ? failed
           : s == VariantState::envelope ? envelope
                                         : missing;
  }
};
VariantCounts count_variants(const StudyFolder& folder);

// The variants without a result (missing), and with `include_failed` the failed ones too.
std::vector<std::size_t> variants_to_run(const StudyFolder& folder, bool include_failed);

struct StudyRunOutcome {
  std::size_t completed = 0, failed = 0;
  std::size_t busy = 0;  // held by another runner at the time, left to it
};

// Runs `todo` on `jobs` threads in this process; each variant published whole, a failing one
// recorded as such. `progress`: draw the progress bar on stderr. A variant's failure is not an
// error; an error is what stops the study (the render module missing, the folder unwritable, its
// files not made durable: a failed syncfs). A metric the study names that the first completed
// variant's metrics.json lacks is a warning; what killed runners left that cannot be removed too.
tl::expected<StudyRunOutcome, std::string> run_variants(const StudyFolder& folder,
                                                        const std::vector<std::size_t>& todo,
                                                        int jobs, bool progress);

// Runs variant i again with its outputs and `extra` ("video"), replacing its folder whole, and
// syncs it; whether it completed (false: it failed, and is recorded so).
tl::expected<bool, std::string> run_variant_again(const StudyFolder& folder, std::size_t i,
                                                  OutputSet extra);

// DIR/summary.csv and DIR/summary.json from the variant folders (missing ones included as
// MISSING rows); returns the counts.
tl::expected<VariantCounts, std::string> write_summary(const StudyFolder& folder);

// The number of CPUs this process may run on (its affinity mask: a Slurm task's allocation).
int available_cpus();

}  // namespace boomsim::server
