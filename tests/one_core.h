// This process (and what it starts from now on) on one core, for a scope: the drawing's threads
// follow the affinity, so figures drawn inside are drawn by one thread.
#pragma once

#include <sched.h>

namespace boomsim::testing {

class OneCore {
 public:
  OneCore() {
    pinned_ = sched_getaffinity(0, sizeof all_, &all_) == 0;
    cpu_set_t one;
    CPU_ZERO(&one);
    for (int c = 0; pinned_ && c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &all_)) {
        CPU_SET(c, &one);
        break;
      }
    }
    pinned_ = pinned_ && sched_setaffinity(0, sizeof one, &one) == 0;
  }
  ~OneCore() {
    if (pinned_) sched_setaffinity(0, sizeof all_, &all_);
  }
  OneCore(const OneCore&) = delete;
  OneCore& operator=(const OneCore&) = delete;
  bool pinned() const { return pinned_; }  // false: the affinity could not be set

 private:
  cpu_set_t all_{};
  bool pinned_ = false;
};

}  // namespace boomsim::testing
