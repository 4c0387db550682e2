// A study's variant run in a child process of its own: for a controller plug-in, whose crash
// must cost that variant only. The child hands its failure (or none) back through a pipe; a
// child killed by a signal is a failure naming the signal.
//
// Where the program is known (the CLI sets it to its own binary), the child is a fresh process
// of it, `PROGRAM __study-variant DIR INDEX OUT OUTPUTS` (posix_spawn; server/study/study_run.h),
// which inherits nothing of this process's threads: a fork of a threaded process may hold a lock
// another thread had (clang 14's ASan allocator deadlocked so). Where it is not (the Python module,
// whose program is the interpreter), the child is a fork that runs `work` and leaves with _exit.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "server/job/outputs.h"
#include "server/run/run.h"

namespace boomsim::server {

// The program a variant's child runs; none: fork.
void set_variant_program(std::filesystem::path program);

// The spawned child's answer goes into this descriptor (its stdout and stderr stay the parent's):
// "" for success, else the failure's kind (a digit) and its message.
inline constexpr int kVariantAnswerFd = 3;
bool write_variant_answer(const std::optional<RunFailure>& failure);

// What a spawned child is told: variant `index` of the study folder `dir` into `out`, with the
// study's outputs and `extra`.
struct VariantChild {
  std::filesystem::path dir;
  std::size_t index = 0;
  std::filesystem::path out;
  OutputSet extra;
};

// The failure the child's run returned, or one saying it died of a signal while `what` ran ("the
// controller plug-in PATH").
std::optional<RunFailure> run_in_child(const std::function<std::optional<RunFailure>()>& work,
                                       const std::string& what, const VariantChild& child);

}  // namespace boomsim::server
