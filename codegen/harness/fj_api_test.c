/* fj_api_test: the embedded API's contract and its bad inputs, checked in C.
 *
 *   fj_api_test TAU1 ... TAUn (for each law of FJ_CONTROLLERS, in its order)
 *
 * Every controller of the table (every exported law) is checked generically; the paper's
 * two laws (MSAC's adaptation, projection and bounds) in depth when the export has them.
 * For the configuration the C was generated for (FJ_N_LINKS links, fj_config.h): the
 * paper's, or an arm of fjm codegen --params.
 * Every bad input returns its own status and leaves the controller and tau_out as they
 * were; a good step returns FJ_OK with a finite torque, equal to the expected first-step
 * torques given on the command line (computed by Python from its own law, at the same
 * state); after a refused sample the next plausible one is served normally. Prints one
 * line per failed check and "N passed, M failed". */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fj_controllers.h"
#include "fj_harness.h"

static int passed, failed;
#define N FJ_N_LINKS
/* how close the first torques must come to Python's (double), and the largest finite
 * value of fj_real */
#if FJ_PRECISION_SINGLE
#define TORQUE_TOL 2e-5
#define REAL_MAX FLT_MAX
#else
#define TORQUE_TOL 1e-9
#define REAL_MAX DBL_MAX
#endif
/* first-step torques: j1..jn of each law of FJ_CONTROLLERS, in its order */
static double expected[FJ_N_CONTROLLERS * N];

static void check(int ok, const char *what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    printf("FAILED: %s\n", what);
  }
}

/* At rest on the first corner, commanded along the first side (the square's start). */
static fj_measurement_t sample(void) {
  fj_measurement_t m;
  memcpy(m.x, FJ_X0_PLANT, sizeof m.x);
  memcpy(m.um, FJ_SQUARE_SEGMENTS[0], sizeof m.um);
  return m;
}

static int close_to(const fj_real tau[N], const double want[N]) {
  int j;
  for (j = 0; j < N; ++j)
    if (!(fabs(tau[j] - want[j]) <= TORQUE_TOL * (1 + fabs(want[j])))) return 0;
  return 1;
}

static void fill(fj_real tau[N], double v) {
  int j;
  for (j = 0; j < N; ++j) tau[j] = (fj_real)v;
}

static int all_equal(const fj_real tau[N], double v) {
  int j;
  for (j = 0; j < N; ++j)
    if (tau[j] != v) return 0;
  return 1;
}

/* the reach of the configuration's arm [m] */
static double reach(void) {
  double r = 0.0;
  int j;
  for (j = 0; j < N; ++j) r += FJ_DEFAULT_P[j * FJ_P_STRIDE + FJ_P_L];
  return r;
}

/* The expected first torques of a law. */
static const double *expected_of(const char *law) {
  int k;
  for (k = 0; k < FJ_N_CONTROLLERS; ++k)
    if (strcmp(FJ_CONTROLLERS[k].name, law) == 0) return expected + k * N;
  return NULL;
}

/* Every controller of the table: its defaults accepted, its first torque Python's, bad
 * samples refused with nothing touched, bad settings and state refused at init, a change
 * after init and a zero-filled controller refused. */
static void every_controller(void) {
  int k;
  for (k = 0; k < FJ_N_CONTROLLERS; ++k) {
    const fj_controller_api_t *api = &FJ_CONTROLLERS[k];
    static fj_any_controller_t c, before, zeroed;
    fj_any_params_t par;
    fj_measurement_t m = sample(), bad;
    fj_real tau[N];
    char label[160];
    int checks = passed + failed;
#define LABEL(what) (snprintf(label, sizeof label, "%s: %s", api->name, what), label)
    fill(tau, -7.0);
    api->default_params(&par);
    check(api->init(&c, &par) == FJ_OK, LABEL("init with the defaults"));
    check(api->step(&c, 1e-3, &m, tau) == FJ_OK, LABEL("first step"));
    check(close_to(tau, expected + k * N), LABEL("first torque equals Python's"));
    check(api->monitor(&c) != NULL && isfinite(api->monitor(&c)[0]),
          LABEL("its monitor reported"));
    before = c;
    fill(tau, -7.0);
    bad = m; bad.x[1] = nan("");
    check(api->step(&c, 1e-3, &bad, tau) == FJ_ERR_NONFINITE_INPUT, LABEL("NaN refused"));
    check(api->step(&c, -1e-3, &m, tau) == FJ_ERR_BAD_DT, LABEL("negative dt refused"));
    bad = m; bad.um[0] = 1e10;
    check(api->step(&c, 1e-3, &bad, tau) == FJ_ERR_IMPLAUSIBLE_COMMAND,
          LABEL("implausible command refused"));
    check(memcmp(&c, &before, api->controller_size) == 0 && all_equal(tau, -7.0),
          LABEL("untouched after refusals"));
    check(api->step(&c, 1e-3, &m, tau) == FJ_OK, LABEL("the next nominal sample served"));
    api->g(&par)[0] = nan("");
    check(api->init(&c, &par) == FJ_ERR_BAD_PARAMS, LABEL("a NaN setting refused"));
    api->default_params(&par);
    api->p(&par)[FJ_P_M] = -1.0;
    check(api->init(&c, &par) == FJ_ERR_BAD_PARAMS, LABEL("a negative mass refused"));
    if (api->n_z > 0) {
      api->default_params(&par);
      api->z0(&par)[0] = HUGE_VAL;
      check(api->init(&c, &par) == FJ_ERR_BAD_PARAMS, LABEL("an infinite z(0) refused"));
    }
    api->default_params(&par);
    check(api->init(&c, &par) == FJ_OK, LABEL("init before a change"));
    api->g(&par)[0] *= 0.5;
    check(api->step(&c, 1e-3, &m, tau) == FJ_ERR_PARAMS_CHANGED,
          LABEL("settings changed after init refused"));
    check(api->step(&zeroed, 1e-3, &m, tau) == FJ_ERR_NOT_INITIALIZED,
          LABEL("a zero-filled controller refused"));
    check(api->init(NULL, &par) == FJ_ERR_NULL && api->step(&c, 1e-3, NULL, tau) == FJ_ERR_NULL,
          LABEL("NULL refused"));
    printf("controller %s: %d checks\n", api->name, passed + failed - checks);
#undef LABEL
  }
  check(fj_controller_named("no such law") == NULL, "an unknown law name has no controller");
}

#if defined(FJ_HAS_CONTROLLER_MSAC) && defined(FJ_HAS_CONTROLLER_NONADAPTIVE)
/* A bad sample: the given status, the controller byte-identical, tau_out untouched, and
 * the next plausible sample served normally. */
static void refused(fj_msac_t *c, fj_real dt, const fj_measurement_t *bad, fj_status_t want,
                    const char *what) {
  fj_msac_t before = *c;
  fj_measurement_t good = sample();
  fj_real tau[N];
  char label[160];
  int ok;
  fill(tau, -7.0);
  ok = fj_msac_step(c, dt, bad, tau) == want;
  ok = ok && memcmp(c, &before, sizeof *c) == 0 && all_equal(tau, -7.0);
  snprintf(label, sizeof label, "%s: refused with %s, nothing touched", what,
           fj_status_name(want));
  check(ok, label);
  snprintf(label, sizeof label, "%s: the next nominal sample is served", what);
  check(fj_msac_step(c, 1e-3, &good, tau) == FJ_OK && isfinite(tau[0]), label);
}

static void msac_steps(void) {
  fj_msac_params_t par;
  fj_msac_t c;
  fj_measurement_t m = sample(), bad;
  fj_real tau[N];
  fill(tau, -7.0);
  fj_msac_default_params(&par);
  check(fj_msac_init(&c, &par) == FJ_OK, "msac init with the defaults");
  check(fj_msac_step(&c, 1e-3, &m, tau) == FJ_OK, "msac first step");
  check(close_to(tau, expected_of("msac")), "msac first torque equals Python's");
  bad = m; bad.x[N + 1] = nan("");
  refused(&c, 1e-3, &bad, FJ_ERR_NONFINITE_INPUT, "NaN link rate");
  bad = m; bad.um[2] = HUGE_VAL;
  refused(&c, 1e-3, &bad, FJ_ERR_NONFINITE_INPUT, "Inf command velocity");
  bad = m; bad.x[0] = REAL_MAX;
  refused(&c, 1e-3, &bad, FJ_ERR_IMPLAUSIBLE_STATE, "|q| = the largest finite real");
  bad = m; bad.x[N] = 1e30;
  refused(&c, 1e-3, &bad, FJ_ERR_IMPLAUSIBLE_STATE, "dq = 1e30");
  bad = m; bad.x[4 * N - 1] = -60.0;
  refused(&c, 1e-3, &bad, FJ_ERR_IMPLAUSIBLE_STATE, "motor rate -60 rad/s");
  bad = m; bad.x[2 * N] += 2.0;
  refused(&c, 1e-3, &bad, FJ_ERR_IMPLAUSIBLE_STATE, "torsion 2 rad");
  bad = m; bad.x[2 * N + 1] = -1e9;
  refused(&c, 1e-3, &bad, FJ_ERR_IMPLAUSIBLE_STATE, "motor angle -1e9 rad");
  bad = m; bad.um[0] = 1e10;
  refused(&c, 1e-3, &bad, FJ_ERR_IMPLAUSIBLE_COMMAND, "x_d = 1e10 m");
  bad = m; bad.um[0] = reach() - 0.01; bad.um[1] = 0.0;
  refused(&c, 1e-3, &bad, FJ_ERR_IMPLAUSIBLE_COMMAND, "command at the reach limit");
  bad = m; bad.um[0] = 0.01; bad.um[1] = 0.0;
  refused(&c, 1e-3, &bad, FJ_ERR_IMPLAUSIBLE_COMMAND, "command at the base");
  bad = m; bad.um[3] = 1e3;
  refused(&c, 1e-3, &bad, FJ_ERR_IMPLAUSIBLE_COMMAND, "command speed 1 km/s");
  refused(&c, 0.0, &m, FJ_ERR_BAD_DT, "dt = 0");
  refused(&c, -1e-3, &m, FJ_ERR_BAD_DT, "dt < 0");
  refused(&c, nan(""), &m, FJ_ERR_BAD_DT, "dt NaN");
  refused(&c, HUGE_VAL, &m, FJ_ERR_BAD_DT, "dt Inf");
  refused(&c, 10.0, &m, FJ_ERR_BAD_DT, "dt = 10 s");
  refused(&c, 0.06, &m, FJ_ERR_BAD_DT, "dt above limits[FJ_LIMIT_MAX_DT]");
  check(fj_msac_step(NULL, 1e-3, &m, tau) == FJ_ERR_NULL, "NULL controller");
  check(fj_msac_step(&c, 1e-3, NULL, tau) == FJ_ERR_NULL, "NULL measurement");
  check(fj_msac_step(&c, 1e-3, &m, NULL) == FJ_ERR_NULL, "NULL torque");
}

/* The controller keeps a pointer to its parameters: changing them after init is refused
 * (their checksum), and re-init accepts them again. */
static void params_changed(void) {
  fj_msac_params_t par;
  fj_msac_t c;
  fj_measurement_t m = sample();
  fj_real tau[N];
  fill(tau, -7.0);
  fj_msac_default_params(&par);
  check(fj_msac_init(&c, &par) == FJ_OK, "init before a change");
  par.g[FJ_MSAC_G_KV] *= 2;
  check(fj_msac_step(&c, 1e-3, &m, tau) == FJ_ERR_PARAMS_CHANGED && all_equal(tau, -7.0),
        "parameters changed after init are refused");
  check(fj_msac_init(&c, &par) == FJ_OK && fj_msac_step(&c, 1e-3, &m, tau) == FJ_OK,
        "re-init accepts the changed parameters");
}

static void msac_bounds(void) {
  fj_msac_params_t par;
  fj_msac_t c;
  fj_measurement_t m = sample();
  fj_real tau[N];
  fill(tau, -7.0);
  fj_msac_default_params(&par);
  par.limits[FJ_LIMIT_MAX_GAIN] = 1e-9;
  check(fj_msac_init(&c, &par) == FJ_OK, "init with a tiny gain bound");
  check(fj_msac_step(&c, 1e-3, &m, tau) == FJ_ERR_GAIN_BOUND, "gain bound enforced");
  check(c.started == 0 && c.z[3] == 0.0 && tau[0] == -7.0, "gain error: untouched");
  fj_msac_default_params(&par);
  par.limits[FJ_LIMIT_MAX_TORQUE] = 1.0;
  check(fj_msac_init(&c, &par) == FJ_OK, "init with a 1 N*m torque limit");
  check(fj_msac_step(&c, 1e-3, &m, tau) == FJ_ERR_TORQUE_BOUND, "torque limit enforced");
  check(c.started == 0 && tau[0] == -7.0, "torque error: untouched");
  fj_msac_default_params(&par);
  par.r[0] = 1000.0;            /* a valid wn, but RK4 at 10 ms cannot integrate it */
  check(fj_msac_init(&c, &par) == FJ_OK, "init with wn = 1000 rad/s");
  check(fj_msac_step(&c, 1e-2, &m, tau) == FJ_ERR_BAD_DT,
        "a step RK4 cannot integrate the reference model at is refused");
  check(fj_msac_step(&c, 1e-3, &m, tau) == FJ_OK, "the same model at 1 ms is served");
}

static void uninitialized(void) {
  static fj_msac_t zeroed;      /* static: zero-filled, never initialized */
  static fj_nonadaptive_t zeroed_na;
  fj_msac_t garbage, accepted;
  fj_msac_params_t par;
  fj_measurement_t m = sample();
  fj_real tau[N];
  fill(tau, -7.0);
  check(fj_msac_step(&zeroed, 1e-3, &m, tau) == FJ_ERR_NOT_INITIALIZED,
        "a zero-filled MSAC controller is refused");
  check(fj_nonadaptive_step(&zeroed_na, 1e-3, &m, tau) == FJ_ERR_NOT_INITIALIZED,
        "a zero-filled nonadaptive controller is refused");
  memset(&garbage, 0xAB, sizeof garbage);
  check(fj_msac_step(&garbage, 1e-3, &m, tau) == FJ_ERR_NOT_INITIALIZED,
        "a garbage-filled controller is refused");
  fj_msac_default_params(&par);
  fj_msac_init(&accepted, &par);
  accepted.started = 7;
  check(fj_msac_step(&accepted, 1e-3, &m, tau) == FJ_ERR_NOT_INITIALIZED,
        "a corrupted controller is refused");
  fj_msac_default_params(&par);
  par.p[0] = -1.0;
  check(fj_msac_init(&accepted, &par) == FJ_ERR_BAD_PARAMS &&
            fj_msac_step(&accepted, 1e-3, &m, tau) == FJ_ERR_NOT_INITIALIZED,
        "a controller whose init was refused stays refused");
  check(tau[0] == -7.0, "refused controllers leave tau_out untouched");
}

/* init refuses, naming no torque: each parameter out of the range Python allows. */
static void bad_params(void) {
  fj_msac_params_t par;
  fj_msac_t c;
  int i;
  const fj_real *p0 = FJ_DEFAULT_P;
  struct { int index; double value; const char *what; } p_cases[] = {
      {FJ_P_L, 0.0, "zero link length"}, {FJ_P_L, -4.5, "negative link length"},
      {FJ_P_L, 1e30, "absurd link length"}, {FJ_P_M, -1.5, "negative mass"},
      {FJ_P_M, 0.0, "zero mass"}, {FJ_P_LC, 0.0, "centre of mass beyond its link"},
      {FJ_P_LC, -0.1, "negative centre of mass"}, {FJ_P_I, 0.0, "zero link inertia"},
      {FJ_P_JM, 0.0, "zero rotor inertia"}, {FJ_P_K, 0.0, "zero stiffness"},
      {FJ_P_K, -500.0, "negative stiffness"}, {FJ_P_A1, -1.0, "negative a1"},
      {FJ_P_A2, 0.0, "zero a2"}, {FJ_P_KSW, 0.0, "k_sw = a2"},
      {FJ_P_KSW, -1.0, "negative k_sw"}, {FJ_P_ASW, 0.0, "zero a_sw"},
      {FJ_P_G1, -0.5, "negative friction g1"}, {FJ_P_G3, 0.0, "g3 above g2"},
      {FJ_P_G6, HUGE_VAL, "infinite friction g6"},
      {FJ_P_STRIDE + FJ_P_M, -1.0, "negative mass of link 2"},
      {FJ_P_GRAVITY, -1.0, "negative gravity"},
      {FJ_P_N, 0.0, "zero gear ratio"}, {FJ_P_D, -1.0, "negative joint damping"},
      {FJ_P_TAUMAX, 0.0, "zero torque limit"},
      {FJ_P_STRIDE + FJ_P_K, 0.0, "zero stiffness of joint 2"}};
  /* an effect the exported model leaves out must hold its neutral value */
  struct { int index; int neutral_only; double value; const char *what; } left_out[] = {
      {FJ_P_GRAVITY, 0, 9.81, "gravity the model leaves out"},
      {FJ_P_N, 0, 50.0, "a gear ratio the model leaves out"},
      {FJ_P_D, 0, 1.0, "joint damping the model leaves out"},
      {FJ_P_GM6, 0, 1.0, "motor friction the model leaves out"}};
  struct { int index; double value; const char *what; } g_cases[] = {
      {FJ_MSAC_G_GAMMA_PP, -150.0, "negative gamma_pp"},
      {FJ_MSAC_G_GAMMA_DI, 0.0, "NaN gamma_di"}, {FJ_MSAC_G_SIGMA_P, 1.0, "sigma_p = 1"},
      {FJ_MSAC_G_SIGMA_D, -0.01, "negative sigma_d"}, {FJ_MSAC_G_KV, -35.0, "negative Kv"},
      {FJ_MSAC_G_KP_INTEGRAL_MAX, 0.0, "zero KIp bound"},
      {FJ_MSAC_G_KD_INTEGRAL_MAX, -1.0, "negative KId bound"},
      {FJ_MSAC_G_KN, -1.0, "negative null-space damping"},
      {FJ_MSAC_G_GRAVITY_COMPENSATION, 1.5, "gravity compensation above 1"}};
  /* values that depend on the configuration's arm (C99: set after the initializers) */
  p_cases[5].value = p0[FJ_P_L] + 0.1;         /* beyond its link */
  p_cases[13].value = p0[FJ_P_A2];             /* k_sw = a2 */
  p_cases[17].value = p0[FJ_P_G2] + 1.0;       /* g3 above g2 */
  g_cases[1].value = nan("");
  left_out[0].neutral_only = FJ_P_GLOBAL_NEUTRAL_ONLY[0];
  left_out[1].neutral_only = FJ_P_FIELD_NEUTRAL_ONLY[FJ_P_N];
  left_out[2].neutral_only = FJ_P_FIELD_NEUTRAL_ONLY[FJ_P_D];
  left_out[3].neutral_only = FJ_P_FIELD_NEUTRAL_ONLY[FJ_P_GM6];
  for (i = 0; i < (int)(sizeof p_cases / sizeof p_cases[0]); ++i) {
    fj_msac_default_params(&par);
    par.p[p_cases[i].index] = p_cases[i].value;
    check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, p_cases[i].what);
  }
  for (i = 0; i < (int)(sizeof left_out / sizeof left_out[0]); ++i) {
    fj_msac_default_params(&par);
    par.p[left_out[i].index] = left_out[i].value;
    check(fj_msac_init(&c, &par) == (left_out[i].neutral_only ? FJ_ERR_BAD_PARAMS : FJ_OK),
          left_out[i].what);
  }
  for (i = 0; i < (int)(sizeof g_cases / sizeof g_cases[0]); ++i) {
    fj_msac_default_params(&par);
    par.g[g_cases[i].index] = g_cases[i].value;
    check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, g_cases[i].what);
  }
  fj_msac_default_params(&par); par.r[0] = 0.0;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "wn = 0");
  fj_msac_default_params(&par); par.r[1] = -1.0;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "negative xi");
  fj_msac_default_params(&par); par.r[0] = 1e5;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "wn above its range");
  fj_msac_default_params(&par); par.tracks = 3;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "unknown tracked signal");
  fj_msac_default_params(&par); par.reference_form = -1;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "unknown reference form");
  fj_msac_default_params(&par); par.reference_on_command = 2;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "reference_on_command = 2");
  fj_msac_default_params(&par); par.limits[FJ_LIMIT_MAX_DT] = 0.0;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "zero dt limit");
  fj_msac_default_params(&par); par.limits[FJ_LIMIT_MAX_TORQUE] = nan("");
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "NaN torque limit");
  fj_msac_default_params(&par); par.limits[FJ_LIMIT_COMMAND_MARGIN] = -1.0;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "negative command margin");
  check(fj_msac_init(NULL, &par) == FJ_ERR_NULL, "NULL init");
  check(fj_msac_init(&c, NULL) == FJ_ERR_NULL, "NULL parameters");
}

static void msac_projection(void) {
  fj_msac_params_t par;
  fj_msac_t c;
  fj_measurement_t m = sample();
  fj_real tau[N];
  int k, ok = 1, reached = 0;
  fj_msac_default_params(&par);
  par.g[FJ_MSAC_G_KP_INTEGRAL_MAX] = 0.5;
  par.g[FJ_MSAC_G_KD_INTEGRAL_MAX] = 0.25;
  /* fast adaptation, so that the bound is reached within the 2 s for any arm's speed
   * (the command's speed is the velocity error at rest: 0.84 m/s on the paper's arm,
   * 0.07 m/s on a 0.7 m lab arm) */
  par.g[FJ_MSAC_G_GAMMA_PI] = 1e4;
  par.g[FJ_MSAC_G_GAMMA_DI] = 1e4;
  check(fj_msac_init(&c, &par) == FJ_OK, "init with integral-gain bounds");
  for (k = 0; k < 2000 && ok; ++k) {
    ok = fj_msac_step(&c, 1e-3, &m, tau) == FJ_OK;
    ok = ok && c.z[0] <= 0.5 && c.z[1] <= 0.5 &&
         c.z[2] <= 0.25 && c.z[3] <= 0.25;
    reached = reached || c.z[3] == 0.25;
  }
  check(ok, "projected integral gains never exceed their bounds");
  par.z0[3] = 0.5;                         /* K_Ie24(0) above its bound of 0.25 */
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "z(0) above its projection bound refused");
  check(reached, "the derivative integral gain reaches its bound and stays there");
}

static void nonadaptive(void) {
  fj_nonadaptive_params_t par;
  fj_nonadaptive_t c, before;
  fj_measurement_t m = sample(), bad;
  fj_real tau[N];
  fill(tau, -7.0);
  fj_nonadaptive_default_params(&par);
  check(fj_nonadaptive_init(&c, &par) == FJ_OK, "nonadaptive init");
  check(fj_nonadaptive_step(&c, 1e-3, &m, tau) == FJ_OK, "nonadaptive step");
  check(close_to(tau, expected_of("nonadaptive")), "nonadaptive first torque equals Python's");
  before = c;
  fill(tau, -7.0);
  bad = m; bad.x[0] = nan("");
  check(fj_nonadaptive_step(&c, 1e-3, &bad, tau) == FJ_ERR_NONFINITE_INPUT, "NaN rejected");
  bad = m; bad.um[1] = -1e10;
  check(fj_nonadaptive_step(&c, 1e-3, &bad, tau) == FJ_ERR_IMPLAUSIBLE_COMMAND,
        "implausible command rejected");
  check(fj_nonadaptive_step(&c, -1.0, &m, tau) == FJ_ERR_BAD_DT, "negative dt rejected");
  check(memcmp(&c, &before, sizeof c) == 0 && tau[0] == -7.0, "untouched after errors");
  par.g[FJ_NONADAPTIVE_G_KD] = -1.0;
  check(fj_nonadaptive_init(&c, &par) == FJ_ERR_BAD_PARAMS, "negative Kd rejected");
  fj_nonadaptive_default_params(&par);
  par.p[FJ_P_M] = -2.0;
  check(fj_nonadaptive_init(&c, &par) == FJ_ERR_BAD_PARAMS, "negative mass rejected");
  check(strcmp(fj_status_name(FJ_ERR_GAIN_BOUND), "adaptive gain out of bound") == 0 &&
            strcmp(fj_status_name(FJ_ERR_NOT_INITIALIZED), "controller not initialized") == 0,
        "status names");
}

#endif

static void parameter_table(void) {
  fj_real p[FJ_N_P];
  memcpy(p, FJ_DEFAULT_P, sizeof p);
  check(fj_params_valid(p), "the configuration's parameters are valid");
  check(!fj_params_valid(NULL), "NULL parameters are refused");
}

int main(int argc, char **argv) {
  int i;
  if (argc != 1 + FJ_N_CONTROLLERS * N) {
    fprintf(stderr, "usage: fj_api_test TAU1 ... TAU%d (the first-step torques Python "
                    "computes: %d per law of FJ_CONTROLLERS)\n", FJ_N_CONTROLLERS * N, N);
    return 2;
  }
  for (i = 0; i < FJ_N_CONTROLLERS * N; ++i) expected[i] = strtod(argv[i + 1], NULL);
  parameter_table();
  every_controller();
#if defined(FJ_HAS_CONTROLLER_MSAC) && defined(FJ_HAS_CONTROLLER_NONADAPTIVE)
  msac_steps();
  msac_bounds();
  params_changed();
  uninitialized();
  bad_params();
  msac_projection();
  nonadaptive();
#endif
  printf("%d passed, %d failed\n", passed, failed);
  return failed != 0;
}
