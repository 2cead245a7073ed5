/* fj_square_run: the paper's square tracked by the continuous closed loop, in C.
 *
 * The generated RK4 step of plant + reference model + law (+ MSAC gains) with the step
 * fitted to each 15-s side and restarted at every corner, exactly as
 * fjmodel.simulate(..., integrator="rk4") does. No heap, no I/O: samples go into the
 * caller's array, FJ_SAMPLE_COLUMNS doubles each:
 *   t, x, y, x_d, y_d, tau1, tau2, x_m, y_m      (s, m, m, m, m, N*m, N*m, m, m)
 * every out_period seconds (t = 0 included, the command right-continuous at corners). */
#ifndef FJ_SQUARE_H
#define FJ_SQUARE_H

#include "fj_config.h"

#define FJ_SAMPLE_COLUMNS 9

/* Segment k (0-based, any lap) of the square: c = [start x, start y, vx, vy]; the
 * command on it is u_m(s) = [c0 + c2 s, c1 + c3 s, c2, c3], s in [0, FJ_SQUARE_TIME_PER_SIDE]. */
void fj_square_segment(int k, double c[4]);

/* One sample row from a plant state x (end effector by fj_task_output), the command
 * um, the torque and the reference position xm (its first two entries are used). */
void fj_square_row(double t, const double *x, const double p[FJ_N_P], const double um[4],
                   const double tau[2], const double xm[4], double row[FJ_SAMPLE_COLUMNS]);

/* Returns 0; 1 if the state became non-finite (the samples up to then are written);
 * 2 on bad arguments or too small a capacity. */
int fj_square_run(int nonlinear, int adaptive, const double p[FJ_N_P], double dt, int laps,
                  double out_period, double *samples, int capacity, int *n_written);

#endif
