/* A gain-scheduled joint PD: the gains follow the inertia each joint sees at the pose, so that
 * the rigid error dynamics keep their natural frequency w and damping ratio zeta as the booms
 * fold. With the rigid two-link model M(theta) = [G11, a c; a c, G22], c = cos(theta1 - theta2),
 * joint j sees I_j = M_jj + |M_12| (the other boom moving with it):
 *   tau_j = I_j (w^2 e_j + 2 zeta w e_j') + g_j(theta).
 * Parameters: w [1/s] and zeta (required); m1, m2, load [kg], l1, l2 [m], g [m/s^2] (default: the
 * paper's vehicle). Run with actuation = "joints". */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "boomsim/controller_plugin.h"

typedef struct {
  double w, zeta;
  double G11, G22, a, gravity1, gravity2;
} scheduled_pd;

int boomsim_controller_abi(void) { return BOOMSIM_CONTROLLER_ABI; }

void *boomsim_controller_create(int n, const char *const *keys, const double *values, char *error,
                                int error_size) {
  static const char *names[] = {"w", "zeta", "m1", "m2", "load", "l1", "l2", "g"};
  double v[8] = {NAN, NAN, 650, 550, 150, 7.5, 8.5, 9.8};
  for (int i = 0; i < n; ++i) {
    int known = 0;
    for (int k = 0; k < 8; ++k) {
      if (strcmp(keys[i], names[k]) == 0) {
        v[k] = values[i];
        known = 1;
      }
    }
    if (!known) {
      snprintf(error, (size_t)error_size, "unknown parameter %s (w, zeta, m1, m2, load, l1, l2, g)", keys[i]);
      return NULL;
    }
  }
  if (isnan(v[0]) || isnan(v[1]) || v[0] <= 0 || v[1] < 0) {
    snprintf(error, (size_t)error_size, "w > 0 and zeta >= 0 are required");
    return NULL;
  }
  scheduled_pd *s = malloc(sizeof *s);
  if (!s) {
    snprintf(error, (size_t)error_size, "out of memory");
    return NULL;
  }
  const double m1 = v[2], m2 = v[3], load = v[4], l1 = v[5], l2 = v[6], g = v[7];
  s->w = v[0];
  s->zeta = v[1];
  s->G11 = (m1 / 3 + m2 + load) * l1 * l1;
  s->G22 = (m2 / 3 + load) * l2 * l2;
  s->a = (0.5 * m2 + load) * l1 * l2;
  s->gravity1 = (0.5 * m1 + m2 + load) * g * l1;
  s->gravity2 = (0.5 * m2 + load) * g * l2;
  return s;
}

int boomsim_controller_step(void *state, boomsim_controller_io *io, char *error, int error_size) {
  (void)error;
  (void)error_size;
  const scheduled_pd *s = state;
  const double *y = io->measured, *r = io->reference;
  const double coupling = fabs(s->a * cos(y[0] - y[1]));
  const double inertia[2] = {s->G11 + coupling, s->G22 + coupling};
  for (int j = 0; j < 2; ++j) {
    const double e = r[j] - y[j], e_dot = r[6 + j] - y[6 + j];
    io->Q[j] = inertia[j] * (s->w * s->w * e + 2 * s->zeta * s->w * e_dot);
  }
  io->Q[0] += s->gravity1 * cos(y[0]);
  io->Q[1] += s->gravity2 * cos(y[1]);
  for (int i = 2; i < 6; ++i) io->Q[i] = 0;
  return 0;
}

void boomsim_controller_destroy(void *state) { free(state); }
