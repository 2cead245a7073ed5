/* libFuzzer target: the square runner's arguments and capacity, fed arbitrary bytes.
 *
 * Invariants (abort() on a violation): no out-of-bounds write (the caller's array is
 * exactly `capacity` rows, under AddressSanitizer), FJ_SQUARE_OK only with
 * n_written == fj_square_samples(...) <= capacity and finite samples, and a refusal
 * (FJ_SQUARE_BAD_ARGS) for every argument out of its stated range. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fj_square.h"

static long wide(const uint8_t *d, size_t n, size_t *at) {
  long v = 0;
  int i;
  for (i = 0; i < 4; ++i) v = (v << 8) | (*at < n ? d[(*at)++] : 0);
  return v - 0x40000000L;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  size_t at = 0, capacity, n = 0, need, i;
  long steps, every, laps;
  double *rows, P[FJ_SQUARE_MAX_PARAMS];
  const fj_closed_loop_t *cl;
  fj_square_status_t st;
  if (size < 1) return 0;
  cl = &FJ_CLOSED_LOOPS[data[at++] % FJ_N_CLOSED_LOOPS];
  /* small runs mostly (each execution must stay fast), any value sometimes */
  steps = (at < size && data[at++] > 240) ? wide(data, size, &at) : 1 + (long)(at < size ? data[at++] % 40 : 0);
  every = (at < size && data[at++] > 240) ? wide(data, size, &at) : 1 + (long)(at < size ? data[at++] % 8 : 0);
  laps = (at < size && data[at++] > 240) ? wide(data, size, &at) : 1 + (long)(at < size ? data[at++] % 2 : 0);
  need = fj_square_samples(steps, every, laps);
  capacity = (at < size && data[at++] > 128) ? need : (size_t)(at < size ? data[at++] : 0);
  if (capacity > 100000) capacity = 100000;
  memcpy(P, cl->P, (size_t)cl->n_params * sizeof(double));
  if (at + 1 < size && data[at++] > 200) P[data[at++] % cl->n_params] = nan("");
  rows = malloc((capacity ? capacity : 1) * FJ_SAMPLE_COLUMNS * sizeof(double));
  if (rows == NULL) return 0;
  st = fj_square_run(cl, P, NULL, steps, every, laps, rows, capacity, &n);
  if (steps < 1 || every < 1 || every > steps || laps < 1 || capacity < need || need == 0) {
    if (st != FJ_SQUARE_BAD_ARGS) abort();
  }
  if (st == FJ_SQUARE_OK) {
    if (n != need || n > capacity) abort();
    for (i = 0; i < n * FJ_SAMPLE_COLUMNS; ++i)
      if (!isfinite(rows[i])) abort();
  }
  if (n > capacity) abort();
  free(rows);
  return 0;
}
