// boomsimd: the spool daemon's entry point.
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include "server/base/self_exec.h"
#include "server/daemon/daemon.h"
#include "sim/guarded.h"

int main(int argc, char** argv) {
  // Libraries linked in start threads while they load (OpenMP's, for one), before main. Signals
  // the daemon reads from its signalfd must be blocked in every thread, or one of those threads
  // takes them (a lost SIGCHLD, a SIGTERM that kills at once). A mask survives exec and threads
  // inherit it, so block them and start again.
  sigset_t daemon_signals, current;
  sigemptyset(&daemon_signals);
  for (int s : {SIGCHLD, SIGHUP, SIGTERM, SIGINT}) sigaddset(&daemon_signals, s);
  sigprocmask(SIG_BLOCK, nullptr, &current);
  if (!sigismember(&current, SIGCHLD) || !sigismember(&current, SIGTERM)) {
    sigprocmask(SIG_BLOCK, &daemon_signals, nullptr);
    boomsim::server::exec_self(argv);
    std::fprintf(stderr, "boomsimd: cannot restart itself with signals blocked: %s\n",
                 std::strerror(errno));
    return 1;
  }
  // The top-level handler: whatever escapes is logged and the daemon exits non-zero (its workers
  // die with it: PR_SET_PDEATHSIG), never std::terminate.
  int code = 1;
  if (auto e = boomsim::exception_from([&] { code = boomsim::server::run_daemon(argc, argv); })) {
    std::fprintf(stderr, "boomsimd error: fatal: %s\n", e->c_str());
    return 1;
  }
  return code;
}
