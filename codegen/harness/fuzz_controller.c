/* libFuzzer target: the embedded API's init and step, fed arbitrary bytes.
 *
 * The bytes choose parameters (the defaults with some entries replaced) and a sequence of
 * steps (dt, measurement). Invariants, checked after every call (abort() on a violation):
 *   - a non-finite or out-of-range input never returns FJ_OK;
 *   - an error leaves the controller and tau_out byte-identical;
 *   - FJ_OK implies a finite torque within limits[FJ_LIMIT_MAX_TORQUE].
 * Build: make -C codegen fuzz (clang -fsanitize=fuzzer,address,undefined). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fj_controller.h"
#include "fj_harness.h"

typedef struct {
  const uint8_t *data;
  size_t size, at;
} bytes_t;

static uint8_t byte(bytes_t *b) { return b->at < b->size ? b->data[b->at++] : 0; }

/* A double: raw bits (NaN, Inf, huge, tiny), or a nominal value scaled by a factor. */
static double number(bytes_t *b, double nominal) {
  uint8_t how = byte(b);
  if (how < 64) {
    double v;
    uint8_t raw[8];
    int i;
    for (i = 0; i < 8; ++i) raw[i] = byte(b);
    memcpy(&v, raw, sizeof v);
    return v;
  }
  return nominal * (1.0 + ((double)byte(b) - 128.0) / (how < 160 ? 2560.0 : 32.0));
}

static int finite_all(const double *v, int n) {
  int i;
  for (i = 0; i < n; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  bytes_t b = {data, size, 0};
  fj_msac_params_t par;
  fj_msac_t c, before;
  fj_measurement_t m;
  double tau[FJ_N_LINKS], tau_before[FJ_N_LINKS], dt;
  int k, n_changes, steps, i;
  fj_status_t st;
  fj_msac_default_params(&par);
  n_changes = byte(&b) % 4;
  for (k = 0; k < n_changes; ++k) {
    int which = byte(&b) % (FJ_N_P + FJ_N_G_MSAC + 2 + FJ_N_LIMITS);
    double *slot = which < FJ_N_P ? &par.p[which]
                   : which < FJ_N_P + FJ_N_G_MSAC ? &par.g[which - FJ_N_P]
                   : which < FJ_N_P + FJ_N_G_MSAC + 2 ? &par.r[which - FJ_N_P - FJ_N_G_MSAC]
                   : &par.limits[which - FJ_N_P - FJ_N_G_MSAC - 2];
    *slot = number(&b, *slot);
  }
  if (byte(&b) > 250) par.tracks = (int)byte(&b) - 128;
  st = fj_msac_init(&c, &par);
  if (st != FJ_OK) {
    if (st != FJ_ERR_BAD_PARAMS && st != FJ_ERR_WORKSPACE) abort();
    return 0;
  }
  steps = 1 + byte(&b) % 16;
  for (k = 0; k < steps; ++k) {
    memcpy(m.x, FJ_X0_PLANT, sizeof m.x);
    memcpy(m.um, FJ_SQUARE_SEGMENTS[0], sizeof m.um);
    for (i = 0; i < FJ_N_X; ++i)
      if (byte(&b) > 200) m.x[i] = number(&b, m.x[i] + 0.01);
    for (i = 0; i < 4; ++i)
      if (byte(&b) > 200) m.um[i] = number(&b, m.um[i] + 0.01);
    dt = byte(&b) > 220 ? number(&b, 1e-3) : 1e-3;
    for (i = 0; i < FJ_N_LINKS; ++i) tau[i] = tau_before[i] = -7.25;
    before = c;
    st = fj_msac_step(&c, dt, &m, tau);
    if (st == FJ_OK) {
      if (!finite_all(m.x, FJ_N_X) || !finite_all(m.um, 4) || !(dt > 0.0) || !isfinite(dt))
        abort();                                     /* a non-finite input accepted */
      for (i = 0; i < FJ_N_LINKS; ++i)
        if (!isfinite(tau[i]) || fabs(tau[i]) > par.limits[FJ_LIMIT_MAX_TORQUE]) abort();
    } else if (memcmp(&c, &before, sizeof c) != 0 ||
               memcmp(tau, tau_before, sizeof tau) != 0) {
      abort();                                       /* an error touched something */
    }
  }
  return 0;
}
