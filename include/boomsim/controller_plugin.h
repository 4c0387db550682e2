/* boomsim's controller plug-in interface (ABI 1): a control law in a shared object, written in C
 * (no C++ needed), loaded by a job's `[controller] kind = "plugin"`. docs/PLUGINS.md says how it
 * is called: once a tick with `sample_period` > 0 (the law may keep state), at every evaluation
 * of a continuous law (which must then be a pure function of its inputs). */
#ifndef BOOMSIM_CONTROLLER_PLUGIN_H
#define BOOMSIM_CONTROLLER_PLUGIN_H

#ifdef __cplusplus
extern "C" {
#endif

#define BOOMSIM_CONTROLLER_ABI 1
typedef struct boomsim_controller_io {
  double t;                 /* time [s] */
  const double *measured;   /* 12: theta1, theta2, q11, q12, q21, q22, then their 6 rates: what the sensors give */
  const double *reference;  /* 18: r (6), r_dot (6), r_ddot (6) */
  double *Q;                /* out, 6 generalized forces; with actuation = "joints" only Q[0], Q[1] are applied */
} boomsim_controller_io;
int   boomsim_controller_abi(void);   /* returns BOOMSIM_CONTROLLER_ABI */
void *boomsim_controller_create(int n, const char *const *keys, const double *values,
                                char *error, int error_size);            /* NULL on error, message in error */
int   boomsim_controller_step(void *state, boomsim_controller_io *io,
                              char *error, int error_size);               /* 0: ok */
void  boomsim_controller_destroy(void *state);

#ifdef __cplusplus
}
#endif

#endif /* BOOMSIM_CONTROLLER_PLUGIN_H */
