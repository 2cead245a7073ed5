/* fj_square_run: the square tracked by a generated closed loop, in C (harness, not part of
 * the embedded library).
 *
 * Any closed loop of FJ_CLOSED_LOOPS (fj_closed_loops.h): its generated RK4 step with the
 * step fitted to each side and restarted at every corner, exactly as
 * fjmodel.simulate(..., integrator="rk4") does; the segment table, the step counts and the
 * start come from Python (fj_harness.h, or the caller). No heap, no I/O: samples go into
 * the caller's array, FJ_SAMPLE_COLUMNS doubles each (FJ_SAMPLE_HEADER):
 *   t, x, y, x_d, y_d, tau1..tauN, x_m, y_m          (s, m, m, m, m, N*m..., m, m)
 * at t = 0 and every `every` steps (the command right-continuous at the corners). */
#ifndef FJ_SQUARE_H
#define FJ_SQUARE_H

#include <stddef.h>

#include "fj_closed_loops.h"
#include "fj_harness.h"

/* limits of the arguments (a larger run is refused, not attempted); the buffers'
 * FJ_SQUARE_MAX_STATE and FJ_SQUARE_MAX_PARAMS come from the export (fj_harness.h) */
#define FJ_SQUARE_MAX_STEPS_PER_SIDE 10000000
#define FJ_SQUARE_MAX_LAPS 100000

typedef enum {
  FJ_SQUARE_OK = 0,
  FJ_SQUARE_DIVERGED = 1,   /* the state became non-finite; samples up to then written */
  FJ_SQUARE_BAD_ARGS = 2,   /* an argument out of range, or too small a capacity */
  FJ_SQUARE_KERNEL = 3      /* a generated kernel returned an error */
} fj_square_status_t;

/* Segment k (0-based, any lap; the laps repeat, so k < 0 counts back from the first) of
 * the square: c = [start x, start y, vx, vy]. */
void fj_square_segment(long k, double c[4]);

/* Samples a run writes: 1 + 4 laps ceil(steps_per_side / every); 0 when that overflows. */
size_t fj_square_samples(long steps_per_side, long every, long laps);

/* Run `laps` laps of the square from X0 with parameters P (sizes cl->n_state,
 * cl->n_params; NULL: the configuration's own). `capacity` is the number of rows of
 * `samples`; fj_square_samples() says how many the run needs. */
fj_square_status_t fj_square_run(const fj_closed_loop_t *cl, const double *P, const double *X0,
                                 long steps_per_side, long every, long laps, double *samples,
                                 size_t capacity, size_t *n_written);

#endif
