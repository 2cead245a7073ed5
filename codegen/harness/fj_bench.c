/* fj_bench: nanoseconds per call of every exported kernel, and of one step of the
 * embedded controllers, measured in a C loop.
 *
 *   fj_bench [--min-ms M] [--reps R]    prints: name median_ns min_ns max_ns calls
 * Inputs: the paper's parameters for p/P, h = 1 ms, fixed pseudo-random values in
 * [-0.05, 0.05] elsewhere (torsions of a few hundredths of a radian, as in the square
 * runs: larger ones drive exp(-a_sw delta^2) into subnormals, which are slow). */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fj_config.h"
#include "fj_controller.h"
#include "fj_registry.h"

#define MAX_IO 8
#define MAX_NZ 64
#define MAX_REPS 31

static double now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e9 + ts.tv_nsec;
}

/* CasADi's compressed sparsity: [nrow, ncol, 1] when dense, else [nrow, ncol, colind.., row..]
 * (colind[0] is 0, which tells the two apart). */
static long long nnz(const long long *sp) { return sp[2] == 1 ? sp[0] * sp[1] : sp[2 + sp[1]]; }

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

typedef struct {
  double in[MAX_IO][MAX_NZ], out[MAX_IO][MAX_NZ], w[256];
  const double *arg[MAX_IO];
  double *res[MAX_IO];
  long long iw[64];
} buffers_t;

static void fill(const fj_export_t *e, buffers_t *b) {
  long long i, j;
  unsigned seed = 12345u;
  for (i = 0; i < e->n_in(); ++i) {
    const char *name = e->name_in(i);
    long long n = nnz(e->sparsity_in(i));
    for (j = 0; j < n; ++j) {
      seed = seed * 1103515245u + 12345u;
      b->in[i][j] = (((seed >> 8) % 1000) / 1000.0 - 0.5) / 10.0;
    }
    if (!strcmp(name, "p") || !strcmp(name, "P")) memcpy(b->in[i], FJ_PAPER_P, sizeof FJ_PAPER_P);
    if (!strcmp(name, "P")) {          /* then g and r: MSAC or nonadaptive by size */
      if (n == FJ_N_P + 9) {
        memcpy(b->in[i] + FJ_N_P, FJ_MSAC_G, sizeof FJ_MSAC_G);
        memcpy(b->in[i] + FJ_N_P + 7, FJ_MSAC_R, sizeof FJ_MSAC_R);
      } else {
        memcpy(b->in[i] + FJ_N_P, FJ_NONADAPTIVE_G, sizeof FJ_NONADAPTIVE_G);
        memcpy(b->in[i] + FJ_N_P + 3, FJ_NONADAPTIVE_R, sizeof FJ_NONADAPTIVE_R);
      }
    }
    if (!strcmp(name, "h")) b->in[i][0] = 1e-3;
    b->arg[i] = b->in[i];
  }
  for (i = 0; i < e->n_out(); ++i) b->res[i] = b->out[i];
}

static void report(const char *name, double *ns, int reps, long calls) {
  qsort(ns, reps, sizeof *ns, cmp);
  printf("%s %.2f %.2f %.2f %ld\n", name, ns[reps / 2], ns[0], ns[reps - 1], calls);
}

static long calibrate_calls(double min_ns, double one_call_ns) {
  long calls = (long)(min_ns / (one_call_ns > 1.0 ? one_call_ns : 1.0));
  return calls < 100 ? 100 : calls;
}

int main(int argc, char **argv) {
  static buffers_t b;
  double min_ms = 20.0, ns[MAX_REPS], t0;
  int reps = 7, k, r;
  long c, calls;
  for (k = 1; k + 1 < argc; k += 2) {
    if (!strcmp(argv[k], "--min-ms")) min_ms = atof(argv[k + 1]);
    else if (!strcmp(argv[k], "--reps")) reps = atoi(argv[k + 1]);
  }
  if (reps < 1 || reps > MAX_REPS) reps = 7;
  for (k = 0; k < FJ_N_EXPORTS; ++k) {
    const fj_export_t *e = &FJ_EXPORTS[k];
    fill(e, &b);
    t0 = now_ns();
    for (c = 0; c < 1000; ++c) e->eval(b.arg, b.res, b.iw, b.w, 0);
    calls = calibrate_calls(min_ms * 1e6, (now_ns() - t0) / 1000.0);
    for (r = 0; r < reps; ++r) {
      t0 = now_ns();
      for (c = 0; c < calls; ++c) e->eval(b.arg, b.res, b.iw, b.w, 0);
      ns[r] = (now_ns() - t0) / calls;
    }
    report(e->name, ns, reps, calls);
  }
  {
    fj_msac_t msac;
    fj_nonadaptive_t na;
    fj_msac_params_t mp;
    fj_nonadaptive_params_t np;
    fj_measurement_t m;
    double tau[2];
    int i;
    for (i = 0; i < FJ_N_X; ++i) m.x[i] = 0.1 * (i + 1);
    m.um[0] = FJ_SQUARE_START[0];
    m.um[1] = FJ_SQUARE_START[1];
    m.um[2] = 0.0;
    m.um[3] = FJ_SQUARE_SIDE / FJ_SQUARE_TIME_PER_SIDE;
    fj_msac_default_params(&mp);
    fj_nonadaptive_default_params(&np);
    for (r = 0; r < reps; ++r) {
      fj_msac_init(&msac, &mp);
      calls = 200000;
      t0 = now_ns();
      for (c = 0; c < calls; ++c) fj_msac_step(&msac, 1e-3, &m, tau);
      ns[r] = (now_ns() - t0) / calls;
    }
    report("fj_msac_step", ns, reps, calls);
    for (r = 0; r < reps; ++r) {
      fj_nonadaptive_init(&na, &np);
      t0 = now_ns();
      for (c = 0; c < calls; ++c) fj_nonadaptive_step(&na, 1e-3, &m, tau);
      ns[r] = (now_ns() - t0) / calls;
    }
    report("fj_nonadaptive_step", ns, reps, calls);
  }
  return 0;
}
