// A study on a Slurm cluster: the variants split into array tasks (each `boomsim study run-task`,
// its variants in-process as `study run` does) and a collect job that writes the summary whether
// or not tasks failed. Slurm schedules; boomsim only writes batch scripts, calls sbatch, squeue
// and scontrol, and reads what the tasks wrote into the study folder.
//
//   DIR/slurm/<S>/tasks.json        submission S: each task's variants (as index ranges)
//   DIR/slurm/<S>/array-<j>.sh      the batch script of array j (MaxArraySize may split them)
//   DIR/slurm/<S>/collect.sh        the collect job's script
//   DIR/slurm/<S>/submission.json   the job ids, written once sbatch accepted them
//   DIR/slurm/<S>/logs/             the tasks' and the collect job's output
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <tl/expected.hpp>

#include "server/study/study_run.h"

namespace boomsim::server {

struct CommandResult {
  int exit_code = -1;  // 128 + signal when killed; -1 when it could not start
  std::string out, err;
  bool timed_out = false;
};

// Runs argv (found on $PATH) without a shell, its output captured; killed after `timeout_s`.
CommandResult run_command(const std::vector<std::string>& argv, double timeout_s);

struct SubmitOptions {
  std::string partition;           // --partition, if given
  std::string time;                // --time for each array task, if given
  long tasks = 0;                  // 0: about kVariantsPerTask variants a task
  long throttle = 0;               // 0: no %K
  long cpus_per_task = 1;          // each task's worker threads
  bool allow_local = false;        // a node-local DIR (/tmp) is accepted
  std::vector<std::string> extra;  // after --: passed to every sbatch
  std::filesystem::path boomsim;   // the executable the tasks run (this one)
};

inline constexpr long kVariantsPerTask = 64;

struct Submission {
  int number = 0;                      // S
  std::vector<std::string> array_ids;  // one per array
  std::string collect_id;
  std::size_t variants = 0;
  long tasks = 0;
};

// Why `dir` cannot hold a study the nodes share (it is under /tmp, /var/tmp, /dev/shm or /run,
// each node's own), the message to print; nullopt if it may, or with `allow_local`.
std::optional<std::string> node_local_problem(const std::filesystem::path& dir, bool allow_local);

// Why a study in `dir` cannot be submitted with `options`, checked before anything is made or
// sbatch runs: a node-local `dir` (node_local_problem), one that Slurm's --output patterns cannot
// name (a backslash turns their %A and %a off), and values sbatch would take for something else:
// --time not in Slurm's forms, a --partition that is not a list of names, a control character
// (a newline...) in any value or sbatch argument. The message names the value.
std::optional<std::string> submit_problem(const std::filesystem::path& dir,
                                          const SubmitOptions& options);

// `text` as one word for sh (batch scripts, the commands printed for the user): as it is when it
// holds only letters, digits and `_-./=:,+@%`, otherwise in single quotes (a quote in it written
// '\'').
std::string shell_quote(std::string_view text);

// `path` as a Slurm filename pattern that stands for itself: each '%' doubled.
std::string slurm_literal(const std::string& path);

// Submits `todo` (non-empty) as array tasks plus a collect job. A submission that fails leaves
// nothing behind: the arrays sbatch took are cancelled and DIR/slurm/<S>/ is removed, so that the
// next one takes S again.
tl::expected<Submission, std::string> submit_study(const StudyFolder& folder,
                                                   const std::vector<std::size_t>& todo,
                                                   const SubmitOptions& options);

// Submission S's task K's variants, from DIR/slurm/<S>/tasks.json.
tl::expected<std::vector<std::size_t>, std::string> task_variants(const StudyFolder& folder,
                                                                  int submission, long task);

// The study's variants by state, with what Slurm still holds: variants of the latest submission
// whose tasks squeue lists as running or pending (and that have no result yet).
struct StudyStatus {
  VariantCounts counts;
  std::size_t running = 0, pending = 0;  // of the missing ones
  std::optional<int> submission;         // the latest, if any
  std::vector<std::string> queued_jobs;  // its job ids squeue still lists
  std::string slurm_note;                // why squeue told nothing, if it did not answer
};
StudyStatus study_status(const StudyFolder& folder);

}  // namespace boomsim::server
