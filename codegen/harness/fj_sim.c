/* fj_sim: the paper's 60-s square tracking, entirely in C.
 *
 *   fj_sim --model linear|nonlinear --law adaptive|nonadaptive
 *          [--mode continuous|sampled] [--dt 0.001] [--k200] [--laps N] [--out FILE]
 *
 * continuous: the generated RK4 step of the whole closed loop (plant, reference, law,
 *   gains), the step fitted to each 15-s side (restarting at the corners), exactly as
 *   fjmodel.simulate(..., integrator="rk4") does.
 * sampled: software in the loop: the embedded API (fj_controller.h) sampled every dt,
 *   its torque held (zero-order hold) while the plant advances in 4 RK4 substeps.
 * Writes CSV every 10 ms: t,x,y,x_d,y_d,tau1,tau2,x_m,y_m. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fj_config.h"
#include "fj_controller.h"
#include "fj_linear_msac_rk4_step.h"
#include "fj_linear_nonadaptive_rk4_step.h"
#include "fj_linear_rk4_step.h"
#include "fj_msac_torque.h"
#include "fj_nonadaptive_torque.h"
#include "fj_nonlinear_msac_rk4_step.h"
#include "fj_nonlinear_nonadaptive_rk4_step.h"
#include "fj_nonlinear_rk4_step.h"
#include "fj_task_output.h"

#define OUT_PERIOD 0.01
#define N_SUB 4
#define MAX_X 16

typedef int (*kernel_fn)(const double **, double **, casadi_int *, double *, int);

typedef struct {
  int nonlinear, adaptive, sampled, laps;
  double dt;
  const double *p;
  const char *out;
} options_t;

/* Segment k of the square centred on the base: start corner and velocity
 * (counterclockwise from the lower-right corner, FJ_SQUARE_START). */
static void segment(int k, double c[4]) {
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

static void task_output(const double *x, const double *p, double y[4]) {
  const double *arg[3];
  double *res[1];
  casadi_int iw[1];
  double w[1];
  arg[0] = x;
  arg[1] = x + FJ_N_LINKS;
  arg[2] = p;
  res[0] = y;
  fj_task_output(arg, res, iw, w, 0);
}

static void write_row(FILE *f, double t, const double *x, const double *p, const double um[4],
                      const double tau[2], const double xm[4]) {
  double y[4];
  task_output(x, p, y);
  fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t, y[0], y[1], um[0],
          um[1], tau[0], tau[1], xm[0], xm[1]);
}

/* Torque of the continuous law at the closed-loop state X (as fjmodel's outputs). */
static void law_torque(const options_t *o, const double *X, const double um[4],
                       const double *g, double tau[2]) {
  const double *arg[5];
  double *res[2];
  casadi_int iw[1];
  double w[1], ke[4];
  const double *xm = X + FJ_N_X;
  if (o->adaptive) {
    arg[0] = X;
    arg[1] = FJ_MSAC_TRACKS_REFERENCE ? xm : um;
    arg[2] = X + FJ_N_X + 4;
    arg[3] = g;
    arg[4] = o->p;
    res[0] = tau;
    res[1] = ke;
    fj_msac_torque(arg, res, iw, w, 0);
  } else {
    arg[0] = X;
    arg[1] = FJ_NONADAPTIVE_TRACKS_REFERENCE ? xm : um;
    arg[2] = g;
    arg[3] = o->p;
    res[0] = tau;
    fj_nonadaptive_torque(arg, res, iw, w, 0);
  }
}

static void initial_plant(double *x) {
  int i;
  for (i = 0; i < FJ_N_X; ++i) x[i] = 0.0;
  x[0] = x[4] = FJ_Q0[0];
  x[1] = x[5] = FJ_Q0[1];
}

static int run_continuous(const options_t *o, FILE *f) {
  double X[MAX_X], Xn[MAX_X], P[FJ_N_P + 9], c[4], um[4], tau[2], s, sn, h;
  const double *g = o->adaptive ? FJ_MSAC_G : FJ_NONADAPTIVE_G;
  const double *r = o->adaptive ? FJ_MSAC_R : FJ_NONADAPTIVE_R;
  const int ng = o->adaptive ? 7 : 3;
  const int on_command =
      o->adaptive ? FJ_MSAC_REFERENCE_ON_COMMAND : FJ_NONADAPTIVE_REFERENCE_ON_COMMAND;
  const int nX = FJ_N_X + 4 + (o->adaptive ? 4 : 0);
  kernel_fn step = o->nonlinear ? (o->adaptive ? fj_nonlinear_msac_rk4_step
                                               : fj_nonlinear_nonadaptive_rk4_step)
                                : (o->adaptive ? fj_linear_msac_rk4_step
                                               : fj_linear_nonadaptive_rk4_step);
  const double *arg[5];
  double *res[2];
  casadi_int iw[1];
  int k, n, i, n_steps, every;
  double w[1];
  memcpy(P, o->p, FJ_N_P * sizeof(double));
  memcpy(P + FJ_N_P, g, ng * sizeof(double));
  memcpy(P + FJ_N_P + ng, r, 2 * sizeof(double));
  initial_plant(X);
  segment(0, c);
  command(c, 0.0, um);
  X[FJ_N_X] = um[0];
  X[FJ_N_X + 1] = um[1];
  X[FJ_N_X + 2] = on_command ? um[2] : 0.0;
  X[FJ_N_X + 3] = on_command ? um[3] : 0.0;
  for (i = FJ_N_X + 4; i < nX; ++i) X[i] = 0.0;
  n_steps = (int)ceil(FJ_SQUARE_TIME_PER_SIDE / o->dt - 1e-9);
  h = FJ_SQUARE_TIME_PER_SIDE / n_steps;
  every = (int)floor(OUT_PERIOD / h + 0.5);
  if (every < 1) every = 1;
  for (k = 0; k < 4 * o->laps; ++k) {
    segment(k, c);
    s = 0.0;
    if (k == 0) {
      law_torque(o, X, um, g, tau);
      write_row(f, 0.0, X, o->p, um, tau, X + FJ_N_X);
    }
    for (n = 1; n <= n_steps; ++n) {
      arg[0] = X;
      arg[1] = &s;
      arg[2] = c;
      arg[3] = P;
      arg[4] = &h;
      res[0] = Xn;
      res[1] = &sn;
      step(arg, res, iw, w, 0);
      memcpy(X, Xn, nX * sizeof(double));
      s = sn;
      for (i = 0; i < nX; ++i)
        if (!isfinite(X[i])) {
          fprintf(stderr, "fj_sim: diverged at t = %.4f s\n", k * FJ_SQUARE_TIME_PER_SIDE + s);
          return 1;
        }
      if (n % every == 0 || n == n_steps) {
        double cs[4];
        if (n == n_steps && k + 1 < 4 * o->laps) {     /* right-continuous at corners */
          segment(k + 1, cs);
          command(cs, 0.0, um);
        } else {
          command(c, s, um);
        }
        law_torque(o, X, um, g, tau);
        write_row(f, k * FJ_SQUARE_TIME_PER_SIDE + n * h, X, o->p, um, tau, X + FJ_N_X);
      }
    }
  }
  return 0;
}

static int run_sampled(const options_t *o, FILE *f) {
  double x[FJ_N_X], xn[FJ_N_X], c[4], um[4], tau[2] = {0.0, 0.0}, t, hs, xm[4];
  fj_msac_t msac;
  fj_nonadaptive_t na;
  fj_msac_params_t mp;
  fj_nonadaptive_params_t np;
  fj_measurement_t meas;
  kernel_fn plant = o->nonlinear ? fj_nonlinear_rk4_step : fj_linear_rk4_step;
  const double *arg[4];
  double *res[1];
  casadi_int iw[1];
  int k, n, j, n_steps, every, status;
  double w[1];
  fj_msac_default_params(&mp);
  fj_nonadaptive_default_params(&np);
  memcpy(mp.p, o->p, sizeof mp.p);
  memcpy(np.p, o->p, sizeof np.p);
  status = o->adaptive ? fj_msac_init(&msac, &mp) : fj_nonadaptive_init(&na, &np);
  if (status != FJ_OK) {
    fprintf(stderr, "fj_sim: init: %s\n", fj_status_name((fj_status_t)status));
    return 1;
  }
  initial_plant(x);
  n_steps = (int)ceil(FJ_SQUARE_TIME_PER_SIDE / o->dt - 1e-9);
  hs = FJ_SQUARE_TIME_PER_SIDE / n_steps / N_SUB;
  every = (int)floor(OUT_PERIOD / (hs * N_SUB) + 0.5);
  if (every < 1) every = 1;
  for (k = 0; k < 4 * o->laps; ++k) {
    segment(k, c);
    for (n = 0; n < n_steps; ++n) {
      t = k * FJ_SQUARE_TIME_PER_SIDE + n * hs * N_SUB;
      command(c, n * hs * N_SUB, um);
      memcpy(meas.x, x, sizeof x);
      memcpy(meas.um, um, sizeof um);
      status = o->adaptive ? fj_msac_step(&msac, hs * N_SUB, &meas, tau)
                           : fj_nonadaptive_step(&na, hs * N_SUB, &meas, tau);
      if (status != FJ_OK) {
        fprintf(stderr, "fj_sim: step at t = %.4f s: %s\n", t,
                fj_status_name((fj_status_t)status));
        return 1;
      }
      if (n % every == 0) {
        memcpy(xm, o->adaptive ? msac.xm : na.xm, sizeof xm);
        write_row(f, t, x, o->p, um, tau, xm);
      }
      for (j = 0; j < N_SUB; ++j) {
        arg[0] = x;
        arg[1] = tau;
        arg[2] = o->p;
        arg[3] = &hs;
        res[0] = xn;
        plant(arg, res, iw, w, 0);
        memcpy(x, xn, sizeof x);
      }
    }
  }
  command(c, FJ_SQUARE_TIME_PER_SIDE, um);
  memcpy(xm, o->adaptive ? msac.xm : na.xm, sizeof xm);
  write_row(f, 4 * o->laps * FJ_SQUARE_TIME_PER_SIDE, x, o->p, um, tau, xm);
  return 0;
}

static int usage(void) {
  fprintf(stderr, "usage: fj_sim --model linear|nonlinear --law adaptive|nonadaptive "
                  "[--mode continuous|sampled] [--dt S] [--k200] [--laps N] [--out FILE]\n");
  return 2;
}

int main(int argc, char **argv) {
  options_t o;
  FILE *f = stdout;
  int i, rc, have_model = 0, have_law = 0;
  memset(&o, 0, sizeof o);
  o.dt = 1e-3;
  o.laps = 1;
  o.p = FJ_PAPER_P;
  for (i = 1; i < argc; ++i) {
    const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(a, "--k200")) {
      o.p = FJ_PAPER_P_K200;
      continue;
    }
    if (v == NULL) return usage();
    if (!strcmp(a, "--model")) {
      o.nonlinear = !strcmp(v, "nonlinear");
      have_model = o.nonlinear || !strcmp(v, "linear");
    } else if (!strcmp(a, "--law")) {
      o.adaptive = !strcmp(v, "adaptive");
      have_law = o.adaptive || !strcmp(v, "nonadaptive");
    } else if (!strcmp(a, "--mode")) {
      o.sampled = !strcmp(v, "sampled");
      if (!o.sampled && strcmp(v, "continuous")) return usage();
    } else if (!strcmp(a, "--dt")) {
      o.dt = atof(v);
    } else if (!strcmp(a, "--laps")) {
      o.laps = atoi(v);
    } else if (!strcmp(a, "--out")) {
      o.out = v;
    } else {
      return usage();
    }
    ++i;
  }
  if (!have_model || !have_law || !(o.dt > 0.0) || o.laps < 1) return usage();
  if (o.out && !(f = fopen(o.out, "w"))) {
    perror(o.out);
    return 1;
  }
  fprintf(f, "t,x,y,x_d,y_d,tau1,tau2,x_m,y_m\n");
  rc = o.sampled ? run_sampled(&o, f) : run_continuous(&o, f);
  if (f != stdout) fclose(f);
  return rc;
}
