/* The controller FMU: the embedded API's law (fj_controller.h) sampled every
 * sample_period s. Inputs the measured state and the command, outputs the torques, held
 * between samples. Model Exchange: a time event at every sample; Co-Simulation: the
 * samples that fall in each communication step, inputs held over it. */
#include <math.h>
#include <string.h>

#include "fj_fmu_kind.h"

void fj_fmu_kind_reset(fj_fmu_t *inst) { inst->next_sample = 0.0; }

fmi2Status fj_fmu_kind_start(fj_fmu_t *inst) {
  fj_status_t status;
  if (!fj_fmu_check_params(inst, FJ_FMU_VR_P)) return fmi2Error;
  FJ_FMU_LAW_FN(_default_params)(&inst->par);
  memcpy(inst->par.p, inst->r + FJ_FMU_VR_P, sizeof inst->par.p);
  memcpy(inst->par.g, inst->r + FJ_FMU_VR_G, sizeof inst->par.g);
  memcpy(inst->par.r, inst->r + FJ_FMU_VR_R, sizeof inst->par.r);
  status = FJ_FMU_LAW_FN(_init)(&inst->controller, &inst->par);
  if (status != FJ_OK) {
    fj_fmu_log_error(inst, "the controller refused its parameters: %s (a relation between "
                     "them, or an effect the export leaves out)", fj_status_name(status));
    return fmi2Error;
  }
  inst->next_sample = inst->time;
  return fmi2OK;
}

static fmi2Status sample(fj_fmu_t *inst) {
  fj_measurement_t m;
  fj_status_t status;
  int i;
  for (i = 0; i < FJ_N_X; ++i) m.x[i] = inst->r[FJ_FMU_VR_INPUTS + i];
  for (i = 0; i < 4; ++i) m.um[i] = inst->r[FJ_FMU_VR_INPUTS + FJ_N_X + i];
  status = FJ_FMU_LAW_FN(_step)(&inst->controller, inst->r[FJ_FMU_VR_SAMPLE_PERIOD], &m,
                                inst->r + FJ_FMU_VR_OUTPUTS);
  if (status != FJ_OK) {
    fj_fmu_log_error(inst, "controller step at t = %g s: %s (inputs: the measured state "
                     "and the command)", inst->time, fj_status_name(status));
    return fmi2Error;
  }
  inst->next_sample += inst->r[FJ_FMU_VR_SAMPLE_PERIOD];
  return fmi2OK;
}

static int due(const fj_fmu_t *inst, double t) {
  return inst->next_sample <= t + 1e-9 * (1.0 + fabs(t));
}

fmi2Status fj_fmu_kind_derivatives(fj_fmu_t *inst) {
  (void)inst;
  return fmi2OK;
}

fmi2Status fj_fmu_kind_outputs(fj_fmu_t *inst) {
  (void)inst;
  return fmi2OK;
}

fmi2Status fj_fmu_kind_event(fj_fmu_t *inst, fmi2EventInfo *info) {
  while (due(inst, inst->time))
    if (sample(inst) != fmi2OK) return fmi2Error;
  info->nextEventTimeDefined = fmi2True;
  info->nextEventTime = inst->next_sample;
  return fmi2OK;
}

fmi2Status fj_fmu_kind_do_step(fj_fmu_t *inst, double t, double h) {
  double samples = (t + h - inst->next_sample) / inst->r[FJ_FMU_VR_SAMPLE_PERIOD];
  if (!(samples <= (double)FJ_FMU_MAX_CALL_STEPS)) {
    fj_fmu_log_error(inst, "fmi2DoStep: a communication step of %g s holds %g controller "
                     "samples of %g s; allowed at most %ld per call: take shorter "
                     "communication steps", h, samples, inst->r[FJ_FMU_VR_SAMPLE_PERIOD],
                     FJ_FMU_MAX_CALL_STEPS);
    return fmi2Error;
  }
  while (inst->next_sample < t + h - 1e-9 * (1.0 + fabs(t + h))) {
    inst->time = inst->next_sample > t ? inst->next_sample : t;
    if (sample(inst) != fmi2OK) return fmi2Error;
  }
  return fmi2OK;
}
