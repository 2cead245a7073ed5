/* fjmodel embedded controller API (see fj_controller.h). Hand-written; calls the
 * generated kernels fj_msac_law, fj_nonadaptive_torque, fj_reference_initial_state and
 * fj_reference_<form>_rk4_step, and validates with the range tables of fj_config.h. */
#include "fj_controller.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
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
#define FJ_RK4_STABLE FJ_R(2.5)

/* Work memory reserved for one kernel call (the generated SX kernels need their ports
 * and no work vectors); init checks each kernel's need against it. */
#define FJ_MAX_ARG 5
#define FJ_MAX_RES 3
#define FJ_MAX_IW 1
#define FJ_MAX_W 1
#define FJ_TWO_PI FJ_R(6.283185307179586)
#define FJ_PI FJ_R(3.141592653589793)

typedef int (*fj_work_fn)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);

static int fits(fj_work_fn work) {
  casadi_int n_arg, n_res, n_iw, n_w;
  if (work(&n_arg, &n_res, &n_iw, &n_w) != 0) return 0;
  return n_arg <= FJ_MAX_ARG && n_res <= FJ_MAX_RES && n_iw <= FJ_MAX_IW && n_w <= FJ_MAX_W;
}

static int all_finite(const fj_real *v, size_t n) {
  size_t i;
  for (i = 0; i < n; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* v within [low, high] with the FJ_RANGE_* flags of its table entry. */
static int in_range(fj_real v, fj_real low, fj_real high, int flags) {
  if ((flags & FJ_RANGE_INF_OK) && isinf(high) && v == high) return 1;
  if (!isfinite(v)) return 0;
  if ((flags & FJ_RANGE_LOW_OPEN) ? !(v > low) : !(v >= low)) return 0;
  if ((flags & FJ_RANGE_HIGH_OPEN) ? !(v < high) : !(v <= high)) return 0;
  return 1;
}

static int table_ok(const fj_real *v, size_t n, const fj_real *low, const fj_real *high,
                    const int *flags) {
  size_t i;
  for (i = 0; i < n; ++i)
    if (!in_range(v[i], low[i], high[i], flags[i])) return 0;
  return 1;
}

/* Entries whose effect the exported model leaves out must hold their neutral value. */
static int neutral_ok(const fj_real *v, size_t n, const int *only, const fj_real *neutral) {
  size_t i;
  for (i = 0; i < n; ++i)
    if (only[i] && v[i] != neutral[i]) return 0;
  return 1;
}

int fj_params_valid(const fj_real p[FJ_N_P]) {
  int link, k;
  if (p == NULL) return 0;
  for (link = 0; link < FJ_N_LINKS; ++link) {
    const fj_real *block = p + link * FJ_P_STRIDE;
    if (!table_ok(block, FJ_P_STRIDE, FJ_P_FIELD_LOW, FJ_P_FIELD_HIGH, FJ_P_FIELD_FLAGS) ||
        !neutral_ok(block, FJ_P_STRIDE, FJ_P_FIELD_NEUTRAL_ONLY, FJ_P_FIELD_NEUTRAL))
      return 0;
    for (k = 0; k < FJ_N_P_RELATIONS; ++k) {
      fj_real a = block[FJ_P_REL_LHS[k]], b = block[FJ_P_REL_RHS[k]];
      if (FJ_P_REL_STRICT[k] ? !(a < b) : !(a <= b)) return 0;
    }
  }
  return table_ok(p + FJ_P_GLOBALS, FJ_N_P_GLOBALS, FJ_P_GLOBAL_LOW, FJ_P_GLOBAL_HIGH,
                  FJ_P_GLOBAL_FLAGS) &&
         neutral_ok(p + FJ_P_GLOBALS, FJ_N_P_GLOBALS, FJ_P_GLOBAL_NEUTRAL_ONLY,
                    FJ_P_GLOBAL_NEUTRAL);
}

int fj_tracked_signal(int tracks, const fj_real xm[4], const fj_real um[4], fj_real out[4]) {
  switch (tracks) {
    case FJ_TRACKS_COMMAND: memcpy(out, um, 4 * sizeof(fj_real)); return 0;
    case FJ_TRACKS_REFERENCE: memcpy(out, xm, 4 * sizeof(fj_real)); return 0;
    case FJ_TRACKS_REFERENCE_POSITION:
      out[0] = xm[0];
      out[1] = xm[1];
      out[2] = um[2];
      out[3] = um[3];
      return 0;
    default: return -1;
  }
}

/* A checksum of a parameter struct, cheap enough for every step: eight independent
 * rotate-xor lanes over its 32-bit words (the compiler vectorizes them; ~28 ns for the
 * MSAC parameters on x86-64, where the byte-serial version cost ~0.9 us, 15x the law),
 * then the tail bytes and the lanes folded together. Every step is a bijection of its
 * lane, so any single changed word or byte changes the sum. */
static unsigned long checksum(const void *data, size_t n) {
  const unsigned char *b = (const unsigned char *)data;
  uint32_t lane[8] = {0x9E3779B9u, 0x85EBCA6Bu, 0xC2B2AE35u, 0x27D4EB2Fu,
                      0x165667B1u, 0xD3A2646Cu, 0xFD7046C5u, 0xB55A4F09u};
  uint32_t h = (uint32_t)n, w;
  size_t i, k;
  for (i = 0; i + sizeof lane <= n; i += sizeof lane) {
    for (k = 0; k < 8; ++k) {
      memcpy(&w, b + i + 4 * k, sizeof w);
      lane[k] = ((lane[k] << 5) | (lane[k] >> 27)) ^ w;
    }
  }
  for (; i < n; ++i) h = ((h << 5) | (h >> 27)) ^ b[i];
  for (k = 0; k < 8; ++k) h = ((h << 5) | (h >> 27)) ^ lane[k];
  return (unsigned long)h;
}

/* The guard of an accepted controller: the workspace annulus of the arm, and the largest
 * step that the limits and RK4 stability of the reference model allow. */
static void make_guard(fj_guard_t *g, const fj_real p[FJ_N_P], const fj_real r[2],
                       const fj_real limits[FJ_N_LIMITS], unsigned long params_sum) {
  fj_real reach = FJ_R(0.0), longest = FJ_R(0.0), wn = r[0], xi = r[1], fastest;
  int link;
  for (link = 0; link < FJ_N_LINKS; ++link) {
    fj_real l = p[link * FJ_P_STRIDE + FJ_P_L];
    reach += l;
    if (l > longest) longest = l;
  }
  fastest = xi > FJ_R(1.0) ? wn * (xi + FJ_SQRT(xi * xi - FJ_R(1.0))) : wn;
  g->magic = FJ_MAGIC;
  g->params_sum = params_sum;
  g->reach = reach;
  g->inner = FJ_R(2.0) * longest - reach > FJ_R(0.0) ? FJ_R(2.0) * longest - reach : FJ_R(0.0);
  g->max_dt = limits[FJ_LIMIT_MAX_DT] < FJ_RK4_STABLE / fastest ? limits[FJ_LIMIT_MAX_DT]
                                                                : FJ_RK4_STABLE / fastest;
}

/* The state the laws see: the link angles wrapped to [-pi, pi). The laws depend on them
 * only through sin and cos (J(q), y_p, gravity), so this is exact, and it keeps the sines'
 * arguments below n pi: the large-argument range reduction of the math library (the
 * deepest stack of a step on an MCU) is never entered. */
static void law_state(const fj_real x[FJ_N_X], fj_real out[FJ_N_X]) {
  int i;
  memcpy(out, x, FJ_N_X * sizeof(fj_real));
  for (i = 0; i < FJ_N_LINKS; ++i)
    if (out[i] < -FJ_PI || out[i] >= FJ_PI)
      out[i] -= FJ_TWO_PI * FJ_FLOOR((out[i] + FJ_PI) / FJ_TWO_PI);
}

/* The plausibility of one sample: FJ_OK or the status that refuses it. */
static fj_status_t plausible(const fj_guard_t *g, const fj_real limits[FJ_N_LIMITS], fj_real dt,
                             const fj_measurement_t *m) {
  const fj_real *x = m->x, *um = m->um;
  fj_real r, speed;
  int i;
  if (!(dt > FJ_R(0.0)) || !(dt <= g->max_dt)) return FJ_ERR_BAD_DT;
  if (!all_finite(x, FJ_N_X) || !all_finite(um, 4)) return FJ_ERR_NONFINITE_INPUT;
  for (i = 0; i < FJ_N_LINKS; ++i) {
    if (FJ_FABS(x[i]) > limits[FJ_LIMIT_MAX_ANGLE] ||
        FJ_FABS(x[2 * FJ_N_LINKS + i]) > limits[FJ_LIMIT_MAX_ANGLE] ||
        FJ_FABS(x[FJ_N_LINKS + i]) > limits[FJ_LIMIT_MAX_RATE] ||
        FJ_FABS(x[3 * FJ_N_LINKS + i]) > limits[FJ_LIMIT_MAX_RATE] ||
        FJ_FABS(x[2 * FJ_N_LINKS + i] - x[i]) > limits[FJ_LIMIT_MAX_TORSION])
      return FJ_ERR_IMPLAUSIBLE_STATE;
  }
  r = FJ_SQRT(um[0] * um[0] + um[1] * um[1]);
  speed = FJ_SQRT(um[2] * um[2] + um[3] * um[3]);
  if (r > g->reach - limits[FJ_LIMIT_COMMAND_MARGIN] ||
      r < g->inner + limits[FJ_LIMIT_COMMAND_MARGIN] ||
      speed > limits[FJ_LIMIT_MAX_COMMAND_SPEED])
    return FJ_ERR_IMPLAUSIBLE_COMMAND;
  return FJ_OK;
}

static int torque_ok(const fj_real tau[FJ_N_LINKS], const fj_real limits[FJ_N_LIMITS]) {
  int i;
  for (i = 0; i < FJ_N_LINKS; ++i)
    if (!isfinite(tau[i]) || FJ_FABS(tau[i]) > limits[FJ_LIMIT_MAX_TORQUE]) return 0;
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
static int reference_step(int form, const fj_real xm[4], const fj_real um[4], const fj_real r[2],
                          fj_real dt, fj_real xm_next[4]) {
  const fj_real *arg[FJ_MAX_ARG];
  fj_real *res[FJ_MAX_RES];
  casadi_int iw[FJ_MAX_IW];
  fj_real w[FJ_MAX_W];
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
static void current_reference(fj_real xm[4], int started, const fj_real state[4],
                              const fj_real um[4], int on_command) {
  const fj_real *arg[FJ_MAX_ARG];
  fj_real *res[FJ_MAX_RES];
  casadi_int iw[FJ_MAX_IW];
  fj_real w[FJ_MAX_W], on = (fj_real)on_command;
  if (started) {
    memcpy(xm, state, 4 * sizeof(fj_real));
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
    case FJ_ERR_PARAMS_CHANGED: return "parameters changed after init";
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
static fj_status_t step_inputs(const void *par, size_t par_size, const fj_guard_t *g,
                               int started, const fj_measurement_t *m, const fj_real *tau_out) {
  if (m == NULL || tau_out == NULL) return FJ_ERR_NULL;
  if (g->magic != FJ_MAGIC || par == NULL || (started != 0 && started != 1))
    return FJ_ERR_NOT_INITIALIZED;
  if (checksum(par, par_size) != g->params_sum) return FJ_ERR_PARAMS_CHANGED;
  return FJ_OK;
}

static int common_ok(const fj_real *p, const fj_real *r, const fj_real *limits, int tracks,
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
  ctrl->par = params;
  make_guard(&ctrl->guard, params->p, params->r, params->limits,
             checksum(params, sizeof *params));
  return FJ_OK;
}

fj_status_t fj_msac_step(fj_msac_t *ctrl, fj_real dt, const fj_measurement_t *m,
                         fj_real tau_out[FJ_N_LINKS]) {
  const fj_real *arg[FJ_MAX_ARG];
  fj_real *res[FJ_MAX_RES];
  casadi_int iw[FJ_MAX_IW];
  fj_real w[FJ_MAX_W];
  fj_real x[FJ_N_X], xm[4], xm_next[4], target[4], tau[FJ_N_LINKS], ke[4], kdot[4], k_next[4];
  fj_real bound;
  const fj_msac_params_t *par;
  int i;
  fj_status_t status;
  if (ctrl == NULL) return FJ_ERR_NULL;
  status = step_inputs(ctrl->par, sizeof *ctrl->par, &ctrl->guard, ctrl->started, m, tau_out);
  if (status != FJ_OK) return status;
  par = ctrl->par;
  status = plausible(&ctrl->guard, par->limits, dt, m);
  if (status != FJ_OK) return status;
  current_reference(xm, ctrl->started, ctrl->xm, m->um, par->reference_on_command);
  fj_tracked_signal(par->tracks, xm, m->um, target);
  law_state(m->x, x);
  arg[0] = x;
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
    if (!isfinite(ke[i]) || FJ_FABS(ke[i]) > par->limits[FJ_LIMIT_MAX_GAIN])
      return FJ_ERR_GAIN_BOUND;
  if (!torque_ok(tau, par->limits)) return FJ_ERR_TORQUE_BOUND;
  for (i = 0; i < 4; ++i) {
    bound = par->g[i < 2 ? FJ_MSAC_G_KIP_MAX : FJ_MSAC_G_KID_MAX];
    k_next[i] = ctrl->k_integral[i] + dt * kdot[i];        /* eq. (43), explicit Euler */
    if (kdot[i] > FJ_R(0.0) && k_next[i] > bound) k_next[i] = bound;   /* the projection */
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
  ctrl->par = params;
  make_guard(&ctrl->guard, params->p, params->r, params->limits,
             checksum(params, sizeof *params));
  return FJ_OK;
}

fj_status_t fj_nonadaptive_step(fj_nonadaptive_t *ctrl, fj_real dt, const fj_measurement_t *m,
                                fj_real tau_out[FJ_N_LINKS]) {
  const fj_real *arg[FJ_MAX_ARG];
  fj_real *res[FJ_MAX_RES];
  casadi_int iw[FJ_MAX_IW];
  fj_real w[FJ_MAX_W];
  fj_real x[FJ_N_X], xm[4], xm_next[4], target[4], tau[FJ_N_LINKS], ke[4];
  const fj_nonadaptive_params_t *par;
  fj_status_t status;
  if (ctrl == NULL) return FJ_ERR_NULL;
  status = step_inputs(ctrl->par, sizeof *ctrl->par, &ctrl->guard, ctrl->started, m, tau_out);
  if (status != FJ_OK) return status;
  par = ctrl->par;
  status = plausible(&ctrl->guard, par->limits, dt, m);
  if (status != FJ_OK) return status;
  current_reference(xm, ctrl->started, ctrl->xm, m->um, par->reference_on_command);
  fj_tracked_signal(par->tracks, xm, m->um, target);
  law_state(m->x, x);
  arg[0] = x;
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
