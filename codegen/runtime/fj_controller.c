/* fjmodel embedded controller API (see fj_controller.h). Hand-written; calls the
 * generated kernels fj_msac_law, fj_nonadaptive_torque, fj_reference_initial_state and
 * fj_reference_<form>_rk4_step, and validates with the range tables of fj_config.h. */
#include "fj_controller.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "fj_msac_law.h"
#include "fj_nonadaptive_torque.h"
#include "fj_reference_feedforward_rk4_step.h"
#include "fj_reference_initial_state.h"
#include "fj_reference_printed_rk4_step.h"
#include "fj_reference_second_order_rk4_step.h"

/* Set by init in fj_guard_t.magic: a controller with another value was never accepted. */
#define FJ_MAGIC 0x464A4D43UL /* "FJMC" */
/* |lambda| h of eq. (49)'s fastest pole below which RK4 is stable (its stability region
 * reaches 2.78 on the real axis and 2.83 on the imaginary one) */
#define FJ_RK4_STABLE 2.5

/* Work memory reserved for one kernel call; init checks each kernel's need against it. */
#define FJ_MAX_ARG 8
#define FJ_MAX_RES 4
#define FJ_MAX_IW 4
#define FJ_MAX_W 16

typedef int (*fj_work_fn)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);

static int fits(fj_work_fn work) {
  casadi_int n_arg, n_res, n_iw, n_w;
  if (work(&n_arg, &n_res, &n_iw, &n_w) != 0) return 0;
  return n_arg <= FJ_MAX_ARG && n_res <= FJ_MAX_RES && n_iw <= FJ_MAX_IW && n_w <= FJ_MAX_W;
}

static int all_finite(const double *v, size_t n) {
  size_t i;
  for (i = 0; i < n; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* v within [low, high] with the FJ_RANGE_* flags of its table entry. */
static int in_range(double v, double low, double high, int flags) {
  if ((flags & FJ_RANGE_INF_OK) && isinf(high) && v == high) return 1;
  if (!isfinite(v)) return 0;
  if ((flags & FJ_RANGE_LOW_OPEN) ? !(v > low) : !(v >= low)) return 0;
  if ((flags & FJ_RANGE_HIGH_OPEN) ? !(v < high) : !(v <= high)) return 0;
  return 1;
}

static int table_ok(const double *v, size_t n, const double *low, const double *high,
                    const int *flags) {
  size_t i;
  for (i = 0; i < n; ++i)
    if (!in_range(v[i], low[i], high[i], flags[i])) return 0;
  return 1;
}

/* Entries whose effect the exported model leaves out must hold their neutral value. */
static int neutral_ok(const double *v, size_t n, const int *only, const double *neutral) {
  size_t i;
  for (i = 0; i < n; ++i)
    if (only[i] && v[i] != neutral[i]) return 0;
  return 1;
}

int fj_params_valid(const double p[FJ_N_P]) {
  int link, k;
  if (p == NULL) return 0;
  for (link = 0; link < FJ_N_LINKS; ++link) {
    const double *block = p + link * FJ_P_STRIDE;
    if (!table_ok(block, FJ_P_STRIDE, FJ_P_FIELD_LOW, FJ_P_FIELD_HIGH, FJ_P_FIELD_FLAGS) ||
        !neutral_ok(block, FJ_P_STRIDE, FJ_P_FIELD_NEUTRAL_ONLY, FJ_P_FIELD_NEUTRAL))
      return 0;
    for (k = 0; k < FJ_N_P_RELATIONS; ++k) {
      double a = block[FJ_P_REL_LHS[k]], b = block[FJ_P_REL_RHS[k]];
      if (FJ_P_REL_STRICT[k] ? !(a < b) : !(a <= b)) return 0;
    }
  }
  return table_ok(p + FJ_P_GLOBALS, FJ_N_P_GLOBALS, FJ_P_GLOBAL_LOW, FJ_P_GLOBAL_HIGH,
                  FJ_P_GLOBAL_FLAGS) &&
         neutral_ok(p + FJ_P_GLOBALS, FJ_N_P_GLOBALS, FJ_P_GLOBAL_NEUTRAL_ONLY,
                    FJ_P_GLOBAL_NEUTRAL);
}

int fj_tracked_signal(int tracks, const double xm[4], const double um[4], double out[4]) {
  switch (tracks) {
    case FJ_TRACKS_COMMAND: memcpy(out, um, 4 * sizeof(double)); return 0;
    case FJ_TRACKS_REFERENCE: memcpy(out, xm, 4 * sizeof(double)); return 0;
    case FJ_TRACKS_REFERENCE_POSITION:
      out[0] = xm[0];
      out[1] = xm[1];
      out[2] = um[2];
      out[3] = um[3];
      return 0;
    default: return -1;
  }
}

/* The guard of an accepted controller: the workspace annulus of the arm, and the largest
 * step that the limits and RK4 stability of the reference model allow. */
static void make_guard(fj_guard_t *g, const double p[FJ_N_P], const double r[2],
                       const double limits[FJ_N_LIMITS]) {
  double reach = 0.0, longest = 0.0, wn = r[0], xi = r[1], fastest;
  int link;
  for (link = 0; link < FJ_N_LINKS; ++link) {
    double l = p[link * FJ_P_STRIDE + FJ_P_L];
    reach += l;
    if (l > longest) longest = l;
  }
  fastest = xi > 1.0 ? wn * (xi + sqrt(xi * xi - 1.0)) : wn;
  g->magic = FJ_MAGIC;
  g->reach = reach;
  g->inner = 2.0 * longest - reach > 0.0 ? 2.0 * longest - reach : 0.0;
  g->max_dt = limits[FJ_LIMIT_MAX_DT] < FJ_RK4_STABLE / fastest ? limits[FJ_LIMIT_MAX_DT]
                                                                : FJ_RK4_STABLE / fastest;
}

/* The plausibility of one sample: FJ_OK or the status that refuses it. */
static fj_status_t plausible(const fj_guard_t *g, const double limits[FJ_N_LIMITS], double dt,
                             const fj_measurement_t *m) {
  const double *x = m->x, *um = m->um;
  double r, speed;
  int i;
  if (!(dt > 0.0) || !(dt <= g->max_dt)) return FJ_ERR_BAD_DT;
  if (!all_finite(x, FJ_N_X) || !all_finite(um, 4)) return FJ_ERR_NONFINITE_INPUT;
  for (i = 0; i < FJ_N_LINKS; ++i) {
    if (fabs(x[i]) > limits[FJ_LIMIT_MAX_ANGLE] ||
        fabs(x[2 * FJ_N_LINKS + i]) > limits[FJ_LIMIT_MAX_ANGLE] ||
        fabs(x[FJ_N_LINKS + i]) > limits[FJ_LIMIT_MAX_RATE] ||
        fabs(x[3 * FJ_N_LINKS + i]) > limits[FJ_LIMIT_MAX_RATE] ||
        fabs(x[2 * FJ_N_LINKS + i] - x[i]) > limits[FJ_LIMIT_MAX_TORSION])
      return FJ_ERR_IMPLAUSIBLE_STATE;
  }
  r = sqrt(um[0] * um[0] + um[1] * um[1]);
  speed = sqrt(um[2] * um[2] + um[3] * um[3]);
  if (r > g->reach - limits[FJ_LIMIT_COMMAND_MARGIN] ||
      r < g->inner + limits[FJ_LIMIT_COMMAND_MARGIN] ||
      speed > limits[FJ_LIMIT_MAX_COMMAND_SPEED])
    return FJ_ERR_IMPLAUSIBLE_COMMAND;
  return FJ_OK;
}

static int torque_ok(const double tau[FJ_N_LINKS], const double limits[FJ_N_LIMITS]) {
  int i;
  for (i = 0; i < FJ_N_LINKS; ++i)
    if (!isfinite(tau[i]) || fabs(tau[i]) > limits[FJ_LIMIT_MAX_TORQUE]) return 0;
  return 1;
}

static int options_ok(int tracks, int form, int on_command) {
  return tracks >= FJ_TRACKS_COMMAND && tracks <= FJ_TRACKS_REFERENCE_POSITION &&
         form >= FJ_REFERENCE_SECOND_ORDER && form <= FJ_REFERENCE_PRINTED &&
         (on_command == 0 || on_command == 1);
}

/* The work-size function of each reference form's RK4 step (FJ_REFERENCE_*). */
static fj_work_fn reference_work(int form) {
  switch (form) {
    case FJ_REFERENCE_FEEDFORWARD: return fj_reference_feedforward_rk4_step_work;
    case FJ_REFERENCE_PRINTED: return fj_reference_printed_rk4_step_work;
    default: return fj_reference_second_order_rk4_step_work;
  }
}

/* One RK4 step of eq. (49) in the given form with the command held; 0 on success. */
static int reference_step(int form, const double xm[4], const double um[4], const double r[2],
                          double dt, double xm_next[4]) {
  const double *arg[FJ_MAX_ARG];
  double *res[FJ_MAX_RES];
  casadi_int iw[FJ_MAX_IW];
  double w[FJ_MAX_W];
  arg[0] = xm;
  arg[1] = um;
  arg[2] = r;
  arg[3] = &dt;
  res[0] = xm_next;
  switch (form) {     /* direct calls: no table of pointers, no relocated data */
    case FJ_REFERENCE_FEEDFORWARD: return fj_reference_feedforward_rk4_step(arg, res, iw, w, 0);
    case FJ_REFERENCE_PRINTED: return fj_reference_printed_rk4_step(arg, res, iw, w, 0);
    default: return fj_reference_second_order_rk4_step(arg, res, iw, w, 0);
  }
}

/* The reference-model state this step starts from (fj_reference_initial_state). */
static void current_reference(double xm[4], int started, const double state[4],
                              const double um[4], int on_command) {
  const double *arg[FJ_MAX_ARG];
  double *res[FJ_MAX_RES];
  casadi_int iw[FJ_MAX_IW];
  double w[FJ_MAX_W], on = on_command;
  if (started) {
    memcpy(xm, state, 4 * sizeof(double));
    return;
  }
  arg[0] = um;
  arg[1] = &on;
  res[0] = xm;
  fj_reference_initial_state(arg, res, iw, w, 0);
}

const char *fj_status_name(fj_status_t status) {
  switch (status) {
    case FJ_OK: return "ok";
    case FJ_ERR_NULL: return "null pointer";
    case FJ_ERR_BAD_PARAMS: return "bad parameters";
    case FJ_ERR_NONFINITE_INPUT: return "non-finite input";
    case FJ_ERR_BAD_DT: return "bad time step";
    case FJ_ERR_GAIN_BOUND: return "adaptive gain out of bound";
    case FJ_ERR_NONFINITE_OUTPUT: return "non-finite torque";
    case FJ_ERR_WORKSPACE: return "kernel work memory too small";
    case FJ_ERR_IMPLAUSIBLE_STATE: return "implausible measurement";
    case FJ_ERR_IMPLAUSIBLE_COMMAND: return "implausible command";
    case FJ_ERR_TORQUE_BOUND: return "torque beyond its limit";
    case FJ_ERR_NOT_INITIALIZED: return "controller not initialized";
  }
  return "unknown status";
}

void fj_msac_default_params(fj_msac_params_t *out) {
  if (out == NULL) return;
  memset(out, 0, sizeof *out);
  memcpy(out->p, FJ_DEFAULT_P, sizeof out->p);
  memcpy(out->g, FJ_MSAC_G, sizeof out->g);
  memcpy(out->r, FJ_DEFAULT_R, sizeof out->r);
  out->tracks = FJ_MSAC_TRACKS;
  out->reference_form = FJ_DEFAULT_REFERENCE_FORM;
  out->reference_on_command = FJ_DEFAULT_REFERENCE_ON_COMMAND;
  memcpy(out->limits, FJ_DEFAULT_LIMITS, sizeof out->limits);
}

void fj_nonadaptive_default_params(fj_nonadaptive_params_t *out) {
  if (out == NULL) return;
  memset(out, 0, sizeof *out);
  memcpy(out->p, FJ_DEFAULT_P, sizeof out->p);
  memcpy(out->g, FJ_NONADAPTIVE_G, sizeof out->g);
  memcpy(out->r, FJ_DEFAULT_R, sizeof out->r);
  out->tracks = FJ_NONADAPTIVE_TRACKS;
  out->reference_form = FJ_DEFAULT_REFERENCE_FORM;
  out->reference_on_command = FJ_DEFAULT_REFERENCE_ON_COMMAND;
  memcpy(out->limits, FJ_DEFAULT_LIMITS, sizeof out->limits);
}

/* The checks every step makes before touching anything: FJ_OK or the error status. */
static fj_status_t step_inputs(const void *ctrl, const fj_guard_t *g, const double *limits,
                               int started, double dt, const fj_measurement_t *m,
                               const double *tau_out) {
  if (ctrl == NULL || m == NULL || tau_out == NULL) return FJ_ERR_NULL;
  if (g->magic != FJ_MAGIC || (started != 0 && started != 1)) return FJ_ERR_NOT_INITIALIZED;
  return plausible(g, limits, dt, m);
}

static int common_ok(const double *p, const double *r, const double *limits, int tracks,
                     int form, int on_command) {
  return fj_params_valid(p) && table_ok(r, 2, FJ_R_LOW, FJ_R_HIGH, FJ_R_FLAGS) &&
         table_ok(limits, FJ_N_LIMITS, FJ_LIMITS_LOW, FJ_LIMITS_HIGH, FJ_LIMITS_FLAGS) &&
         options_ok(tracks, form, on_command);
}

fj_status_t fj_msac_init(fj_msac_t *ctrl, const fj_msac_params_t *params) {
  if (ctrl == NULL || params == NULL) return FJ_ERR_NULL;
  if (!common_ok(params->p, params->r, params->limits, params->tracks, params->reference_form,
                 params->reference_on_command) ||
      !table_ok(params->g, FJ_N_G_MSAC, FJ_MSAC_G_LOW, FJ_MSAC_G_HIGH, FJ_MSAC_G_FLAGS))
    return FJ_ERR_BAD_PARAMS;
  if (!fits(fj_msac_law_work) || !fits(reference_work(params->reference_form)) ||
      !fits(fj_reference_initial_state_work))
    return FJ_ERR_WORKSPACE;
  memset(ctrl, 0, sizeof *ctrl);
  memcpy(&ctrl->par, params, sizeof ctrl->par);
  make_guard(&ctrl->guard, params->p, params->r, params->limits);
  return FJ_OK;
}

fj_status_t fj_msac_step(fj_msac_t *ctrl, double dt, const fj_measurement_t *m,
                         double tau_out[FJ_N_LINKS]) {
  const double *arg[FJ_MAX_ARG];
  double *res[FJ_MAX_RES];
  casadi_int iw[FJ_MAX_IW];
  double w[FJ_MAX_W];
  double xm[4], xm_next[4], target[4], tau[FJ_N_LINKS], ke[4], kdot[4], k_next[4], bound;
  const fj_msac_params_t *par;
  int i;
  fj_status_t status;
  if (ctrl == NULL) return FJ_ERR_NULL;
  status = step_inputs(ctrl, &ctrl->guard, ctrl->par.limits, ctrl->started, dt, m, tau_out);
  if (status != FJ_OK) return status;
  par = &ctrl->par;
  current_reference(xm, ctrl->started, ctrl->xm, m->um, par->reference_on_command);
  fj_tracked_signal(par->tracks, xm, m->um, target);
  arg[0] = m->x;
  arg[1] = target;
  arg[2] = ctrl->k_integral;
  arg[3] = par->g;
  arg[4] = par->p;
  res[0] = tau;
  res[1] = ke;
  res[2] = kdot;
  if (fj_msac_law(arg, res, iw, w, 0) != 0) return FJ_ERR_NONFINITE_OUTPUT;
  if (reference_step(par->reference_form, xm, m->um, par->r, dt, xm_next) != 0)
    return FJ_ERR_NONFINITE_OUTPUT;
  if (!all_finite(tau, FJ_N_LINKS) || !all_finite(xm_next, 4)) return FJ_ERR_NONFINITE_OUTPUT;
  for (i = 0; i < 4; ++i)
    if (!isfinite(ke[i]) || fabs(ke[i]) > par->limits[FJ_LIMIT_MAX_GAIN])
      return FJ_ERR_GAIN_BOUND;
  if (!torque_ok(tau, par->limits)) return FJ_ERR_TORQUE_BOUND;
  for (i = 0; i < 4; ++i) {
    bound = par->g[i < 2 ? FJ_MSAC_G_KIP_MAX : FJ_MSAC_G_KID_MAX];
    k_next[i] = ctrl->k_integral[i] + dt * kdot[i];        /* eq. (43), explicit Euler */
    if (kdot[i] > 0.0 && k_next[i] > bound) k_next[i] = bound;   /* the projection */
    if (!isfinite(k_next[i])) return FJ_ERR_GAIN_BOUND;
  }
  memcpy(ctrl->k_integral, k_next, sizeof k_next);
  memcpy(ctrl->xm, xm_next, sizeof xm_next);
  memcpy(ctrl->ke, ke, sizeof ke);
  ctrl->started = 1;
  memcpy(tau_out, tau, sizeof tau);
  return FJ_OK;
}

fj_status_t fj_nonadaptive_init(fj_nonadaptive_t *ctrl, const fj_nonadaptive_params_t *params) {
  if (ctrl == NULL || params == NULL) return FJ_ERR_NULL;
  if (!common_ok(params->p, params->r, params->limits, params->tracks, params->reference_form,
                 params->reference_on_command) ||
      !table_ok(params->g, FJ_N_G_NONADAPTIVE, FJ_NONADAPTIVE_G_LOW, FJ_NONADAPTIVE_G_HIGH,
                FJ_NONADAPTIVE_G_FLAGS))
    return FJ_ERR_BAD_PARAMS;
  if (!fits(fj_nonadaptive_torque_work) || !fits(reference_work(params->reference_form)) ||
      !fits(fj_reference_initial_state_work))
    return FJ_ERR_WORKSPACE;
  memset(ctrl, 0, sizeof *ctrl);
  memcpy(&ctrl->par, params, sizeof ctrl->par);
  make_guard(&ctrl->guard, params->p, params->r, params->limits);
  return FJ_OK;
}

fj_status_t fj_nonadaptive_step(fj_nonadaptive_t *ctrl, double dt, const fj_measurement_t *m,
                                double tau_out[FJ_N_LINKS]) {
  const double *arg[FJ_MAX_ARG];
  double *res[FJ_MAX_RES];
  casadi_int iw[FJ_MAX_IW];
  double w[FJ_MAX_W];
  double xm[4], xm_next[4], target[4], tau[FJ_N_LINKS], ke[4];
  const fj_nonadaptive_params_t *par;
  fj_status_t status;
  if (ctrl == NULL) return FJ_ERR_NULL;
  status = step_inputs(ctrl, &ctrl->guard, ctrl->par.limits, ctrl->started, dt, m, tau_out);
  if (status != FJ_OK) return status;
  par = &ctrl->par;
  current_reference(xm, ctrl->started, ctrl->xm, m->um, par->reference_on_command);
  fj_tracked_signal(par->tracks, xm, m->um, target);
  arg[0] = m->x;
  arg[1] = target;
  arg[2] = par->g;
  arg[3] = par->p;
  res[0] = tau;
  res[1] = ke;
  if (fj_nonadaptive_torque(arg, res, iw, w, 0) != 0) return FJ_ERR_NONFINITE_OUTPUT;
  if (reference_step(par->reference_form, xm, m->um, par->r, dt, xm_next) != 0)
    return FJ_ERR_NONFINITE_OUTPUT;
  if (!all_finite(tau, FJ_N_LINKS) || !all_finite(xm_next, 4)) return FJ_ERR_NONFINITE_OUTPUT;
  if (!torque_ok(tau, par->limits)) return FJ_ERR_TORQUE_BOUND;
  memcpy(ctrl->xm, xm_next, sizeof xm_next);
  ctrl->started = 1;
  memcpy(tau_out, tau, sizeof tau);
  return FJ_OK;
}
