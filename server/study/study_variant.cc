// A study's variant run where the runner or its child process wants it: server/study/study_run.h
// (write_variant, variant_child_main).
#include <string>
#include <vector>

#include "render/module.h"
#include "server/job/job_file.h"
#include "server/run/progress.h"
#include "server/run/run.h"
#include "server/study/study_child.h"
#include "server/study/study_run.h"

namespace boomsim::server {

namespace fs = std::filesystem;
using nlohmann::json;

std::optional<RunFailure> write_variant(const StudyFolder& folder, std::size_t i, Job job,
                                        const std::string& text, const fs::path& out,
                                        const render::RenderModule* module,
                                        const OutputSet& extra) {
  const Study& study = folder.study;
  const json variant = {{"study", study.name},
                        {"identity", folder.identity},
                        {"index", i},
                        {"values", values_json(study, i)}};
  const std::string source = "variant " + std::to_string(i) + " of " + study.name;
  ProgressLine quiet{ProgressLine::Quiet{}};
  RunSettings settings{Durability::none, {{"variant", variant}}};
  std::vector<JobWarning> warnings = job_warnings(text, source, job);
  auto r = write_run(LoadedJob{std::move(job), text, source, std::move(warnings)}, out,
                     variant_outputs(study, extra), module, quiet, settings);
  return r ? std::nullopt : std::optional<RunFailure>(r.error());
}

int variant_child_main(const std::vector<std::string>& args) {
  // DIR INDEX OUT OUTPUTS: what run_in_child passes; the answer into its pipe, descriptor
  // kVariantAnswerFd (study_child.h).
  const auto answer = [](const std::optional<RunFailure>& failure) {
    return write_variant_answer(failure) ? 0 : 1;
  };
  if (args.size() != 4)
    return answer(RunFailure{FailureKind::other, "the variant's process got " +
                                                     std::to_string(args.size()) +
                                                     " arguments, not DIR INDEX OUT OUTPUTS"});
  auto folder = load_study_folder(args[0]);
  if (!folder) return answer(RunFailure{FailureKind::other, folder.error()});
  const std::size_t i = std::stoul(args[1]);
  if (i >= folder->study.variant_count())
    return answer(RunFailure{FailureKind::other, "no variant " + args[1] + " in the study"});
  OutputSet extra;
  for (Output o : kEveryOutput) {
    if (("," + args[3] + ",").find(std::string(",") + to_string(o) + ",") != std::string::npos)
      extra.insert(o);
  }
  const std::string text = folder->study.variant_text(i);
  const std::string source = "variant " + args[1] + " of " + folder->study.name;
  auto job = parse_job(text, source, study_job_context(folder->study));
  if (!job) return answer(RunFailure{FailureKind::invalid_job, job.error().message()});
  const auto module =
      variant_modules(folder->study, extra, "the study's figures or videos", "the study's videos");
  if (!module) return answer(RunFailure{FailureKind::other, module.error()});
  return answer(write_variant(*folder, i, std::move(*job), text, args[2], *module, extra));
}

}  // namespace boomsim::server
