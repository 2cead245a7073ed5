/* spin: a fixed amount of compute (sincos and arithmetic, as the closed loop's kernels
 * spend their time), for the machine's own 1 -> 2 core scaling (bench/run.py,
 * machine_scaling). The start comes from the command line and the sum is printed, so
 * that the compiler can neither fold nor drop the loop. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv) {
  double s = 0.0, x = argc > 1 ? atof(argv[1]) : 0.1;
  long i;
  for (i = 0; i < 20000000L; ++i) {
    x = x * 0.999999 + 1e-7;
    s += sin(x) * cos(s * 1e-9 + x);
  }
  printf("%.17g\n", s);
  return 0;
}
