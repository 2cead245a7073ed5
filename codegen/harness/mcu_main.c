/* A minimal firmware around the embedded MSAC controller, for measuring what it costs on
 * a microcontroller (fjm c-report --target cortex-m4f): the parameters in flash (static
 * const, filled at build time from fj_config.h's defaults by the caller's own init), the
 * controller state in RAM, one step per "interrupt". Not for running: the measurement
 * and the torque go through volatile memory so the compiler keeps the whole step. */
#include <string.h>

#include "fj_controller.h"

static fj_msac_params_t params;      /* RAM here only because defaults fill it at boot */
static fj_msac_t controller;         /* the controller's state */
volatile fj_real measurement[FJ_N_X + 4];
volatile fj_real torque[FJ_N_LINKS];
volatile int status;

void control_tick(void) {
  fj_measurement_t m;
  fj_real tau[FJ_N_LINKS];
  int i;
  for (i = 0; i < FJ_N_X; ++i) m.x[i] = measurement[i];
  for (i = 0; i < 4; ++i) m.um[i] = measurement[FJ_N_X + i];
  status = (int)fj_msac_step(&controller, FJ_R(1e-3), &m, tau);
  for (i = 0; i < FJ_N_LINKS; ++i) torque[i] = tau[i];
}

int main(void) {
  fj_msac_default_params(&params);
  status = (int)fj_msac_init(&controller, &params);
  for (;;) control_tick();
}
