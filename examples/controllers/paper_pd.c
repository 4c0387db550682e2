/* The paper's baseline as a plug-in: joint PD with the rigid booms' gravity compensation,
 * tau_j = kp_j e_j + kd_j e_j' + g_j(theta), e = r - theta (boomsim's built-in kind = "pd"
 * without the integral). Run it with actuation = "joints": it commands Q1, Q2 only.
 * Parameters: kp1, kp2 [N m/rad], kd1, kd2 [N m s/rad] (required); m1, m2, load [kg], l1, l2 [m],
 * g [m/s^2] for the gravity torques (default: the paper's vehicle). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "boomsim/controller_plugin.h"

typedef struct {
  double kp[2], kd[2];
  double gravity1, gravity2; /* (m1/2 + m2 + load) g l1, (m2/2 + load) g l2 */
} paper_pd;

int boomsim_controller_abi(void) { return BOOMSIM_CONTROLLER_ABI; }

void *boomsim_controller_create(int n, const char *const *keys, const double *values, char *error,
                                int error_size) {
  static const char *names[] = {"kp1", "kp2", "kd1", "kd2", "m1", "m2", "load", "l1", "l2", "g"};
  double v[10] = {NAN, NAN, NAN, NAN, 650, 550, 150, 7.5, 8.5, 9.8};
  for (int i = 0; i < n; ++i) {
    int known = 0;
    for (int k = 0; k < 10; ++k) {
      if (strcmp(keys[i], names[k]) == 0) {
        v[k] = values[i];
        known = 1;
      }
    }
    if (!known) {
      snprintf(error, (size_t)error_size, "unknown parameter %s (kp1, kp2, kd1, kd2, m1, m2, load, l1, l2, g)", keys[i]);
      return NULL;
    }
  }
  for (int k = 0; k < 4; ++k) {
    if (isnan(v[k])) {
      snprintf(error, (size_t)error_size, "parameter %s is missing", names[k]);
      return NULL;
    }
  }
  paper_pd *s = malloc(sizeof *s);
  if (!s) {
    snprintf(error, (size_t)error_size, "out of memory");
    return NULL;
  }
  s->kp[0] = v[0];
  s->kp[1] = v[1];
  s->kd[0] = v[2];
  s->kd[1] = v[3];
  s->gravity1 = (0.5 * v[4] + v[5] + v[6]) * v[9] * v[7];
  s->gravity2 = (0.5 * v[5] + v[6]) * v[9] * v[8];
  return s;
}

int boomsim_controller_step(void *state, boomsim_controller_io *io, char *error, int error_size) {
  (void)error;
  (void)error_size;
  const paper_pd *s = state;
  const double *y = io->measured, *r = io->reference;
  for (int j = 0; j < 2; ++j) {
    const double e = r[j] - y[j], e_dot = r[6 + j] - y[6 + j];
    io->Q[j] = s->kp[j] * e + s->kd[j] * e_dot;
  }
  io->Q[0] += s->gravity1 * cos(y[0]);
  io->Q[1] += s->gravity2 * cos(y[1]);
  for (int i = 2; i < 6; ++i) io->Q[i] = 0;
  return 0;
}

void boomsim_controller_destroy(void *state) { free(state); }
