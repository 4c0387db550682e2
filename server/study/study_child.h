// A study's variant run in a child process of its own: for a controller plug-in, whose crash
// must cost that variant only. The child runs the work and hands its failure (or none) back
// through a pipe; a child killed by a signal is a failure naming the signal.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "server/run/run.h"

namespace boomsim::server {

// Runs `work` in a forked child of this (possibly threaded) process and waits for it: the
// failure `work` returned, or one saying the child died of a signal, while `what` ran ("the
// controller plug-in PATH"). The child only runs `work`, then leaves with _exit.
std::optional<RunFailure> run_in_child(const std::function<std::optional<RunFailure>()>& work,
                                       const std::string& what);

}  // namespace boomsim::server
