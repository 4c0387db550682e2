/* The test suite's faulty controller plug-ins, one shared object per fault (tests/CMakeLists.txt
 * builds this file once for each BOOMSIM_TEST_FAULT): a law that returns an error, writes NaN,
 * sleeps past step_timeout, reports another ABI, lacks a symbol, keeps state while continuous,
 * crashes (unless its parameter crash = 0) or overflows its stack. Each applies Q = 0 until its fault, at t >= 0.1 s
 * (or at once for the ABI). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "boomsim/controller_plugin.h"

#define FAULT_ERROR 1
#define FAULT_NAN 2
#define FAULT_SLOW 3
#define FAULT_ABI 4
#define FAULT_NO_DESTROY 5
#define FAULT_IMPURE 6
#define FAULT_CRASH 7
#define FAULT_REFUSE 8
#define FAULT_OVERFLOW 9

#if BOOMSIM_TEST_FAULT == FAULT_OVERFLOW
/* Recursion 4 KiB a level, far deeper than any thread's stack (SIGSEGV). */
static int recurse(int depth) {
  if (depth > (1 << 30)) return 0;
  volatile char pad[4096];
  pad[depth % 4096] = (char)depth;
  return recurse(depth + 1) + pad[0];
}
#endif

typedef struct {
  long calls;
  double crash; /* the crash law crashes unless its parameter crash = 0 */
} law;

int boomsim_controller_abi(void) {
#if BOOMSIM_TEST_FAULT == FAULT_ABI
  return BOOMSIM_CONTROLLER_ABI + 1;
#else
  return BOOMSIM_CONTROLLER_ABI;
#endif
}

void *boomsim_controller_create(int n, const char *const *keys, const double *values, char *error,
                                int error_size) {
#if BOOMSIM_TEST_FAULT == FAULT_REFUSE
  (void)keys;
  (void)values;
  snprintf(error, (size_t)error_size, "refused %d parameters: gain must be positive", n);
  return NULL;
#else
  (void)error;
  (void)error_size;
  law *s = calloc(1, sizeof(law));
  if (!s) return NULL;
  s->crash = 1;
  for (int i = 0; i < n; ++i)
    if (strcmp(keys[i], "crash") == 0) s->crash = values[i];
  return s;
#endif
}

int boomsim_controller_step(void *state, boomsim_controller_io *io, char *error, int error_size) {
  law *s = state;
  ++s->calls;
  for (int i = 0; i < 6; ++i) io->Q[i] = 0;
#if BOOMSIM_TEST_FAULT == FAULT_IMPURE
  io->Q[0] = (double)s->calls; /* a counter: another Q for the same inputs */
#endif
  if (io->t < 0.1) return 0;
#if BOOMSIM_TEST_FAULT == FAULT_ERROR
  snprintf(error, (size_t)error_size, "sensor fusion lost lock");
  return 7;
#elif BOOMSIM_TEST_FAULT == FAULT_NAN
  io->Q[1] = NAN;
#elif BOOMSIM_TEST_FAULT == FAULT_SLOW
  struct timespec nap = {0, 600 * 1000 * 1000}; /* 600 ms: 3 x the tests' step_timeout (0.2 s) */
  nanosleep(&nap, NULL);
#elif BOOMSIM_TEST_FAULT == FAULT_OVERFLOW
  io->Q[0] = recurse(0);
#elif BOOMSIM_TEST_FAULT == FAULT_CRASH
  if (s->crash != 0) {
    volatile int *nowhere = NULL;
    *nowhere = 1;
  }
#endif
  (void)error;
  (void)error_size;
  return 0;
}

#if BOOMSIM_TEST_FAULT != FAULT_NO_DESTROY
void boomsim_controller_destroy(void *state) { free(state); }
#endif
