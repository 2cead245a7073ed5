/* The Panda's 1 kHz control loop in plain C: its embedded joint-space controller (fjm
 * codegen --urdf ... --controller msac) driving its generated plant model (fjm codegen
 * --urdf ... --fold-parameters: the RK4 step of the elastic-joint Panda).
 *
 *   panda_c_loop < setup.txt
 *
 * setup.txt: RUN_SECONDS MOVE_SECONDS, then the plant's start state x0 (N_X numbers: at
 * rest, the springs holding the links against gravity), then the target angles q1 (N
 * numbers). The command is a minimum-jerk move from x0's angles to q1 over MOVE_SECONDS,
 * then a hold. Every millisecond the controller reads the plant state and returns the
 * motor torques, held while the plant advances PLANT_SUBSTEPS RK4 steps. Prints
 * "t,q1..q7,tau1..tau7" every PRINT_EVERY periods; a refused step (its status) ends the
 * run with exit code 2. No heap. */
#include <stdio.h>
#include <stdlib.h>

#include "fj_panda_linear_msac.h"
#include "fj_panda_linear_rk4_step.h"
#include "fj_robot.h"

#define N FJ_PANDA_LINEAR_MSAC_N_JOINTS
#define NX FJ_PANDA_LINEAR_MSAC_N_X
#ifndef CONTROL_DT
#define CONTROL_DT 1e-3   /* s: the control period (1 kHz) */
#endif
#ifndef PLANT_SUBSTEPS
#define PLANT_SUBSTEPS 10 /* RK4 steps of the plant per period (fjmodel.sim.step_rule) */
#endif
#ifndef PRINT_EVERY
#define PRINT_EVERY 10
#endif

/* the minimum-jerk command q_a -> q_b over T, then at rest at q_b */
static void command(double t, const double *qa, const double *qb, double T, double *qd,
                    double *dqd, double *ddqd) {
  double s = t >= T ? 1.0 : t / T;
  double h = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
  double dh = t >= T ? 0.0 : 30.0 * s * s * (1.0 - s) * (1.0 - s) / T;
  double ddh = t >= T ? 0.0 : 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (T * T);
  int i;
  for (i = 0; i < N; ++i) {
    qd[i] = qa[i] + (qb[i] - qa[i]) * h;
    dqd[i] = (qb[i] - qa[i]) * dh;
    ddqd[i] = (qb[i] - qa[i]) * ddh;
  }
}

static int plant_step(double *x, const double *tau, double h) {
  static double w[FJ_PANDA_LINEAR_RK4_STEP_SZ_W];
  casadi_int iw[FJ_PANDA_LINEAR_RK4_STEP_SZ_IW + 1];
  const double *arg[FJ_PANDA_LINEAR_RK4_STEP_SZ_ARG];
  double *res[FJ_PANDA_LINEAR_RK4_STEP_SZ_RES], next[NX];
  int i;
  arg[0] = x;
  arg[1] = tau;
  arg[2] = &h;
  res[0] = next;
  if (fj_panda_linear_rk4_step(arg, res, iw, w, 0) != 0) return 1;
  for (i = 0; i < NX; ++i) x[i] = next[i];
  return 0;
}

int main(void) {
  static fj_panda_linear_msac_t ctrl;
  double run, move, x[NX], qa[N], qb[N], qd[N], dqd[N], ddqd[N], tau[N];
  long k, steps;
  int i, j, status;
  if (scanf("%lf %lf", &run, &move) != 2) return 1;
  for (i = 0; i < NX; ++i)
    if (scanf("%lf", &x[i]) != 1) return 1;
  for (i = 0; i < N; ++i)
    if (scanf("%lf", &qb[i]) != 1) return 1;
  for (i = 0; i < N; ++i) qa[i] = x[i];
  status = fj_panda_linear_msac_init(&ctrl, qa);
  if (status != FJ_PANDA_LINEAR_MSAC_OK) {
    fprintf(stderr, "init: status %d\n", status);
    return 2;
  }
  steps = (long)(run / CONTROL_DT + 0.5);
  for (k = 0; k <= steps; ++k) {
    double t = k * CONTROL_DT;
    command(t, qa, qb, move, qd, dqd, ddqd);
    status = fj_panda_linear_msac_step(&ctrl, CONTROL_DT, x, qd, dqd, ddqd, tau);
    if (status != FJ_PANDA_LINEAR_MSAC_OK) {
      fprintf(stderr, "step at t = %.3f s: status %d\n", t, status);
      return 2;
    }
    if (k % PRINT_EVERY == 0) {
      printf("%.3f", t);
      for (i = 0; i < N; ++i) printf(",%.17g", x[i]);
      for (i = 0; i < N; ++i) printf(",%.17g", tau[i]);
      printf("\n");
    }
    for (j = 0; j < PLANT_SUBSTEPS; ++j)
      if (plant_step(x, tau, CONTROL_DT / PLANT_SUBSTEPS)) return 3;
  }
  return 0;
}
