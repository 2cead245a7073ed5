/* fj_api_test: the embedded API's contract, checked in C.
 * Every error path returns its own status and leaves the controller and tau_out as
 * they were; a good step returns FJ_OK with a finite torque. Prints "N passed, M failed". */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fj_controller.h"

static int passed, failed;

static void check(int ok, const char *what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    printf("FAILED: %s\n", what);
  }
}

static fj_measurement_t sample(void) {
  fj_measurement_t m;
  int i;
  for (i = 0; i < FJ_N_X; ++i) m.x[i] = 0.0;
  m.x[0] = m.x[4] = FJ_Q0[0];
  m.x[1] = m.x[5] = FJ_Q0[1];
  m.um[0] = FJ_SQUARE_START[0];
  m.um[1] = FJ_SQUARE_START[1];
  m.um[2] = 0.0;
  m.um[3] = FJ_SQUARE_SIDE / FJ_SQUARE_TIME_PER_SIDE;
  return m;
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
  check(fabs(tau[0] - 93.35088) < 1e-3 && fabs(tau[1] - 53.34336) < 1e-3,
        "msac initial torque = J^T K_e e (the paper's 93.4 / 53.3 N*m)");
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
  check(fabs(tau[0] - 52.92) < 1e-3 && fabs(tau[1] - 30.24) < 1e-3,
        "nonadaptive initial torque (the paper's 52.9 / 30.24 N*m)");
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

int main(void) {
  msac_errors();
  msac_projection();
  nonadaptive_errors();
  printf("%d passed, %d failed\n", passed, failed);
  return failed != 0;
}
