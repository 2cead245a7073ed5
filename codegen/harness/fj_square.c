/* fj_square_run (see fj_square.h). Hand-written; the closed loop, the segment table and
 * the step counts are generated or given by the caller. */
#include "fj_square.h"

#include <math.h>
#include <string.h>

void fj_square_segment(long k, double c[4]) {
  long i = k % FJ_SQUARE_N_SEGMENTS;     /* laps repeat: segment -1 is the last one */
  if (i < 0) i += FJ_SQUARE_N_SEGMENTS;
  memcpy(c, FJ_SQUARE_SEGMENTS[i], 4 * sizeof(double));
}

size_t fj_square_samples(long steps_per_side, long every, long laps) {
  size_t per_side, sides;
  if (steps_per_side < 1 || every < 1 || laps < 1) return 0;
  per_side = (size_t)(steps_per_side / every + (steps_per_side % every != 0));  /* no overflow */
  sides = (size_t)laps * FJ_SQUARE_N_SEGMENTS;
  if (per_side > ((size_t)-1 - 1) / sides) return 0;
  return per_side * sides + 1;
}

static void command(const double c[4], double s, double um[4]) {
  um[0] = c[0] + c[2] * s;
  um[1] = c[1] + c[3] * s;
  um[2] = c[2];
  um[3] = c[3];
}

/* One sample row: t, y_p, command, tau, reference position (the outputs kernel). */
static int sample(const fj_closed_loop_t *cl, const double *P, double t, const double *X,
                  double s, const double c[4], double *row) {
  const double *arg[4];
  double *res[4];
  long long iw[1];
  double w[1], tau[FJ_N_LINKS], monitor[16], y_p[4], target[4], um[4];
  int j;
  arg[0] = X;
  arg[1] = &s;
  arg[2] = c;
  arg[3] = P;
  res[0] = tau;
  res[1] = monitor;
  res[2] = y_p;
  res[3] = target;
  if (cl->n_monitor > 16 || cl->outputs(arg, res, iw, w, 0) != 0) return -1;
  command(c, s, um);
  row[0] = t;
  row[1] = y_p[0];
  row[2] = y_p[1];
  row[3] = um[0];
  row[4] = um[1];
  for (j = 0; j < FJ_N_LINKS; ++j) row[5 + j] = tau[j];
  row[5 + FJ_N_LINKS] = X[FJ_N_X];
  row[6 + FJ_N_LINKS] = X[FJ_N_X + 1];
  return 0;
}

fj_square_status_t fj_square_run(const fj_closed_loop_t *cl, const double *P, const double *X0,
                                 long steps_per_side, long every, long laps, double *samples,
                                 size_t capacity, size_t *n_written) {
  double X[FJ_SQUARE_MAX_STATE], Xn[FJ_SQUARE_MAX_STATE], c[4], cn[4], s, sn, h;
  const double *arg[5];
  double *res[2];
  long long iw[1];
  double w[1];
  long k, n;
  int i;
  size_t used = 0, need;
  if (n_written != NULL) *n_written = 0;
  if (cl == NULL || samples == NULL || n_written == NULL) return FJ_SQUARE_BAD_ARGS;
  if (steps_per_side < 1 || steps_per_side > FJ_SQUARE_MAX_STEPS_PER_SIDE || every < 1 ||
      every > steps_per_side || laps < 1 || laps > FJ_SQUARE_MAX_LAPS ||
      cl->n_state < 1 || cl->n_state > FJ_SQUARE_MAX_STATE || cl->n_params < 1 ||
      cl->n_params > FJ_SQUARE_MAX_PARAMS || cl->n_monitor < 0)
    return FJ_SQUARE_BAD_ARGS;
  need = fj_square_samples(steps_per_side, every, laps);
  if (need == 0 || capacity < need) return FJ_SQUARE_BAD_ARGS;
  if (P == NULL) P = cl->P;
  memcpy(X, X0 != NULL ? X0 : cl->X0, (size_t)cl->n_state * sizeof(double));
  for (i = 0; i < cl->n_params; ++i)      /* +inf is a setting ("no bound"); NaN is not */
    if (isnan(P[i])) return FJ_SQUARE_BAD_ARGS;
  for (i = 0; i < cl->n_state; ++i)
    if (!isfinite(X[i])) return FJ_SQUARE_BAD_ARGS;
  h = FJ_SQUARE_TIME_PER_SIDE / (double)steps_per_side;
  fj_square_segment(0, c);
  if (sample(cl, P, 0.0, X, 0.0, c, samples) != 0) return FJ_SQUARE_KERNEL;
  used = 1;
  for (k = 0; k < FJ_SQUARE_N_SEGMENTS * laps; ++k) {
    fj_square_segment(k, c);
    s = 0.0;
    for (n = 1; n <= steps_per_side; ++n) {
      arg[0] = X;
      arg[1] = &s;
      arg[2] = c;
      arg[3] = P;
      arg[4] = &h;
      res[0] = Xn;
      res[1] = &sn;
      if (cl->rk4_step(arg, res, iw, w, 0) != 0) return FJ_SQUARE_KERNEL;
      for (i = 0; i < cl->n_state; ++i) {
        if (!isfinite(Xn[i])) {
          *n_written = used;
          return FJ_SQUARE_DIVERGED;
        }
        X[i] = Xn[i];
      }
      s = sn;
      if (n % every == 0 || n == steps_per_side) {
        double t = (double)k * FJ_SQUARE_TIME_PER_SIDE + (double)n * h;
        int status;
        if (n == steps_per_side && k + 1 < FJ_SQUARE_N_SEGMENTS * laps) {
          fj_square_segment(k + 1, cn);          /* right-continuous at corners */
          status = sample(cl, P, t, X, 0.0, cn, samples + FJ_SAMPLE_COLUMNS * used);
        } else {
          status = sample(cl, P, t, X, s, c, samples + FJ_SAMPLE_COLUMNS * used);
        }
        if (status != 0) return FJ_SQUARE_KERNEL;
        ++used;
      }
    }
  }
  *n_written = used;
  return FJ_SQUARE_OK;
}
