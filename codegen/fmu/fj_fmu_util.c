/* Helpers every fjmodel FMU kind shares. */
#include <math.h>

#include "fj_fmu_kind.h"

int fj_fmu_call(fj_fmu_kernel_t f, const double **arg, double **res) {
  long long iw[1];
  double w[1];
  return f(arg, res, iw, w, 0);
}

int fj_fmu_steps(fj_fmu_t *inst, double duration, double h_max, long *n) {
  double steps = ceil(duration / h_max - 1e-9);   /* in double: no long overflows */
  if (!(steps <= (double)FJ_FMU_MAX_CALL_STEPS)) {
    fj_fmu_log_error(inst, "fmi2DoStep: a communication step of %g s needs %g RK4 steps of "
                     "at most %g s (rk4_step); allowed at most %ld per call: take shorter "
                     "communication steps", duration, steps, h_max, FJ_FMU_MAX_CALL_STEPS);
    return 0;
  }
  *n = steps < 1.0 ? 1 : (long)steps;
  return 1;
}

#ifdef FJ_P_STRIDE  /* a planar arm's export (fj_config.h); a robot's FMU has no such checks */
/* The arm's parameters (at value reference p0) as a whole: the relations within a link's
 * block and the effects the exported model leaves out, each error naming the variables
 * (the per-entry ranges were checked when they were set). */
int fj_fmu_check_params(fj_fmu_t *inst, int p0) {
  int link, k, i;
  const double *p = inst->r + p0;
  for (link = 0; link < FJ_N_LINKS; ++link) {
    int base = link * FJ_P_STRIDE;
    for (k = 0; k < FJ_N_P_RELATIONS; ++k) {
      int a = base + FJ_P_REL_LHS[k], b = base + FJ_P_REL_RHS[k];
      if (FJ_P_REL_STRICT[k] ? !(p[a] < p[b]) : !(p[a] <= p[b])) {
        fj_fmu_log_error(inst, "%s = %g must be %s %s = %g", FJ_FMU_REAL_NAME[p0 + a], p[a],
                         FJ_P_REL_STRICT[k] ? "<" : "<=", FJ_FMU_REAL_NAME[p0 + b], p[b]);
        return 0;
      }
    }
    for (i = 0; i < FJ_P_STRIDE; ++i)
      if (FJ_P_FIELD_NEUTRAL_ONLY[i] && p[base + i] != FJ_P_FIELD_NEUTRAL[i]) {
        fj_fmu_log_error(inst, "%s = %g: the FMU's model leaves this effect out (exported "
                         "for an arm without it); allowed only %g", FJ_FMU_REAL_NAME[p0 + base + i],
                         p[base + i], FJ_P_FIELD_NEUTRAL[i]);
        return 0;
      }
  }
  for (i = 0; i < FJ_N_P_GLOBALS; ++i)
    if (FJ_P_GLOBAL_NEUTRAL_ONLY[i] && p[FJ_P_GLOBALS + i] != FJ_P_GLOBAL_NEUTRAL[i]) {
      fj_fmu_log_error(inst, "%s = %g: the FMU's model leaves this effect out (exported for "
                       "an arm without it); allowed only %g",
                       FJ_FMU_REAL_NAME[p0 + FJ_P_GLOBALS + i], p[FJ_P_GLOBALS + i],
                       FJ_P_GLOBAL_NEUTRAL[i]);
      return 0;
    }
  return 1;
}
#endif
