/* The closed-loop FMU of a URDF robot: its plant (the drawn parameters p, FMU
 * parameters), its law (the nominal robot's numbers and the gains folded in) and its
 * joint moves (FJ_ROBOT_SEGMENTS: [t0, t1, the segment's quintic c...] each, then the last
 * waypoint held). No inputs; outputs the joint angles, the task frame's position, the
 * motor torques and the command. Model Exchange: the loop's ODE with a time event at
 * every segment's end; Co-Simulation: fixed RK4 steps of at most rk4_step s restarting
 * there. */
#include <math.h>
#include <string.h>

#include "fj_fmu_kind.h"

/* the RK4 step calls the ODE four times (an MX Function): it needs its work arrays */
static int rk4_call(const double **arg, double **res) {
  static long long iw[FJ_FMU_RK4_SZ_IW + 1];
  static double w[FJ_FMU_RK4_SZ_W + 1];
  return FJ_FMU_RK4_STEP(arg, res, iw, w, 0);
}

void fj_fmu_kind_reset(fj_fmu_t *inst) { (void)inst; }

/* at rest on the first waypoint for the parameters the tool set (FJ_FMU_START) */
fmi2Status fj_fmu_kind_start(fj_fmu_t *inst) {
  const double *arg[1];
  double *res[1];
  arg[0] = inst->r + FJ_FMU_VR_P;
  res[0] = inst->r + FJ_FMU_VR_STATES;
  if (fj_fmu_call(FJ_FMU_START, arg, res) != 0 ||
      !fj_fmu_all_finite(inst, FJ_FMU_VR_STATES, FJ_FMU_N_STATES, "state at rest"))
    return fmi2Error;
  return fmi2OK;
}

/* the segment in force at t (right-continuous; the last one past the end) */
static int segment(double t) {
  int k;
  for (k = 0; k < FJ_ROBOT_N_SEGMENTS - 1; ++k)
    if (t < FJ_ROBOT_SEGMENTS[k][1]) return k;
  return FJ_ROBOT_N_SEGMENTS - 1;
}

/* f(X, s, c, p) -> res of the segment in force at the instance's time (the ODE and the
 * outputs take the same arguments) */
static int at_time(fj_fmu_t *inst, fj_fmu_kernel_t f, double *res0) {
  const double *arg[4];
  double *res[1], s;
  int k = segment(inst->time);
  s = inst->time - FJ_ROBOT_SEGMENTS[k][0];
  arg[0] = inst->r + FJ_FMU_VR_STATES;
  arg[1] = &s;
  arg[2] = FJ_ROBOT_SEGMENTS[k] + 2;
  arg[3] = inst->r + FJ_FMU_VR_P;
  res[0] = res0;
  return fj_fmu_call(f, arg, res);
}

fmi2Status fj_fmu_kind_derivatives(fj_fmu_t *inst) {
  return at_time(inst, FJ_FMU_ODE, inst->r + FJ_FMU_VR_DERIVATIVES) == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fj_fmu_kind_outputs(fj_fmu_t *inst) {
  if (at_time(inst, FJ_FMU_OUTPUTS, inst->r + FJ_FMU_VR_OUTPUTS) != 0) return fmi2Error;
  return fj_fmu_all_finite(inst, FJ_FMU_VR_OUTPUTS, FJ_FMU_N_OUTPUTS, "output") ? fmi2OK
                                                                               : fmi2Error;
}

fmi2Status fj_fmu_kind_event(fj_fmu_t *inst, fmi2EventInfo *info) {
  int k = segment(inst->time);
  if (inst->time < FJ_ROBOT_SEGMENTS[k][1] - 1e-12) {
    info->nextEventTimeDefined = fmi2True;
    info->nextEventTime = FJ_ROBOT_SEGMENTS[k][1];
  }
  return fmi2OK;
}

fmi2Status fj_fmu_kind_do_step(fj_fmu_t *inst, double t, double h) {
  double end = t + h, a = t;
  double X[FJ_FMU_N_STATES];
  while (a < end - 1e-12 * (1.0 + fabs(end))) {
    int seg = segment(a + 1e-12 * (1.0 + fabs(a)));
    double t0 = FJ_ROBOT_SEGMENTS[seg][0], b = end, s, hs, s_next;
    long k, n;
    const double *arg[FJ_FMU_RK4_SZ_ARG];   /* CasADi's calls use the arrays' tails */
    double *res[FJ_FMU_RK4_SZ_RES];
    if (seg < FJ_ROBOT_N_SEGMENTS - 1 && FJ_ROBOT_SEGMENTS[seg][1] < b)
      b = FJ_ROBOT_SEGMENTS[seg][1];                       /* restart at the segment's end */
    if (!fj_fmu_steps(inst, b - a, inst->r[FJ_FMU_VR_RK4_STEP], &n)) return fmi2Error;
    hs = (b - a) / (double)n;
    s = a - t0;
    arg[0] = inst->r + FJ_FMU_VR_STATES;
    arg[1] = &s;
    arg[2] = FJ_ROBOT_SEGMENTS[seg] + 2;
    arg[3] = inst->r + FJ_FMU_VR_P;
    arg[4] = &hs;
    res[0] = X;
    res[1] = &s_next;
    for (k = 0; k < n; ++k) {
      if (rk4_call(arg, res) != 0) return fmi2Error;
      memcpy(inst->r + FJ_FMU_VR_STATES, X, sizeof X);
      s = s_next;
    }
    a = b;
  }
  inst->time = end;
  return fj_fmu_all_finite(inst, FJ_FMU_VR_STATES, FJ_FMU_N_STATES, "state") ? fmi2OK
                                                                             : fmi2Error;
}
