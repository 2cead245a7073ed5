/* A 1 kHz control loop on your arm, in plain C: the embedded MSAC controller generated
 * for it (fjm codegen --params ...) driving the generated plant model.
 *
 *   c_loop X_TARGET Y_TARGET MOVE_SECONDS RUN_SECONDS
 *
 * Starts at rest on the export's start point (FJ_X0_PLANT: the springs holding the links
 * against gravity), commands a minimum-jerk move to (X_TARGET, Y_TARGET) over
 * MOVE_SECONDS and holds there until RUN_SECONDS. Every millisecond the controller
 * (fj_msac_step) reads the plant state and returns the torques, held while the plant
 * (fj_nonlinear_rk4_step) advances ten RK4 steps of 0.1 ms (or more where the arm's
 * fastest mode needs them). Prints "t,x,y,x_d,y_d" every 10 ms. No heap; sized at compile
 * time by fj_config.h (FJ_N_LINKS, FJ_N_X); fj_real is the export's real type (double, or
 * float from fjm codegen --precision single). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fj_controller.h"
#include "fj_forward_kinematics.h"
#include "fj_harness.h"
#include "fj_nonlinear_rk4_step.h"

#ifndef CONTROL_DT
#define CONTROL_DT 1e-3  /* s: the control period (1 kHz) */
#endif
/* ten RK4 steps per control period, or as many as the arm's fastest mode needs (the
 * export's FJ_PLANT_SUBSTEPS, fjmodel.sim.step_rule) */
#define PLANT_SUBSTEPS (FJ_PLANT_SUBSTEPS > 10 ? FJ_PLANT_SUBSTEPS : 10)
#ifndef PRINT_EVERY
#define PRINT_EVERY 10
#endif

/* u_m(t) of the minimum-jerk move a -> b over T (then at rest at b). */
static void command(double t, const double a[2], const double b[2], double T, fj_real um[4]) {
  double s = t >= T ? 1.0 : t / T;
  double shape = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
  double rate = t >= T ? 0.0 : 30.0 * s * s * (1.0 - s) * (1.0 - s) / T;
  int i;
  for (i = 0; i < 2; ++i) {
    um[i] = (fj_real)(a[i] + (b[i] - a[i]) * shape);
    um[2 + i] = (fj_real)((b[i] - a[i]) * rate);
  }
}

static int plant_step(fj_real x[FJ_N_X], const fj_real tau[FJ_N_LINKS], const fj_real *p,
                      fj_real h) {
  const fj_real *arg[4];
  fj_real *res[1], next[FJ_N_X];
  casadi_int iw[1];
  fj_real w[1];
  arg[0] = x;
  arg[1] = tau;
  arg[2] = p;
  arg[3] = &h;
  res[0] = next;
  if (fj_nonlinear_rk4_step(arg, res, iw, w, 0)) return 1;
  memcpy(x, next, sizeof next);
  return 0;
}

static void tip(const fj_real x[FJ_N_X], const fj_real *p, fj_real out[2]) {
  const fj_real *arg[2];
  fj_real *res[1];
  casadi_int iw[1];
  fj_real w[1];
  arg[0] = x;
  arg[1] = p;
  res[0] = out;
  fj_forward_kinematics(arg, res, iw, w, 0);
}

int main(int argc, char **argv) {
  fj_msac_params_t par;
  fj_msac_t ctrl;
  fj_measurement_t m;
  double a[2], b[2], T, t_end;
  fj_real tau[FJ_N_LINKS], xy[2];
  long k, n_steps;
  int j;
  fj_status_t st;
  casadi_int sz_arg, sz_res, sz_iw, sz_w;
  if (argc != 5) {
    fprintf(stderr, "usage: c_loop X_TARGET Y_TARGET MOVE_SECONDS RUN_SECONDS\n");
    return 2;
  }
  b[0] = strtod(argv[1], NULL);
  b[1] = strtod(argv[2], NULL);
  T = strtod(argv[3], NULL);
  t_end = strtod(argv[4], NULL);
  if (!(T > 0.0 && T <= 100.0 && t_end >= T && t_end <= 1000.0)) {
    fprintf(stderr, "c_loop: need 0 < MOVE_SECONDS <= RUN_SECONDS <= 1000\n");
    return 2;
  }
  fj_nonlinear_rk4_step_work(&sz_arg, &sz_res, &sz_iw, &sz_w);
  if (sz_arg > 4 || sz_res > 1 || sz_iw > 1 || sz_w > 1) {
    fprintf(stderr, "c_loop: the plant kernel needs more work memory than this loop has\n");
    return 1;
  }
  fj_msac_default_params(&par);          /* the export's arm, gains and reference model */
  st = fj_msac_init(&ctrl, &par);
  if (st != FJ_OK) {
    fprintf(stderr, "c_loop: init: %s\n", fj_status_name(st));
    return 1;
  }
  memcpy(m.x, FJ_X0_PLANT, sizeof m.x);
  a[0] = FJ_SQUARE_SEGMENTS[0][0];
  a[1] = FJ_SQUARE_SEGMENTS[0][1];
  n_steps = (long)floor(t_end / CONTROL_DT + 0.5);
  printf("t,x,y,x_d,y_d\n");
  for (k = 0; k <= n_steps; ++k) {
    double t = k * CONTROL_DT;
    command(t, a, b, T, m.um);
    if (k % PRINT_EVERY == 0) {
      tip(m.x, par.p, xy);
      printf("%.3f,%.12g,%.12g,%.12g,%.12g\n", t, (double)xy[0], (double)xy[1],
             (double)m.um[0], (double)m.um[1]);
    }
    if (k == n_steps) break;
    st = fj_msac_step(&ctrl, (fj_real)CONTROL_DT, &m, tau);
    if (st != FJ_OK) {
      fprintf(stderr, "c_loop: step at t = %.3f s: %s\n", t, fj_status_name(st));
      return 1;
    }
    for (j = 0; j < PLANT_SUBSTEPS; ++j)
      if (plant_step(m.x, tau, par.p, (fj_real)(CONTROL_DT / PLANT_SUBSTEPS))) return 1;
  }
  return 0;
}
