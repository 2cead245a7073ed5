/* fj_square_run (see fj_square.h). Hand-written; calls the generated closed-loop steps. */
#include "fj_square.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "fj_linear_msac_rk4_step.h"
#include "fj_linear_nonadaptive_rk4_step.h"
#include "fj_msac_torque.h"
#include "fj_nonadaptive_torque.h"
#include "fj_nonlinear_msac_rk4_step.h"
#include "fj_nonlinear_nonadaptive_rk4_step.h"
#include "fj_controller.h"
#include "fj_task_output.h"

#define MAX_X 16
#define MAX_P (FJ_N_P + FJ_N_G_MSAC + 2)

typedef int (*kernel_fn)(const double **, double **, casadi_int *, double *, int);

void fj_square_segment(int k, double c[4]) {
  static const double dir[4][2] = {{0, 1}, {-1, 0}, {0, -1}, {1, 0}};
  const double h = FJ_SQUARE_SIDE / 2.0, v = FJ_SQUARE_SIDE / FJ_SQUARE_TIME_PER_SIDE;
  const double corner[4][2] = {{h, -h}, {h, h}, {-h, h}, {-h, -h}};
  int j = k % 4;
  c[0] = corner[j][0];
  c[1] = corner[j][1];
  c[2] = dir[j][0] * v;
  c[3] = dir[j][1] * v;
}

static void command(const double c[4], double s, double um[4]) {
  um[0] = c[0] + c[2] * s;
  um[1] = c[1] + c[3] * s;
  um[2] = c[2];
  um[3] = c[3];
}

typedef struct {
  int adaptive;
  const double *p, *g;
} law_t;

void fj_square_row(double t, const double *x, const double p[FJ_N_P], const double um[4],
                   const double tau[2], const double xm[4], double row[FJ_SAMPLE_COLUMNS]) {
  const double *arg[3];
  double *res[1];
  casadi_int iw[1];
  double w[1], y[4];
  arg[0] = x;
  arg[1] = x + FJ_N_LINKS;
  arg[2] = p;
  res[0] = y;
  fj_task_output(arg, res, iw, w, 0);
  row[0] = t;
  row[1] = y[0];
  row[2] = y[1];
  row[3] = um[0];
  row[4] = um[1];
  row[5] = tau[0];
  row[6] = tau[1];
  row[7] = xm[0];
  row[8] = xm[1];
}

static void sample(const law_t *law, double t, const double *X, const double um[4],
                   double *row) {
  const double *arg[5];
  double *res[2];
  casadi_int iw[1];
  double w[1], tau[2], ke[4], target[4];
  const double *xm = X + FJ_N_X;
  arg[0] = X;
  arg[1] = target;
  if (law->adaptive) {
    fj_tracked_signal(FJ_MSAC_TRACKS, xm, um, target);
    arg[2] = X + FJ_N_X + 4;
    arg[3] = law->g;
    arg[4] = law->p;
    res[0] = tau;
    res[1] = ke;
    fj_msac_torque(arg, res, iw, w, 0);
  } else {
    fj_tracked_signal(FJ_NONADAPTIVE_TRACKS, xm, um, target);
    arg[2] = law->g;
    arg[3] = law->p;
    res[0] = tau;
    fj_nonadaptive_torque(arg, res, iw, w, 0);
  }
  fj_square_row(t, X, law->p, um, tau, xm, row);
}

int fj_square_run(int nonlinear, int adaptive, const double p[FJ_N_P], double dt, int laps,
                  double out_period, double *samples, int capacity, int *n_written) {
  double X[MAX_X], Xn[MAX_X], P[MAX_P], c[4], cn[4], um[4], s, sn, h;
  const int ng = adaptive ? FJ_N_G_MSAC : FJ_N_G_NONADAPTIVE;
  const int nX = FJ_N_X + 4 + (adaptive ? 4 : 0);
  const int on_command =
      adaptive ? FJ_MSAC_REFERENCE_ON_COMMAND : FJ_NONADAPTIVE_REFERENCE_ON_COMMAND;
  const kernel_fn step = nonlinear ? (adaptive ? fj_nonlinear_msac_rk4_step
                                               : fj_nonlinear_nonadaptive_rk4_step)
                                   : (adaptive ? fj_linear_msac_rk4_step
                                               : fj_linear_nonadaptive_rk4_step);
  const double *arg[5];
  double *res[2];
  casadi_int iw[1];
  double w[1];
  law_t law;
  int k, n, i, n_steps, every, used = 0;
  if (n_written) *n_written = 0;
  if (p == NULL || samples == NULL || n_written == NULL || !(dt > 0.0) || laps < 1 ||
      !(out_period > 0.0))
    return 2;
  n_steps = (int)ceil(FJ_SQUARE_TIME_PER_SIDE / dt - 1e-9);
  h = FJ_SQUARE_TIME_PER_SIDE / n_steps;
  every = (int)floor(out_period / h + 0.5);
  if (every < 1) every = 1;
  if (capacity < 4 * laps * ((n_steps + every - 1) / every) + 1) return 2;
  law.adaptive = adaptive;
  law.p = p;
  law.g = adaptive ? FJ_MSAC_G : FJ_NONADAPTIVE_G;
  memcpy(P, p, FJ_N_P * sizeof(double));
  memcpy(P + FJ_N_P, law.g, ng * sizeof(double));
  memcpy(P + FJ_N_P + ng, adaptive ? FJ_MSAC_R : FJ_NONADAPTIVE_R, 2 * sizeof(double));
  for (i = 0; i < nX; ++i) X[i] = 0.0;
  X[0] = X[4] = FJ_Q0[0];                 /* at rest, q = qm, on the first corner */
  X[1] = X[5] = FJ_Q0[1];
  fj_square_segment(0, c);
  command(c, 0.0, um);
  X[FJ_N_X] = um[0];
  X[FJ_N_X + 1] = um[1];
  X[FJ_N_X + 2] = on_command ? um[2] : 0.0;
  X[FJ_N_X + 3] = on_command ? um[3] : 0.0;
  sample(&law, 0.0, X, um, samples + FJ_SAMPLE_COLUMNS * used++);
  for (k = 0; k < 4 * laps; ++k) {
    fj_square_segment(k, c);
    s = 0.0;
    for (n = 1; n <= n_steps; ++n) {
      arg[0] = X;
      arg[1] = &s;
      arg[2] = c;
      arg[3] = P;
      arg[4] = &h;
      res[0] = Xn;
      res[1] = &sn;
      step(arg, res, iw, w, 0);
      for (i = 0; i < nX; ++i) {
        if (!isfinite(Xn[i])) {
          *n_written = used;
          return 1;
        }
        X[i] = Xn[i];
      }
      s = sn;
      if (n % every == 0 || n == n_steps) {
        if (n == n_steps && k + 1 < 4 * laps) {        /* right-continuous at corners */
          fj_square_segment(k + 1, cn);
          command(cn, 0.0, um);
        } else {
          command(c, s, um);
        }
        sample(&law, k * FJ_SQUARE_TIME_PER_SIDE + n * h, X, um,
               samples + FJ_SAMPLE_COLUMNS * used++);
      }
    }
  }
  *n_written = used;
  return 0;
}
