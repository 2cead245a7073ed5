/* The plant FMU: the flexible-joint arm, inputs the motor torques, states and outputs
 * [q, dq, qm, dqm], and the end effector's position. Model Exchange: the derived forward
 * dynamics; Co-Simulation: fixed RK4 steps of at most rk4_step s (a parameter; its default
 * is what the arm's fastest mode allows, fjmodel.sim.step_rule), torques held. */
#include <string.h>

#include "fj_fmu_kind.h"

void fj_fmu_kind_reset(fj_fmu_t *inst) { (void)inst; }

fmi2Status fj_fmu_kind_start(fj_fmu_t *inst) {
  return fj_fmu_check_params(inst, FJ_FMU_VR_P) ? fmi2OK : fmi2Error;
}

fmi2Status fj_fmu_kind_derivatives(fj_fmu_t *inst) {
  const double *arg[3];
  double *res[1];
  arg[0] = inst->r + FJ_FMU_VR_STATES;
  arg[1] = inst->r + FJ_FMU_VR_INPUTS;
  arg[2] = inst->r + FJ_FMU_VR_P;
  res[0] = inst->r + FJ_FMU_VR_DERIVATIVES;
  if (fj_fmu_call(FJ_FMU_DYNAMICS, arg, res) != 0) {
    fj_fmu_log_error(inst, "the forward dynamics failed at t = %g s", inst->time);
    return fmi2Error;
  }
  return fmi2OK;
}

fmi2Status fj_fmu_kind_outputs(fj_fmu_t *inst) {
  const double *arg[3];
  double *res[1], y[4];
  arg[0] = inst->r + FJ_FMU_VR_STATES;
  arg[1] = inst->r + FJ_FMU_VR_STATES + FJ_N_LINKS;
  arg[2] = inst->r + FJ_FMU_VR_P;
  res[0] = y;
  if (fj_fmu_call(fj_task_output, arg, res) != 0) return fmi2Error;
  inst->r[FJ_FMU_VR_OUTPUTS] = y[0];
  inst->r[FJ_FMU_VR_OUTPUTS + 1] = y[1];
  return fj_fmu_all_finite(inst, FJ_FMU_VR_OUTPUTS, 2, "output") ? fmi2OK : fmi2Error;
}

fmi2Status fj_fmu_kind_event(fj_fmu_t *inst, fmi2EventInfo *info) {
  (void)inst;
  (void)info;
  return fmi2OK;
}

fmi2Status fj_fmu_kind_do_step(fj_fmu_t *inst, double t, double h) {
  long k, n;
  double hs, next[FJ_N_X];
  const double *arg[4];
  double *res[1];
  (void)t;
  if (!fj_fmu_steps(inst, h, inst->r[FJ_FMU_VR_RK4_STEP], &n)) return fmi2Error;
  hs = h / (double)n;
  if (!fj_fmu_all_finite(inst, FJ_FMU_VR_INPUTS, FJ_N_LINKS, "input")) return fmi2Error;
  arg[0] = inst->r + FJ_FMU_VR_STATES;
  arg[1] = inst->r + FJ_FMU_VR_INPUTS;
  arg[2] = inst->r + FJ_FMU_VR_P;
  arg[3] = &hs;
  res[0] = next;
  for (k = 0; k < n; ++k) {
    if (fj_fmu_call(FJ_FMU_RK4_STEP, arg, res) != 0) return fmi2Error;
    memcpy(inst->r + FJ_FMU_VR_STATES, next, sizeof next);
  }
  inst->time = t + h;
  return fj_fmu_all_finite(inst, FJ_FMU_VR_STATES, FJ_N_X, "state") ? fmi2OK : fmi2Error;
}
