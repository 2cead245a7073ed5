/* opcost: ns per operation (throughput) of the operations CasADi kernels use.
 * Eight independent chains per loop so that latency hides; prints "name ns". */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <time.h>

#define N 2000000
#define LANES 8

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e9 + ts.tv_nsec;
}

static volatile double sink;

#define MEASURE(label, EXPR)                                         \
  do {                                                               \
    double v[LANES], t0, best = 1e30;                                \
    int i, l, r;                                                     \
    for (r = 0; r < 5; ++r) {                                        \
      for (l = 0; l < LANES; ++l) v[l] = 0.1 + 0.01 * l;             \
      t0 = now();                                                    \
      for (i = 0; i < N / LANES; ++i)                                \
        for (l = 0; l < LANES; ++l) {                                \
          double x = v[l];                                           \
          v[l] = (EXPR);                                             \
        }                                                            \
      t0 = (now() - t0) / N;                                         \
      if (t0 < best) best = t0;                                      \
      for (l = 0; l < LANES; ++l) sink += v[l];                      \
    }                                                                \
    printf("%s %.3f\n", label, best);                                \
  } while (0)

int main(void) {
  MEASURE("add", x + 1e-9);
  MEASURE("mul", x * 0.999999999);
  MEASURE("div", 1.0 / (x + 1.0));
  MEASURE("sqrt", sqrt(x + 1.0) * 0.5);
  MEASURE("sin", sin(x) + 0.5);
  MEASURE("cos", cos(x) * 0.5);
  MEASURE("sincos", sin(x) * cos(x) + 0.25);
  MEASURE("tanh", tanh(x) + 0.1);
  MEASURE("exp", exp(-x) + 0.1);
  return 0;
}
