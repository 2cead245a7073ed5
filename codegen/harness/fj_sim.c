/* fj_sim: the paper's square tracking, entirely in C.
 *
 *   fj_sim --model linear|nonlinear --law LAW (an exported law: FJ_CONTROLLERS)
 *          [--mode continuous|sampled] [--steps N] [--every M] [--stiffness K] [--laps N]
 *          [--out FILE]
 *
 * continuous: fj_square_run (the generated RK4 step of the whole closed loop, restarted
 *   at the corners, N steps per side), exactly as fjmodel.simulate(..., integrator="rk4")
 *   does with the same step.
 * sampled: software in the loop: the embedded API (fj_controller.h) sampled every
 *   side / N, its torque held (zero-order hold) while the plant advances in
 *   FJ_PLANT_SUBSTEPS RK4 substeps (4, or what the arm's fastest mode needs).
 * Defaults (fj_harness.h, from Python's fixed-step rule): continuous, N =
 * FJ_DEFAULT_STEPS_PER_SIDE (1 ms, sub-stepped where the arm needs it), a sample every
 * FJ_DEFAULT_SAMPLE_EVERY steps (10 ms); sampled, N = FJ_SAMPLED_STEPS_PER_SIDE (1 ms),
 * every FJ_SAMPLED_SAMPLE_EVERY. Writes CSV with the header FJ_SAMPLE_HEADER. Exit
 * status: 0, 1 diverged or failed, 2 bad usage. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fj_controllers.h"
#include "fj_linear_rk4_step.h"
#include "fj_nonlinear_rk4_step.h"
#include "fj_square.h"
#include "fj_task_output.h"

#define N_SUB FJ_PLANT_SUBSTEPS
#define MAX_LAPS 20

typedef int (*kernel_fn)(const double **, double **, casadi_int *, double *, int);

typedef struct {
  const char *model, *law, *out;
  int sampled;
  long steps, every, laps;
  double p[FJ_N_P];
} options_t;

static void write_rows(FILE *f, const double *rows, size_t n) {
  size_t i;
  int j;
  for (i = 0; i < n; ++i)
    for (j = 0; j < FJ_SAMPLE_COLUMNS; ++j)
      fprintf(f, "%.17g%c", rows[i * FJ_SAMPLE_COLUMNS + j],
              j + 1 < FJ_SAMPLE_COLUMNS ? ',' : '\n');
}

static int run_continuous(const options_t *o, const fj_closed_loop_t *cl, FILE *f) {
  double P[FJ_SQUARE_MAX_PARAMS], *rows;
  size_t n = 0, capacity = fj_square_samples(o->steps, o->every, o->laps);
  fj_square_status_t rc;
  if (capacity == 0 || capacity > ((size_t)-1) / (FJ_SAMPLE_COLUMNS * sizeof(double)) ||
      (rows = malloc(capacity * FJ_SAMPLE_COLUMNS * sizeof(double))) == NULL) {
    fprintf(stderr, "fj_sim: cannot hold %lu samples\n", (unsigned long)capacity);
    return 1;
  }
  memcpy(P, cl->P, (size_t)cl->n_params * sizeof(double));
  memcpy(P, o->p, sizeof o->p);                 /* P = [p, g, r]: the arm first */
  rc = fj_square_run(cl, P, NULL, o->steps, o->every, o->laps, rows, capacity, &n);
  write_rows(f, rows, n);
  if (rc == FJ_SQUARE_DIVERGED)
    fprintf(stderr, "fj_sim: diverged after t = %.4f s\n", rows[(n - 1) * FJ_SAMPLE_COLUMNS]);
  else if (rc != FJ_SQUARE_OK)
    fprintf(stderr, "fj_sim: fj_square_run failed (status %d)\n", (int)rc);
  free(rows);
  return rc == FJ_SQUARE_OK ? 0 : 1;
}

static void sampled_row(FILE *f, double t, const double *x, const double *p, const double um[4],
                        const double tau[FJ_N_LINKS], const double xm[4]) {
  double y[4];
  const double *arg[3];
  double *res[1];
  casadi_int iw[1];
  double w[1];
  int j;
  arg[0] = x;
  arg[1] = x + FJ_N_LINKS;
  arg[2] = p;
  res[0] = y;
  fj_task_output(arg, res, iw, w, 0);
  fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g", t, y[0], y[1], um[0], um[1]);
  for (j = 0; j < FJ_N_LINKS; ++j) fprintf(f, ",%.17g", tau[j]);
  fprintf(f, ",%.17g,%.17g\n", xm[0], xm[1]);
}

static int run_sampled(const options_t *o, FILE *f) {
  double x[FJ_N_X], xn[FJ_N_X], c[4], um[4], tau[FJ_N_LINKS] = {0.0}, hs, xm[4];
  const fj_controller_api_t *api = fj_controller_named(o->law);
  fj_any_controller_t ctrl;
  fj_any_params_t par;
  fj_measurement_t meas;
  kernel_fn plant = !strcmp(o->model, "nonlinear") ? fj_nonlinear_rk4_step : fj_linear_rk4_step;
  const double *arg[4];
  double *res[1];
  casadi_int iw[1];
  double w[1];
  long k, n;
  int j, status;
  api->default_params(&par);
  memcpy(api->p(&par), o->p, FJ_N_P * sizeof(double));
  status = api->init(&ctrl, &par);
  if (status != FJ_OK) {
    fprintf(stderr, "fj_sim: init: %s\n", fj_status_name((fj_status_t)status));
    return 1;
  }
  memcpy(x, FJ_X0_PLANT, sizeof x);
  hs = FJ_SQUARE_TIME_PER_SIDE / (double)o->steps / N_SUB;
  for (k = 0; k < FJ_SQUARE_N_SEGMENTS * o->laps; ++k) {
    fj_square_segment(k, c);
    for (n = 0; n < o->steps; ++n) {
      double t = (double)k * FJ_SQUARE_TIME_PER_SIDE + (double)n * hs * N_SUB;
      um[0] = c[0] + c[2] * n * hs * N_SUB;
      um[1] = c[1] + c[3] * n * hs * N_SUB;
      um[2] = c[2];
      um[3] = c[3];
      memcpy(meas.x, x, sizeof x);
      memcpy(meas.um, um, sizeof um);
      status = api->step(&ctrl, hs * N_SUB, &meas, tau);
      if (status != FJ_OK) {
        fprintf(stderr, "fj_sim: step at t = %.4f s: %s\n", t,
                fj_status_name((fj_status_t)status));
        return 1;
      }
      if (n % o->every == 0) {
        memcpy(xm, api->xm(&ctrl), sizeof xm);
        sampled_row(f, t, x, o->p, um, tau, xm);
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
  um[0] = c[0] + c[2] * FJ_SQUARE_TIME_PER_SIDE;
  um[1] = c[1] + c[3] * FJ_SQUARE_TIME_PER_SIDE;
  memcpy(xm, api->xm(&ctrl), sizeof xm);
  sampled_row(f, FJ_SQUARE_N_SEGMENTS * o->laps * FJ_SQUARE_TIME_PER_SIDE, x, o->p, um, tau,
              xm);
  return 0;
}

static int usage(void) {
  fprintf(stderr, "usage: fj_sim --model linear|nonlinear --law LAW "
                  "[--mode continuous|sampled] [--steps N] [--every M] [--stiffness K] "
                  "[--laps 1..%d] [--out FILE]\n", MAX_LAPS);
  return 2;
}

/* A whole number in [lo, hi] from text, or -1. */
static long whole(const char *text, long lo, long hi) {
  char *end;
  long v;
  errno = 0;
  v = strtol(text, &end, 10);
  if (errno != 0 || *end != '\0' || end == text || v < lo || v > hi) return -1;
  return v;
}

int main(int argc, char **argv) {
  options_t o;
  const fj_closed_loop_t *cl;
  FILE *f = stdout;
  int i, rc;
  memset(&o, 0, sizeof o);
  o.steps = o.every = 0;        /* 0: the mode's default */
  o.laps = 1;
  o.model = o.law = "";
  memcpy(o.p, FJ_DEFAULT_P, sizeof o.p);
  for (i = 1; i < argc; i += 2) {
    const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (v == NULL) return usage();
    if (!strcmp(a, "--model")) {
      o.model = v;
    } else if (!strcmp(a, "--law")) {
      o.law = v;
    } else if (!strcmp(a, "--mode")) {
      o.sampled = !strcmp(v, "sampled");
      if (!o.sampled && strcmp(v, "continuous")) return usage();
    } else if (!strcmp(a, "--steps")) {
      if ((o.steps = whole(v, 1, FJ_SQUARE_MAX_STEPS_PER_SIDE)) < 0) return usage();
    } else if (!strcmp(a, "--every")) {
      if ((o.every = whole(v, 1, FJ_SQUARE_MAX_STEPS_PER_SIDE)) < 0) return usage();
    } else if (!strcmp(a, "--stiffness")) {
      char *end;
      double k = strtod(v, &end);
      int j;
      if (*end != '\0' || end == v) return usage();
      for (j = 0; j < FJ_N_LINKS; ++j) o.p[j * FJ_P_STRIDE + FJ_P_K] = k;
    } else if (!strcmp(a, "--laps")) {
      if ((o.laps = whole(v, 1, MAX_LAPS)) < 0) return usage();
    } else if (!strcmp(a, "--out")) {
      o.out = v;
    } else {
      return usage();
    }
  }
  if (o.steps == 0) o.steps = o.sampled ? FJ_SAMPLED_STEPS_PER_SIDE : FJ_DEFAULT_STEPS_PER_SIDE;
  if (o.every == 0) o.every = o.sampled ? FJ_SAMPLED_SAMPLE_EVERY : FJ_DEFAULT_SAMPLE_EVERY;
  cl = fj_closed_loop(o.model, o.law);
  if (cl == NULL || o.every > o.steps || !fj_params_valid(o.p)) return usage();
  if (o.sampled && fj_controller_named(o.law) == NULL) return usage();
  if (o.out && !(f = fopen(o.out, "w"))) {
    perror(o.out);
    return 1;
  }
  fprintf(f, "%s\n", FJ_SAMPLE_HEADER);
  rc = o.sampled ? run_sampled(&o, f) : run_continuous(&o, cl, f);
  if (f != stdout && fclose(f) != 0) rc = 1;
  return rc;
}
