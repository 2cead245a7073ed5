/* fj_bench: nanoseconds per call of every exported kernel, and of one step of the
 * embedded controllers, measured in a C loop.
 *
 *   fj_bench [--min-ms M] [--reps R]    prints: name median_ns min_ns max_ns calls
 *   fj_bench --pair A B [--reps R]      times A and B alternately, R rounds; prints
 *                                       "pair A B median(tB/tA) median_A median_B" 
 * Inputs: the paper's parameters for p/P, h = 1 ms, fixed pseudo-random values in
 * [-0.05, 0.05] elsewhere (torsions of a few hundredths of a radian, as in the square
 * runs: larger ones drive exp(-a_sw delta^2) into subnormals, which are slow). */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fj_config.h"
#include "fj_controllers.h"
#include "fj_harness.h"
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
    if (!strcmp(name, "p") || !strcmp(name, "P")) memcpy(b->in[i], FJ_DEFAULT_P, sizeof FJ_DEFAULT_P);
    if (!strcmp(name, "P")) {          /* then g and r: MSAC or nonadaptive by size */
      if (n == FJ_N_P + FJ_N_G_MSAC + 2) {
        memcpy(b->in[i] + FJ_N_P, FJ_MSAC_G, sizeof FJ_MSAC_G);
        memcpy(b->in[i] + FJ_N_P + FJ_N_G_MSAC, FJ_DEFAULT_R, sizeof FJ_DEFAULT_R);
      } else {
        memcpy(b->in[i] + FJ_N_P, FJ_NONADAPTIVE_G, sizeof FJ_NONADAPTIVE_G);
        memcpy(b->in[i] + FJ_N_P + FJ_N_G_NONADAPTIVE, FJ_DEFAULT_R, sizeof FJ_DEFAULT_R);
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

static const fj_export_t *find(const char *name) {
  int k;
  for (k = 0; k < FJ_N_EXPORTS; ++k)
    if (!strcmp(FJ_EXPORTS[k].name, name)) return &FJ_EXPORTS[k];
  return NULL;
}

static double time_calls(const fj_export_t *e, buffers_t *b, long calls) {
  double t0 = now_ns();
  long c;
  for (c = 0; c < calls; ++c) e->eval(b->arg, b->res, b->iw, b->w, 0);
  return (now_ns() - t0) / calls;
}

/* A and B alternately, so that the machine's slow and fast phases hit both alike. */
static int pair(const char *name_a, const char *name_b, int reps, double min_ms) {
  static buffers_t ba, bb;
  const fj_export_t *a = find(name_a), *b = find(name_b);
  double ta[MAX_REPS], tb[MAX_REPS], ratio[MAX_REPS];
  long calls;
  int r;
  if (a == NULL || b == NULL) {
    fprintf(stderr, "fj_bench: unknown kernel %s\n", a == NULL ? name_a : name_b);
    return 2;
  }
  fill(a, &ba);
  fill(b, &bb);
  calls = calibrate_calls(min_ms * 1e6, time_calls(a, &ba, 1000));
  for (r = 0; r < reps; ++r) {
    ta[r] = time_calls(a, &ba, calls);
    tb[r] = time_calls(b, &bb, calls);
    ratio[r] = tb[r] / ta[r];
  }
  qsort(ta, reps, sizeof *ta, cmp);
  qsort(tb, reps, sizeof *tb, cmp);
  qsort(ratio, reps, sizeof *ratio, cmp);
  printf("pair %s %s %.4f %.2f %.2f\n", name_a, name_b, ratio[reps / 2], ta[reps / 2],
         tb[reps / 2]);
  return 0;
}

int main(int argc, char **argv) {
  static buffers_t b;
  double min_ms = 20.0, ns[MAX_REPS], t0;
  int reps = 7, k, r;
  long c, calls;
  const char *pair_a = NULL, *pair_b = NULL;
  k = 1;
  while (k + 1 < argc) {
    if (!strcmp(argv[k], "--pair") && k + 2 < argc) {
      pair_a = argv[k + 1];
      pair_b = argv[k + 2];
      k += 3;
      continue;
    }
    if (!strcmp(argv[k], "--min-ms")) min_ms = atof(argv[k + 1]);
    else if (!strcmp(argv[k], "--reps")) reps = atoi(argv[k + 1]);
    k += 2;
  }
  if (reps < 1 || reps > MAX_REPS) reps = 7;
  if (pair_a != NULL) return pair(pair_a, pair_b, reps, min_ms);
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
  for (k = 0; k < FJ_N_CONTROLLERS; ++k) {   /* every law's embedded step */
    const fj_controller_api_t *api = &FJ_CONTROLLERS[k];
    fj_any_controller_t ctrl;
    fj_any_params_t par;
    fj_measurement_t m;
    char name[64];
    double tau[FJ_N_LINKS];
    int i;
    for (i = 0; i < FJ_N_X; ++i) m.x[i] = 0.1 * (i + 1);
    memcpy(m.um, FJ_SQUARE_SEGMENTS[0], sizeof m.um);   /* the first corner's command */
    api->default_params(&par);
    api->init(&ctrl, &par);
    t0 = now_ns();
    for (c = 0; c < 1000; ++c) api->step(&ctrl, 1e-3, &m, tau);
    calls = calibrate_calls(min_ms * 1e6, (now_ns() - t0) / 1000.0);
    for (r = 0; r < reps; ++r) {
      api->init(&ctrl, &par);
      t0 = now_ns();
      for (c = 0; c < calls; ++c) api->step(&ctrl, 1e-3, &m, tau);
      ns[r] = (now_ns() - t0) / calls;
    }
    snprintf(name, sizeof name, "fj_%s_step", api->name);
    report(name, ns, reps, calls);
  }
  return 0;
}
