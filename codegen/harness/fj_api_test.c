/* fj_api_test: the embedded API's contract, checked in C.
 *
 *   fj_api_test MSAC_TAU1 MSAC_TAU2 NONADAPTIVE_TAU1 NONADAPTIVE_TAU2
 *
 * Every error path returns its own status and leaves the controller and tau_out as
 * they were; a good step returns FJ_OK with a finite torque, equal to the expected
 * first-step torques given on the command line (computed by Python from its own law, at
 * the same state). Prints "N passed, M failed". */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fj_controller.h"
#include "fj_harness.h"

static int passed, failed;

static void check(int ok, const char *what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    printf("FAILED: %s\n", what);
  }
}

static double expected[4];     /* first-step torques: MSAC j1, j2, nonadaptive j1, j2 */

/* At rest on the first corner, commanded along the first side (the square's start). */
static fj_measurement_t sample(void) {
  fj_measurement_t m;
  memcpy(m.x, FJ_X0_PLANT, sizeof m.x);
  memcpy(m.um, FJ_SQUARE_SEGMENTS[0], sizeof m.um);
  return m;
}

static int close_to(const double tau[2], const double want[2]) {
  return fabs(tau[0] - want[0]) <= 1e-9 * (1 + fabs(want[0])) &&
         fabs(tau[1] - want[1]) <= 1e-9 * (1 + fabs(want[1]));
}

static void msac_errors(void) {
  fj_msac_params_t par;
  fj_msac_t c, before;
  fj_measurement_t m = sample(), bad;
  double tau[2] = {-7.0, -7.0};
  const double not_a_number = nan(""), inf = HUGE_VAL;
  fj_msac_default_params(&par);
  check(fj_msac_init(&c, &par) == FJ_OK, "msac init with the defaults");
  check(fj_msac_step(&c, 1e-3, &m, tau) == FJ_OK, "msac first step");
  check(isfinite(tau[0]) && isfinite(tau[1]) && fabs(tau[0]) > 1.0, "msac torque finite");
  check(close_to(tau, expected), "msac first torque equals Python's");
  before = c;
  tau[0] = tau[1] = -7.0;
  bad = m;
  bad.x[3] = not_a_number;
  check(fj_msac_step(&c, 1e-3, &bad, tau) == FJ_ERR_NONFINITE_INPUT, "NaN state rejected");
  bad = m;
  bad.um[2] = inf;
  check(fj_msac_step(&c, 1e-3, &bad, tau) == FJ_ERR_NONFINITE_INPUT, "Inf command rejected");
  check(fj_msac_step(&c, 0.0, &m, tau) == FJ_ERR_BAD_DT, "dt = 0 rejected");
  check(fj_msac_step(&c, -1e-3, &m, tau) == FJ_ERR_BAD_DT, "dt < 0 rejected");
  check(fj_msac_step(&c, not_a_number, &m, tau) == FJ_ERR_BAD_DT, "dt NaN rejected");
  check(fj_msac_step(&c, inf, &m, tau) == FJ_ERR_BAD_DT, "dt Inf rejected");
  check(fj_msac_step(NULL, 1e-3, &m, tau) == FJ_ERR_NULL, "NULL controller");
  check(fj_msac_step(&c, 1e-3, NULL, tau) == FJ_ERR_NULL, "NULL measurement");
  check(fj_msac_step(&c, 1e-3, &m, NULL) == FJ_ERR_NULL, "NULL torque");
  check(memcmp(&c, &before, sizeof c) == 0, "errors leave the controller untouched");
  check(tau[0] == -7.0 && tau[1] == -7.0, "errors leave tau_out untouched");
  par.max_gain = 1e-9;
  check(fj_msac_init(&c, &par) == FJ_OK, "init with a tiny gain bound");
  check(fj_msac_step(&c, 1e-3, &m, tau) == FJ_ERR_GAIN_BOUND, "gain bound enforced");
  check(c.started == 0 && c.k_integral[3] == 0.0, "gain-bound error leaves the state");
  fj_msac_default_params(&par);
  par.tracks = 3;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "unknown tracked signal rejected");
  fj_msac_default_params(&par);
  par.reference_form = -1;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "unknown reference form rejected");
  fj_msac_default_params(&par);
  par.g[8] = 0.0;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "zero integral-gain bound rejected");
  fj_msac_default_params(&par);
  par.g[4] = 1.0;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "sigma_p = 1 rejected");
  fj_msac_default_params(&par);
  par.g[0] = -150.0;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "negative Gamma rejected");
  fj_msac_default_params(&par);
  par.r[0] = 0.0;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "wn = 0 rejected");
  fj_msac_default_params(&par);
  par.p[5] = not_a_number;
  check(fj_msac_init(&c, &par) == FJ_ERR_BAD_PARAMS, "NaN parameter rejected");
  check(fj_msac_init(NULL, &par) == FJ_ERR_NULL, "NULL init");
}

/* With finite bounds the integral gains stop at them: a constant velocity error drives
 * K_Ie13, K_Ie24 up at gamma_di * e^2 per second until they reach g[8]. */
static void msac_projection(void) {
  fj_msac_params_t par;
  fj_msac_t c;
  fj_measurement_t m = sample();
  double tau[2];
  int k, ok = 1, reached = 0;
  fj_msac_default_params(&par);
  par.g[7] = 0.5;
  par.g[8] = 0.25;
  check(fj_msac_init(&c, &par) == FJ_OK, "init with integral-gain bounds");
  for (k = 0; k < 2000 && ok; ++k) {
    ok = fj_msac_step(&c, 1e-3, &m, tau) == FJ_OK;
    ok = ok && c.k_integral[0] <= 0.5 && c.k_integral[1] <= 0.5 &&
         c.k_integral[2] <= 0.25 && c.k_integral[3] <= 0.25;
    reached = reached || c.k_integral[3] == 0.25;
  }
  check(ok, "projected integral gains never exceed their bounds");
  check(reached, "the derivative integral gain reaches its bound and stays there");
}

static void nonadaptive_errors(void) {
  fj_nonadaptive_params_t par;
  fj_nonadaptive_t c, before;
  fj_measurement_t m = sample(), bad;
  double tau[2] = {-7.0, -7.0};
  fj_nonadaptive_default_params(&par);
  check(fj_nonadaptive_init(&c, &par) == FJ_OK, "nonadaptive init");
  check(fj_nonadaptive_step(&c, 1e-3, &m, tau) == FJ_OK, "nonadaptive step");
  check(close_to(tau, expected + 2), "nonadaptive first torque equals Python's");
  before = c;
  tau[0] = tau[1] = -7.0;
  bad = m;
  bad.x[0] = nan("");
  check(fj_nonadaptive_step(&c, 1e-3, &bad, tau) == FJ_ERR_NONFINITE_INPUT, "NaN rejected");
  check(fj_nonadaptive_step(&c, -1.0, &m, tau) == FJ_ERR_BAD_DT, "negative dt rejected");
  check(memcmp(&c, &before, sizeof c) == 0 && tau[0] == -7.0, "untouched after errors");
  par.g[1] = -1.0;
  check(fj_nonadaptive_init(&c, &par) == FJ_ERR_BAD_PARAMS, "negative Kd rejected");
  check(strcmp(fj_status_name(FJ_ERR_GAIN_BOUND), "adaptive gain out of bound") == 0,
        "status names");
}

static void parameter_table(void) {
  double p[FJ_N_P];
  memcpy(p, FJ_DEFAULT_P, sizeof p);
  check(fj_params_valid(p), "the configuration's parameters are valid");
  p[FJ_P_L] = 0.0;
  check(!fj_params_valid(p), "a zero link length is refused");
  memcpy(p, FJ_DEFAULT_P, sizeof p);
  p[FJ_P_STRIDE + FJ_P_M] = -1.0;
  check(!fj_params_valid(p), "a negative mass of link 2 is refused");
  memcpy(p, FJ_DEFAULT_P, sizeof p);
  p[FJ_P_LC] = p[FJ_P_L] * 1.01;
  check(!fj_params_valid(p), "a centre of mass beyond its link is refused");
  memcpy(p, FJ_DEFAULT_P, sizeof p);
  p[FJ_P_KSW] = p[FJ_P_A2];
  check(!fj_params_valid(p), "k_sw = a2 (no stiffness at zero torsion) is refused");
  memcpy(p, FJ_DEFAULT_P, sizeof p);
  p[FJ_P_L] = 1e150;
  check(!fj_params_valid(p), "an absurd link length is refused");
  check(!fj_params_valid(NULL), "NULL parameters are refused");
}

int main(int argc, char **argv) {
  int i;
  if (argc != 5) {
    fprintf(stderr, "usage: fj_api_test MSAC_TAU1 MSAC_TAU2 NONADAPTIVE_TAU1 "
                    "NONADAPTIVE_TAU2 (the first-step torques Python computes)\n");
    return 2;
  }
  for (i = 0; i < 4; ++i) expected[i] = strtod(argv[i + 1], NULL);
  parameter_table();
  msac_errors();
  msac_projection();
  nonadaptive_errors();
  printf("%d passed, %d failed\n", passed, failed);
  return failed != 0;
}
