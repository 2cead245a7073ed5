/* The closed-loop FMU: plant, reference model and law on the export's square (one lap,
 * then the command holds its end point). No inputs; outputs the end effector, the
 * command, the torques and the law's gains. Model Exchange: the closed loop's ODE, with a
 * time event at every corner (where the command's velocity jumps); Co-Simulation: fixed
 * RK4 steps of at most rk4_step s (a parameter; by default what the arm's fastest mode allows,
 * fjmodel.sim.step_rule) that restart at the corners. */
#include <math.h>
#include <string.h>

#include "fj_fmu_kind.h"
#include "fj_harness.h"

void fj_fmu_kind_reset(fj_fmu_t *inst) { (void)inst; }

fmi2Status fj_fmu_kind_start(fj_fmu_t *inst) {
  return fj_fmu_check_params(inst, FJ_FMU_VR_P) ? fmi2OK : fmi2Error;
}

/* the segment in force at t (right-continuous), its start, and c = [p0, v] */
static double segment(double t, double c[4]) {
  double T = FJ_SQUARE_TIME_PER_SIDE;
  long k = (long)floor(t / T + 1e-12);
  int j;
  if (k < 0) k = 0;
  if (k >= FJ_SQUARE_N_SEGMENTS) {              /* the hold: the end point, at rest */
    const double *last = FJ_SQUARE_SEGMENTS[FJ_SQUARE_N_SEGMENTS - 1];
    c[0] = last[0] + last[2] * T;
    c[1] = last[1] + last[3] * T;
    c[2] = c[3] = 0.0;
    return FJ_SQUARE_N_SEGMENTS * T;
  }
  for (j = 0; j < 4; ++j) c[j] = FJ_SQUARE_SEGMENTS[k][j];
  return k * T;
}

fmi2Status fj_fmu_kind_derivatives(fj_fmu_t *inst) {
  const double *arg[4];
  double *res[1], c[4], s;
  s = inst->time - segment(inst->time, c);
  arg[0] = inst->r + FJ_FMU_VR_STATES;
  arg[1] = &s;
  arg[2] = c;
  arg[3] = inst->r + FJ_FMU_VR_P;
  res[0] = inst->r + FJ_FMU_VR_DERIVATIVES;
  return fj_fmu_call(FJ_FMU_ODE, arg, res) == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fj_fmu_kind_outputs(fj_fmu_t *inst) {
  const double *arg[4];
  double *res[4], c[4], s, y[4], target[4];
  s = inst->time - segment(inst->time, c);
  arg[0] = inst->r + FJ_FMU_VR_STATES;
  arg[1] = &s;
  arg[2] = c;
  arg[3] = inst->r + FJ_FMU_VR_P;
  res[0] = inst->r + FJ_FMU_VR_TAU;
  res[1] = inst->r + FJ_FMU_VR_GAINS;
  res[2] = y;
  res[3] = target;
  if (fj_fmu_call(FJ_FMU_OUTPUTS, arg, res) != 0) return fmi2Error;
  inst->r[FJ_FMU_VR_OUTPUTS] = y[0];
  inst->r[FJ_FMU_VR_OUTPUTS + 1] = y[1];
  inst->r[FJ_FMU_VR_OUTPUTS + 2] = c[0] + c[2] * s;
  inst->r[FJ_FMU_VR_OUTPUTS + 3] = c[1] + c[3] * s;
  return fj_fmu_all_finite(inst, FJ_FMU_VR_OUTPUTS, FJ_FMU_N_OUTPUTS, "output") ? fmi2OK
                                                                               : fmi2Error;
}

fmi2Status fj_fmu_kind_event(fj_fmu_t *inst, fmi2EventInfo *info) {
  double T = FJ_SQUARE_TIME_PER_SIDE, next;
  long k = (long)floor(inst->time / T + 1e-9) + 1;
  if (k <= FJ_SQUARE_N_SEGMENTS) {
    next = k * T;
    info->nextEventTimeDefined = fmi2True;
    info->nextEventTime = next;
  }
  return fmi2OK;
}

fmi2Status fj_fmu_kind_do_step(fj_fmu_t *inst, double t, double h) {
  double end = t + h, a = t;
  double X[FJ_FMU_N_STATES];
  while (a < end - 1e-12 * (1.0 + fabs(end))) {
    double c[4], t0 = segment(a, c), T = FJ_SQUARE_TIME_PER_SIDE, b = end, s, hs, s_next;
    long k, n;
    const double *arg[5];
    double *res[2];
    if (t0 < FJ_SQUARE_N_SEGMENTS * T && t0 + T < b) b = t0 + T;   /* restart at a corner */
    if (!fj_fmu_steps(inst, b - a, inst->r[FJ_FMU_VR_RK4_STEP], &n)) return fmi2Error;
    hs = (b - a) / (double)n;
    s = a - t0;
    arg[0] = inst->r + FJ_FMU_VR_STATES;
    arg[1] = &s;
    arg[2] = c;
    arg[3] = inst->r + FJ_FMU_VR_P;
    arg[4] = &hs;
    res[0] = X;
    res[1] = &s_next;
    for (k = 0; k < n; ++k) {
      if (fj_fmu_call(FJ_FMU_RK4_STEP, arg, res) != 0) return fmi2Error;
      memcpy(inst->r + FJ_FMU_VR_STATES, X, sizeof X);
      s = s_next;
    }
    a = b;
  }
  inst->time = end;
  return fj_fmu_all_finite(inst, FJ_FMU_VR_STATES, FJ_FMU_N_STATES, "state") ? fmi2OK
                                                                             : fmi2Error;
}
