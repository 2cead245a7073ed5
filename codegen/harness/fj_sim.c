/* fj_sim: the paper's 60-s square tracking, entirely in C.
 *
 *   fj_sim --model linear|nonlinear --law adaptive|nonadaptive
 *          [--mode continuous|sampled] [--dt 0.001] [--stiffness K] [--laps N]
 *          [--out FILE]
 *
 * continuous: fj_square_run (the generated RK4 step of the whole closed loop, restarted
 *   at the corners), exactly as fjmodel.simulate(..., integrator="rk4") does.
 * sampled: software in the loop: the embedded API (fj_controller.h) sampled every dt,
 *   its torque held (zero-order hold) while the plant advances in 4 RK4 substeps.
 * Writes CSV every 10 ms: t,x,y,x_d,y_d,tau1,tau2,x_m,y_m. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fj_config.h"
#include "fj_controller.h"
#include "fj_linear_rk4_step.h"
#include "fj_nonlinear_rk4_step.h"
#include "fj_square.h"

#define OUT_PERIOD 0.01
#define N_SUB 4
#define MAX_LAPS 5
#define CAPACITY (MAX_LAPS * 6000 + 1)

typedef int (*kernel_fn)(const double **, double **, casadi_int *, double *, int);

typedef struct {
  int nonlinear, adaptive, sampled, laps;
  double dt;
  double p[FJ_N_P];
  const char *out;
} options_t;

static void command(const double c[4], double s, double um[4]) {
  um[0] = c[0] + c[2] * s;
  um[1] = c[1] + c[3] * s;
  um[2] = c[2];
  um[3] = c[3];
}

static void write_samples(FILE *f, const double *rows, int n) {
  int i, j;
  for (i = 0; i < n; ++i)
    for (j = 0; j < FJ_SAMPLE_COLUMNS; ++j)
      fprintf(f, "%.17g%c", rows[i * FJ_SAMPLE_COLUMNS + j],
              j + 1 < FJ_SAMPLE_COLUMNS ? ',' : '\n');
}

static void initial_plant(double *x) {
  int i;
  for (i = 0; i < FJ_N_X; ++i) x[i] = 0.0;
  x[0] = x[4] = FJ_Q0[0];
  x[1] = x[5] = FJ_Q0[1];
}

static double rows[CAPACITY * FJ_SAMPLE_COLUMNS];

static int run_continuous(const options_t *o, FILE *f) {
  int n = 0, rc = fj_square_run(o->nonlinear, o->adaptive, o->p, o->dt, o->laps, OUT_PERIOD,
                                rows, CAPACITY, &n);
  write_samples(f, rows, n);
  if (rc == 1) fprintf(stderr, "fj_sim: diverged at t = %.4f s\n", rows[(n - 1) * FJ_SAMPLE_COLUMNS]);
  return rc;
}

static void write_row(FILE *f, double t, const double *x, const double *p, const double um[4],
                      const double tau[2], const double xm[4]) {
  double row[FJ_SAMPLE_COLUMNS];
  fj_square_row(t, x, p, um, tau, xm, row);
  write_samples(f, row, 1);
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
    fj_square_segment(k, c);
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
                  "[--mode continuous|sampled] [--dt S] [--stiffness K] [--laps N<=5] "
                  "[--out FILE]\n");
  return 2;
}

int main(int argc, char **argv) {
  options_t o;
  FILE *f = stdout;
  int i, rc, have_model = 0, have_law = 0;
  memset(&o, 0, sizeof o);
  o.dt = 1e-3;
  o.laps = 1;
  memcpy(o.p, FJ_PAPER_P, sizeof o.p);
  for (i = 1; i < argc; i += 2) {
    const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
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
    } else if (!strcmp(a, "--stiffness")) {
      int j;
      for (j = 0; j < FJ_N_LINKS; ++j) o.p[j * FJ_P_STRIDE + FJ_P_K] = atof(v);
    } else if (!strcmp(a, "--laps")) {
      o.laps = atoi(v);
    } else if (!strcmp(a, "--out")) {
      o.out = v;
    } else {
      return usage();
    }
  }
  if (!have_model || !have_law || !(o.dt > 0.0) || o.laps < 1 || o.laps > MAX_LAPS ||
      !(o.p[FJ_P_K] > 0.0))
    return usage();
  if (o.out && !(f = fopen(o.out, "w"))) {
    perror(o.out);
    return 1;
  }
  fprintf(f, "t,x,y,x_d,y_d,tau1,tau2,x_m,y_m\n");
  rc = o.sampled ? run_sampled(&o, f) : run_continuous(&o, f);
  if (f != stdout) fclose(f);
  return rc;
}
