/* fjmodel embedded controller API: the nonadaptive and the MSAC composite laws
 * (Ulrich, Sasiadek, Barkana, eqs. 38-44), for a fixed-rate loop (e.g. 1 kHz).
 *
 * Static memory only: the caller owns every struct; no heap, no global mutable state,
 * no I/O. Each step: the reference model (eq. 49, in the form the parameters name)
 * advances one RK4 step with the command held; the MSAC integral gains K_Ie advance one
 * explicit-Euler step of eq. (43), projected onto [0, ki_max] when the bounds in g are
 * finite (a gain at its bound does not grow; the paper's defaults have no bound).
 * Torques are meant to be held (zero-order hold) until the next step.
 *
 * Reals are fj_real (fj_config.h): fj_real, or float for an export made with fjm codegen
 * --precision single (an MCU's single-precision FPU; no fj_real operation anywhere).
 * The laws see the link angles wrapped to [-pi, pi) (they depend on them only through
 * sin and cos: exact, and it bounds the math library's range reduction).
 * A controller keeps a pointer to its parameters, not a copy: they may live in flash
 * (static const) and must outlive the controller unchanged; init records a checksum of
 * them and every step verifies it (FJ_ERR_PARAMS_CHANGED), so RAM holds only the state.
 *
 * Packed orders (fjmodel.core.params, the laws, fjmodel.control.settings):
 *   x  = [q1..qn, dq1..dqn, qm1..qmn, dqm1..dqmn]      rad, rad/s (n = FJ_N_LINKS)
 *   um = [x_d, y_d, xdot_d, ydot_d]                       m, m/s (the command)
 *   p  = FJ_DEFAULT_P order (fj_config.h): per link l, m, lc, I, Jm, k, a1, a2, ksw, asw,
 *        g1..g6, N, taumax, d, gm1..gm6; then gravity
 * Parameters are validated at init against the ranges of fj_config.h, generated from the
 * Python validation (the same rules, one table). Every step checks its inputs against the
 * plausibility limits of the parameters (FJ_LIMIT_*, defaults FJ_DEFAULT_LIMITS from
 * fjmodel.control.limits) before it touches anything: a step that returns an error leaves
 * the controller and tau_out untouched, and the next plausible sample is served normally.
 * A controller that init did not accept (zero-filled, garbage) is refused by step. */
#ifndef FJ_CONTROLLER_H
#define FJ_CONTROLLER_H

#include "fj_config.h"

typedef enum {
  FJ_OK = 0,
  FJ_ERR_NULL = 1,             /* a NULL pointer argument */
  FJ_ERR_BAD_PARAMS = 2,       /* parameters non-finite or out of range (init) */
  FJ_ERR_NONFINITE_INPUT = 3,  /* a measurement or command entry is NaN or Inf */
  FJ_ERR_BAD_DT = 4,           /* dt <= 0 or not finite */
  FJ_ERR_GAIN_BOUND = 5,       /* a gain of K_e = K_pe + K_Ie left [-max_gain, max_gain] */
  FJ_ERR_NONFINITE_OUTPUT = 6, /* the torque came out NaN or Inf */
  FJ_ERR_WORKSPACE = 7,        /* a generated kernel needs more work memory than reserved */
  FJ_ERR_IMPLAUSIBLE_STATE = 8,   /* |q|, |dq|, or the torsion beyond its limit */
  FJ_ERR_IMPLAUSIBLE_COMMAND = 9, /* the command outside the workspace or too fast */
  FJ_ERR_TORQUE_BOUND = 10,    /* the torque would exceed limits[FJ_LIMIT_MAX_TORQUE] */
  FJ_ERR_NOT_INITIALIZED = 11, /* the controller was not accepted by its init */
  FJ_ERR_PARAMS_CHANGED = 12   /* its parameters changed after init (checksum) */
} fj_status_t;

typedef struct {
  fj_real x[FJ_N_X];   /* plant state, packed as above */
  fj_real um[4];       /* command u_m at this sample */
} fj_measurement_t;

typedef struct {
  fj_real p[FJ_N_P];          /* arm parameters (for J(q) and the kinematics) */
  fj_real g[FJ_N_G_MSAC];     /* [gamma_pp, gamma_pi, gamma_dp, gamma_di, sigma_p, sigma_d, Kv,
                                KIp_max, KId_max, Kn, Gc] (FJ_MSAC_G_* indices): integral-gain
                                bounds > 0, FJ_HUGE = none; Kn: null-space damping (n > 2);
                                Gc: compensated fraction of gravity (an arm under gravity) */
  fj_real r[2];               /* reference model [wn, xi] */
  fj_real limits[FJ_N_LIMITS];  /* plausibility limits, FJ_LIMIT_* order (max_gain: |K_e|) */
  int tracks;                /* FJ_TRACKS_*: e_y = target - y_p with target u_m, x_m, or
                                [x_m, y_m, xdot_d, ydot_d] (the paper's, FJ_MSAC_TRACKS) */
  int reference_form;        /* FJ_REFERENCE_*: the form of eq. (49) */
  int reference_on_command;  /* x_m(0) = u_m(0) (1), or u_m(0) at rest (0) */
  int reserved;              /* 0 */
} fj_msac_params_t;

/* What init derives once and every step checks against (do not touch). */
typedef struct {
  unsigned long magic;       /* set by init; any other value: not initialized */
  unsigned long params_sum;  /* checksum of the parameters init accepted */
  fj_real reach, inner;      /* the workspace annulus of the arm [m] */
  fj_real max_dt;            /* the smaller of the limit and RK4 stability of eq. (49) */
} fj_guard_t;

typedef struct {
  const fj_msac_params_t *par;  /* the parameters init accepted (caller-owned) */
  fj_real k_integral[4];      /* [K_Ie11, K_Ie22, K_Ie13, K_Ie24], K_Ie(0) = 0 */
  fj_real xm[4];              /* reference-model state */
  fj_real ke[4];              /* last total gains K_e = [Kp11, Kp22, Kd11, Kd22] */
  fj_guard_t guard;
  int started;
  int reserved;
} fj_msac_t;

typedef struct {
  fj_real p[FJ_N_P];
  fj_real g[FJ_N_G_NONADAPTIVE];  /* [Kp, Kd, Kv, Kn, Gc] (FJ_NONADAPTIVE_G_* indices) */
  fj_real r[2];
  fj_real limits[FJ_N_LIMITS];  /* plausibility limits, FJ_LIMIT_* order */
  int tracks;                /* FJ_TRACKS_* */
  int reference_form;        /* FJ_REFERENCE_* */
  int reference_on_command;
  int reserved;
} fj_nonadaptive_params_t;

typedef struct {
  const fj_nonadaptive_params_t *par;
  fj_real xm[4];
  fj_guard_t guard;
  int started;
  int reserved;
} fj_nonadaptive_t;

/* The exported configuration's values (fj_config.h; the paper's for make generate). */
void fj_msac_default_params(fj_msac_params_t *out);
void fj_nonadaptive_default_params(fj_nonadaptive_params_t *out);

fj_status_t fj_msac_init(fj_msac_t *ctrl, const fj_msac_params_t *params);
fj_status_t fj_msac_step(fj_msac_t *ctrl, fj_real dt, const fj_measurement_t *m,
                         fj_real tau_out[FJ_N_LINKS]);

fj_status_t fj_nonadaptive_init(fj_nonadaptive_t *ctrl, const fj_nonadaptive_params_t *params);
fj_status_t fj_nonadaptive_step(fj_nonadaptive_t *ctrl, fj_real dt, const fj_measurement_t *m,
                                fj_real tau_out[FJ_N_LINKS]);

const char *fj_status_name(fj_status_t status);

/* 1 if every entry of p lies in its range of fj_config.h and the relations within each
 * link's block hold (the Python validation, fjmodel.core.params), else 0. */
int fj_params_valid(const fj_real p[FJ_N_P]);

/* The signal a law compares y_p with (FJ_TRACKS_*), from the reference state xm and the
 * command um; returns 0, or -1 for an unknown code (out untouched). */
int fj_tracked_signal(int tracks, const fj_real xm[4], const fj_real um[4], fj_real out[4]);

#endif
