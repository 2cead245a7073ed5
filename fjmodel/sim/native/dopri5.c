/* The closed loop of fjmodel.sim.simulate, integrated in C: Dormand-Prince 5(4) with its
 * order-4 continuous extension (Hairer, Norsett & Wanner, DOPRI5) and a PI step-size
 * controller, over the path's segments one by one (a restart at every breakpoint, where
 * the command's velocity may jump), emitting the state at the requested sample times by
 * dense output; then every output at every sample in one call. The fixed-step RK4 of
 * simulate's integrator "rk4" beside it (fj_rk4).
 *
 * Compiled by fjmodel.sim.compiled together with the generated kernels FJ_ODE
 * (X, s, c, P) -> Xdot and FJ_OUTPUTS (X, s, c, P) -> (tau, monitor, y_p, target) of one
 * closed loop; FJ_NX, FJ_NC, FJ_NTAU, FJ_NMON are its sizes (-D at compile time). Without
 * FJ_OUTPUTS (a robot's closed loop, whose outputs CasADi evaluates) only fj_integrate. */
#include <math.h>
#include <string.h>

typedef long long casadi_int_t;
int FJ_ODE(const double **arg, double **res, casadi_int_t *iw, double *w, int mem);
#ifdef FJ_OUTPUTS
int FJ_OUTPUTS(const double **arg, double **res, casadi_int_t *iw, double *w, int mem);
#endif

#define NX FJ_NX

static int rhs(double s, const double *x, const double *c, const double *P, double *dx,
               long *n_rhs) {
  const double *arg[4];
  double *res[1];
  casadi_int_t iw[1];
  double w[1];
  arg[0] = x;
  arg[1] = &s;
  arg[2] = c;
  arg[3] = P;
  res[0] = dx;
  ++*n_rhs;
  return FJ_ODE(arg, res, iw, w, 0);
}

static int finite(const double *v, int n) {
  int i;
  for (i = 0; i < n; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* the Dormand-Prince tableau */
static const double C2 = 0.2, C3 = 0.3, C4 = 0.8, C5 = 8.0 / 9.0;
static const double A21 = 0.2, A31 = 3.0 / 40.0, A32 = 9.0 / 40.0, A41 = 44.0 / 45.0,
                    A42 = -56.0 / 15.0, A43 = 32.0 / 9.0, A51 = 19372.0 / 6561.0,
                    A52 = -25360.0 / 2187.0, A53 = 64448.0 / 6561.0, A54 = -212.0 / 729.0,
                    A61 = 9017.0 / 3168.0, A62 = -355.0 / 33.0, A63 = 46732.0 / 5247.0,
                    A64 = 49.0 / 176.0, A65 = -5103.0 / 18656.0, A71 = 35.0 / 384.0,
                    A73 = 500.0 / 1113.0, A74 = 125.0 / 192.0, A75 = -2187.0 / 6784.0,
                    A76 = 11.0 / 84.0;
static const double E1 = 71.0 / 57600.0, E3 = -71.0 / 16695.0, E4 = 71.0 / 1920.0,
                    E5 = -17253.0 / 339200.0, E6 = 22.0 / 525.0, E7 = -1.0 / 40.0;
static const double D1 = -12715105075.0 / 11282082432.0, D3 = 87487479700.0 / 32700410799.0,
                    D4 = -10690763975.0 / 1880347072.0, D5 = 701980252875.0 / 199316789632.0,
                    D6 = -1453857185.0 / 822651844.0, D7 = 69997945.0 / 29380423.0;

/* Integrate segment by segment. Segment k spans [seg_a[k], seg_b[k]] with parameter
 * seg_c[k * nc ...]; samples t_samples (sorted, each in some (a, b]) are written to
 * X_out (n_samples x NX). Returns 0, 1 (a non-finite state: *t_stop is where), 2 (the step
 * size underflowed or max_steps were taken: *t_stop is where), 3 (a kernel error), 4 (an
 * accepted step left |y_i| <= y_bound[i]: the divergence bounds, checked at every step so
 * that a diverging run stops at once; *t_stop is where, the state after X_out's samples). */
int fj_integrate(const double *x0, int n_seg, const double *seg_a, const double *seg_b,
                 const double *seg_c, int nc, const double *P, int n_samples,
                 const double *t_samples, double rtol, double atol, double h_max,
                 long max_steps, const double *y_bound, double *X_out, int *n_out,
                 double *t_stop, long *n_rhs) {
  double y[NX], y1[NX], k1[NX], k2[NX], k3[NX], k4[NX], k5[NX], k6[NX], k7[NX], yt[NX];
  double r2[NX], r3[NX], r4[NX], r5[NX];
  int seg, i, j = 0;
  long steps = 0;
  memcpy(y, x0, sizeof y);
  *n_rhs = 0;
  *n_out = 0;
  for (seg = 0; seg < n_seg; ++seg) {
    const double *c = seg_c + (long)seg * nc;
    double a = seg_a[seg], b = seg_b[seg], len = b - a, s = 0.0, h, facold = 1e-4;
    int last = 0;
    if (rhs(0.0, y, c, P, k1, n_rhs)) return 3;
    /* initial step (Hairer's hinit, simplified): from the scale of y and y' */
    {
      double d0 = 0.0, d1 = 0.0, sk;
      for (i = 0; i < NX; ++i) {
        sk = atol + rtol * fabs(y[i]);
        d0 += (y[i] / sk) * (y[i] / sk);
        d1 += (k1[i] / sk) * (k1[i] / sk);
      }
      d0 = sqrt(d0 / NX);
      d1 = sqrt(d1 / NX);
      h = (d0 <= 1e-10 || d1 <= 1e-10) ? 1e-6 : 0.01 * d0 / d1;
      if (h > h_max) h = h_max;
      if (h > len) h = len;
    }
    while (!last) {
      double err = 0.0, fac11, fac, sk;
      if (++steps > max_steps) {
        *t_stop = a + s;
        return 2;
      }
      if (s + h >= len * (1.0 - 1e-13)) {
        h = len - s;
        last = 1;
      }
      if (h <= 1e-14 * (1.0 + fabs(a + s))) {
        *t_stop = a + s;
        return 2;
      }
      for (i = 0; i < NX; ++i) yt[i] = y[i] + h * A21 * k1[i];
      if (rhs(s + C2 * h, yt, c, P, k2, n_rhs)) return 3;
      for (i = 0; i < NX; ++i) yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
      if (rhs(s + C3 * h, yt, c, P, k3, n_rhs)) return 3;
      for (i = 0; i < NX; ++i) yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
      if (rhs(s + C4 * h, yt, c, P, k4, n_rhs)) return 3;
      for (i = 0; i < NX; ++i)
        yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
      if (rhs(s + C5 * h, yt, c, P, k5, n_rhs)) return 3;
      for (i = 0; i < NX; ++i)
        yt[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] +
                            A65 * k5[i]);
      if (rhs(s + h, yt, c, P, k6, n_rhs)) return 3;
      for (i = 0; i < NX; ++i)
        y1[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] +
                            A76 * k6[i]);
      if (rhs(s + h, y1, c, P, k7, n_rhs)) return 3;
      for (i = 0; i < NX; ++i) {
        double e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] +
                        E7 * k7[i]);
        double m = fabs(y[i]) > fabs(y1[i]) ? fabs(y[i]) : fabs(y1[i]);
        sk = atol + rtol * m;
        err += (e / sk) * (e / sk);
      }
      err = sqrt(err / NX);
      if (!isfinite(err)) {
        /* a trial step that leaves the domain (NaN, Inf) is rejected and shrunk like any
         * other; only one that does so at a vanishing step is a divergence */
        if (!finite(y1, NX) && h <= 1e-9 * (1.0 + fabs(a + s))) {
          *t_stop = a + s + h;
          memcpy(X_out + (long)*n_out * NX, y1, sizeof y1);   /* the offending state */
          return 1;
        }
        err = 1e10;
      }
      fac11 = pow(err, 0.2 - 0.04 * 0.75);
      if (err <= 1.0) {
        /* dense output of the accepted step: the samples in (s, s + h] */
        double tb = a + s + h;
        for (i = 0; i < NX; ++i) {
          r2[i] = y1[i] - y[i];
          r3[i] = h * k1[i] - r2[i];
          r4[i] = r2[i] - h * k7[i] - r3[i];
          r5[i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] +
                       D7 * k7[i]);
        }
        while (j < n_samples && t_samples[j] <= tb + 1e-12 * (1.0 + fabs(tb))) {
          double *out = X_out + (long)j * NX;
          if (last && fabs(t_samples[j] - b) <= 1e-9 * (1.0 + fabs(b))) {
            memcpy(out, y1, sizeof y1);
          } else {
            double th = (t_samples[j] - (a + s)) / h, th1 = 1.0 - th;
            for (i = 0; i < NX; ++i)
              out[i] = y[i] + th * (r2[i] + th1 * (r3[i] + th * (r4[i] + th1 * r5[i])));
          }
          ++j;
        }
        *n_out = j;
        for (i = 0; i < NX; ++i)
          if (fabs(y1[i]) > y_bound[i]) {
            *t_stop = tb;
            memcpy(X_out + (long)*n_out * NX, y1, sizeof y1);   /* the offending state */
            return 4;
          }
        memcpy(y, y1, sizeof y);
        memcpy(k1, k7, sizeof k1);                        /* first same as last */
        s = last ? len : s + h;
        fac = fac11 / pow(facold, 0.04);
        fac = fac / 0.9;
        if (fac < 0.1) fac = 0.1;                          /* grow at most 10x */
        if (fac > 5.0) fac = 5.0;                          /* shrink at most 5x */
        facold = err > 1e-4 ? err : 1e-4;
        h = h / fac;
        if (h > h_max) h = h_max;
      } else {
        double shrink = fac11 / 0.9;
        last = 0;
        h = h / (shrink < 5.0 ? shrink : 5.0);
      }
    }
  }
  return 0;
}

/* Fixed-step RK4 over one segment of parameter c: n_steps steps of h from x0 at s = 0
 * (s, the time since the segment's start, advanced as s + h), the state after step
 * at[k] + 1 written to X_out row k (at sorted, n_at rows). The arithmetic of
 * fjmodel.core.rk4.rk4_step in its order: the numbers of CasADi's evaluation of the
 * closed loop's rk4_step (simulate's integrator "rk4"). Returns 0, or 3 after a kernel
 * error. */
int fj_rk4(const double *x0, const double *c, const double *P, long n_steps, double h,
           int n_at, const long *at, double *X_out, long *n_rhs) {
  double x[NX], k1[NX], k2[NX], k3[NX], k4[NX], yt[NX];
  const double h2 = h / 2, h6 = h / 6;
  double s = 0.0;
  long step;
  int i, j = 0;
  memcpy(x, x0, sizeof x);
  *n_rhs = 0;
  for (step = 0; step < n_steps && j < n_at; ++step) {
    if (rhs(s, x, c, P, k1, n_rhs)) return 3;
    for (i = 0; i < NX; ++i) yt[i] = x[i] + h2 * k1[i];
    if (rhs(s + h2, yt, c, P, k2, n_rhs)) return 3;
    for (i = 0; i < NX; ++i) yt[i] = x[i] + h2 * k2[i];
    if (rhs(s + h2, yt, c, P, k3, n_rhs)) return 3;
    for (i = 0; i < NX; ++i) yt[i] = x[i] + h * k3[i];
    if (rhs(s + h, yt, c, P, k4, n_rhs)) return 3;
    for (i = 0; i < NX; ++i) x[i] = x[i] + h6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    s = s + h;
    for (; j < n_at && at[j] == step; ++j) memcpy(X_out + (long)j * NX, x, sizeof x);
  }
  return 0;
}

/* Over the n samples X (n x NX, row-major, one pass): peak[i] = max |X_k,i| and
 * pair_peak[p] = max |X_k,pairs[2p] - X_k,pairs[2p+1]| (a torsion); a NaN anywhere makes
 * its peak NaN. What a run's divergence check reads of its samples, without the strided
 * column passes of numpy. */
static double peak_of(double peak, double v) {
  v = fabs(v);
  return peak != peak || v != v || v > peak ? (peak != peak ? peak : v) : peak;
}

void fj_sample_peaks(int n, const double *X, int n_pairs, const int *pairs, double *peak,
                     double *pair_peak) {
  int k, i;
  for (i = 0; i < NX; ++i) peak[i] = 0.0;
  for (i = 0; i < n_pairs; ++i) pair_peak[i] = 0.0;
  for (k = 0; k < n; ++k) {
    const double *x = X + (long)k * NX;
    for (i = 0; i < NX; ++i) peak[i] = peak_of(peak[i], x[i]);
    for (i = 0; i < n_pairs; ++i)
      pair_peak[i] = peak_of(pair_peak[i], x[pairs[2 * i]] - x[pairs[2 * i + 1]]);
  }
}

#ifdef FJ_OUTPUTS
/* Every output at every sample: tau (n x FJ_NTAU), monitor (n x FJ_NMON), y_p and the
 * tracked signal (n x 4), from X (n x NX), the local times S and segment parameters C
 * (n x nc). Returns 0, or 3 after a kernel error. */
int fj_outputs(int n, const double *X, const double *S, const double *C, int nc,
               const double *P, double *tau, double *monitor, double *y_p, double *target) {
  const double *arg[4];
  double *res[4];
  casadi_int_t iw[1];
  double w[1];
  int k;
  for (k = 0; k < n; ++k) {
    arg[0] = X + (long)k * NX;
    arg[1] = S + k;
    arg[2] = C + (long)k * nc;
    arg[3] = P;
    res[0] = tau + (long)k * FJ_NTAU;
    res[1] = FJ_NMON ? monitor + (long)k * FJ_NMON : monitor;
    res[2] = y_p + (long)k * 4;
    res[3] = target + (long)k * 4;
    if (FJ_OUTPUTS(arg, res, iw, w, 0)) return 3;
  }
  return 0;
}
#endif

#ifdef FJ_OUTPUTS
/* One run's figures (fjmodel.sim.batch, a sweep's row) in one pass over its n samples:
 * every output evaluated as fj_outputs does, none stored. The run's bounds first, as
 * simulate's check reads them: every state finite, |X_k,rates[i]| <= bounds[0], the
 * torsions |X_k,pairs[2p] - X_k,pairs[2p+1]| <= bounds[1], the tracking error
 * |target - y_p| <= bounds[2], every monitored gain |m| <= bounds[3] (infinite: none), every
 * output finite. Then, against the command desired (n x 2): figures[0] the overshoot, the
 * largest max(0, (y_p - corner) . direction) over the samples [windows[2c],
 * windows[2c + 1]) of each corner c (corners[4c ...]: its x, y and incoming direction);
 * figures[1] the RMS and figures[2] the largest |desired - y_p|; figures[3] the peak
 * |tau| and figures[4] the peak over the samples [late_first, late_stop); final_monitor the
 * monitor at the last sample. Returns 0, 1 (a bound left or an output not finite: simulate
 * names where and why) or 3 (a kernel error). */
int fj_run_figures(int n, const double *X, const double *S, const double *C, int nc,
                   const double *P, const double *desired, int n_rates, const int *rates,
                   int n_pairs, const int *pairs, const double *bounds, int n_corners,
                   const double *corners, const int *windows, int late_first, int late_stop,
                   double *figures, double *final_monitor) {
  const double *arg[4];
  double *res[4];
  casadi_int_t iw[1];
  double w[1];
  double tau[FJ_NTAU > 0 ? FJ_NTAU : 1], mon[FJ_NMON > 0 ? FJ_NMON : 1], y[4], target[4];
  double sq = 0.0, err2_max = 0.0, peak = 0.0, peak_late = 0.0, over = 0.0;
  const double error_bound2 = bounds[2] * bounds[2];
  int k, i;
  for (k = 0; k < n; ++k) {
    const double *x = X + (long)k * NX;
    double dx, dy, e2;
    if (!finite(x, NX)) return 1;
    for (i = 0; i < n_rates; ++i)
      if (fabs(x[rates[i]]) > bounds[0]) return 1;
    for (i = 0; i < n_pairs; ++i)
      if (fabs(x[pairs[2 * i]] - x[pairs[2 * i + 1]]) > bounds[1]) return 1;
    arg[0] = x;
    arg[1] = S + k;
    arg[2] = C + (long)k * nc;
    arg[3] = P;
    res[0] = tau;
    res[1] = mon;
    res[2] = y;
    res[3] = target;
    if (FJ_OUTPUTS(arg, res, iw, w, 0)) return 3;
    if (!finite(tau, FJ_NTAU) || !finite(mon, FJ_NMON) || !finite(y, 4) || !finite(target, 4))
      return 1;
    /* squared distances: a square root per sample cost as much as the outputs */
    dx = target[0] - y[0];
    dy = target[1] - y[1];
    if (dx * dx + dy * dy > error_bound2) return 1;
    for (i = 0; i < FJ_NMON; ++i)
      if (fabs(mon[i]) > bounds[3]) return 1;
    dx = desired[2 * k] - y[0];
    dy = desired[2 * k + 1] - y[1];
    e2 = dx * dx + dy * dy;
    sq += e2;
    if (e2 > err2_max) err2_max = e2;
    for (i = 0; i < FJ_NTAU; ++i) {
      double a = fabs(tau[i]);
      if (a > peak) peak = a;
      if (k >= late_first && k < late_stop && a > peak_late) peak_late = a;
    }
    for (i = 0; i < n_corners; ++i)
      if (k >= windows[2 * i] && k < windows[2 * i + 1]) {
        const double *c = corners + 4 * i;
        double ex = (y[0] - c[0]) * c[2] + (y[1] - c[1]) * c[3];
        if (ex > over) over = ex;
      }
  }
  figures[0] = over;
  figures[1] = n ? sqrt(sq / n) : 0.0;
  figures[2] = sqrt(err2_max);
  figures[3] = peak;
  figures[4] = peak_late;
  if (n)
    for (i = 0; i < FJ_NMON; ++i) final_monitor[i] = mon[i];
  return 0;
}
#endif
