/* The instance of an fjmodel FMU and the hooks each kind implements (fj_fmu_<kind>.c).
 * FJ_FMU_KIND and the variable tables come from the generated fj_fmu_model.h. */
#ifndef FJ_FMU_KIND_H
#define FJ_FMU_KIND_H

#include "fmi2Functions.h"
#include "fj_fmu_model.h"

#define FJ_FMU_KIND_PLANT 1
#define FJ_FMU_KIND_CONTROLLER 2
#define FJ_FMU_KIND_CLOSED_LOOP 3
#define FJ_FMU_KIND_ROBOT_LOOP 4

/* the role of each Real (FJ_FMU_REAL_ROLE) */
#define FJ_FMU_PARAMETER 0
#define FJ_FMU_INPUT 1
#define FJ_FMU_OUTPUT 2
#define FJ_FMU_STATE 3
#define FJ_FMU_DERIVATIVE 4

#if FJ_FMU_KIND == FJ_FMU_KIND_CONTROLLER
#include "fj_controller.h"
#define FJ_FMU_PASTE_(a, b, c) a##b##c
#define FJ_FMU_PASTE(a, b, c) FJ_FMU_PASTE_(a, b, c)
#define FJ_FMU_LAW_FN(suffix) FJ_FMU_PASTE(fj_, FJ_FMU_LAW, suffix)
#define FJ_FMU_LAW_T FJ_FMU_PASTE(fj_, FJ_FMU_LAW, _t)
#define FJ_FMU_LAW_PARAMS_T FJ_FMU_PASTE(fj_, FJ_FMU_LAW, _params_t)
#endif

typedef struct {
  fmi2CallbackFunctions cb;
  fmi2String name;
  int logging;
  fmi2Type type;
  int phase;
  double time;
  double r[FJ_FMU_N_REAL];   /* every Real, by value reference */
#if FJ_FMU_KIND == FJ_FMU_KIND_CONTROLLER
  FJ_FMU_LAW_PARAMS_T par;   /* the parameters the controller points to */
  FJ_FMU_LAW_T controller;
  double next_sample;        /* the time of the next controller step */
#endif
} fj_fmu_t;

/* the hooks: each returns fmi2OK, or fmi2Error after logging what and where */
void fj_fmu_kind_reset(fj_fmu_t *inst);
fmi2Status fj_fmu_kind_start(fj_fmu_t *inst);
fmi2Status fj_fmu_kind_derivatives(fj_fmu_t *inst);
fmi2Status fj_fmu_kind_outputs(fj_fmu_t *inst);
fmi2Status fj_fmu_kind_event(fj_fmu_t *inst, fmi2EventInfo *info);
fmi2Status fj_fmu_kind_do_step(fj_fmu_t *inst, double t, double h);

/* shared helpers (fj_fmu.c) */
void fj_fmu_log_error(fj_fmu_t *inst, const char *format, ...);
int fj_fmu_all_finite(fj_fmu_t *inst, int first, int count, const char *what);

/* one call of a generated kernel (CasADi's calling convention) */
typedef int (*fj_fmu_kernel_t)(const double **arg, double **res, long long *iw, double *w,
                               int mem);
int fj_fmu_call(fj_fmu_kernel_t f, const double **arg, double **res);

/* the arm's parameters at value reference p0 as a whole; 0 after logging what is wrong */
int fj_fmu_check_params(fj_fmu_t *inst, int p0);

/* the most fixed steps (or controller samples) one call may take: a call that would take
 * more is an fmi2Error naming what it asks, never a hang */
#define FJ_FMU_MAX_CALL_STEPS 10000000L

/* the fixed-step rule of fjmodel.sim.simulate.fixed_steps: *n = ceil(duration / h_max);
 * 0 (after logging what) where that is more than FJ_FMU_MAX_CALL_STEPS */
int fj_fmu_steps(fj_fmu_t *inst, double duration, double h_max, long *n);

#endif
