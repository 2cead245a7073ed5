/* FMI 2.0 Model Exchange and Co-Simulation around the generated kernels (fjm fmu).
 *
 * One file for every FMU fjmodel writes; what kind it is (plant, controller, closed loop)
 * and its variables come from fj_fmu_model.h, generated with the FMU's modelDescription.xml
 * from the same table (fjmodel.codegen.fmu), and its behaviour from the kind's hooks in
 * fj_fmu_<kind>.c. Every Real is one entry of inst->r, indexed by value reference.
 *
 * Edges: fmi2SetReal refuses (fmi2Error, a logged message naming the variable and its
 * range) a NaN, an infinity or a value outside the variable's range, and any variable its
 * causality forbids setting now; a derivative, an output or a step that comes out
 * non-finite is an fmi2Error naming the variable and the time, never NaN with fmi2OK. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fj_fmu_model.h"
#include "fj_fmu_kind.h"

typedef enum { PHASE_INSTANTIATED, PHASE_INIT, PHASE_STEP, PHASE_EVENT, PHASE_CONTINUOUS,
               PHASE_TERMINATED, PHASE_ERROR } phase_t;

/* The message goes to the logger as its format string with every '%' doubled, so a
 * client that ignores the variadic arguments (ctypes-based ones do) shows it whole too. */
static void logf_(fj_fmu_t *inst, fmi2Status status, const char *category,
                  const char *format, ...) {
  char text[512], escaped[1024];
  size_t i, j = 0;
  va_list ap;
  if (inst == NULL || inst->cb.logger == NULL) return;
  if (status == fmi2OK && !inst->logging) return;
  va_start(ap, format);
  vsnprintf(text, sizeof text, format, ap);
  va_end(ap);
  for (i = 0; text[i] != '\0' && j + 2 < sizeof escaped; ++i) {
    if (text[i] == '%') escaped[j++] = '%';
    escaped[j++] = text[i];
  }
  escaped[j] = '\0';
  inst->cb.logger(inst->cb.componentEnvironment, inst->name, status, category, escaped);
}

void fj_fmu_log_error(fj_fmu_t *inst, const char *format, ...) {
  char text[512];
  va_list ap;
  va_start(ap, format);
  vsnprintf(text, sizeof text, format, ap);
  va_end(ap);
  logf_(inst, fmi2Error, "logStatusError", "%s", text);
}

/* the range rule of the variable tables (as fj_config.h's: 1 low open, 2 high open, 4 +inf
 * itself allowed: a "no bound") */
static int in_range(double v, double low, double high, int flags) {
  if ((flags & 4) && isinf(high) && v == high) return 1;
  if (!isfinite(v)) return 0;
  if ((flags & 1) ? !(v > low) : !(v >= low)) return 0;
  if ((flags & 2) ? !(v < high) : !(v <= high)) return 0;
  return 1;
}

int fj_fmu_all_finite(fj_fmu_t *inst, int first, int count, const char *what) {
  int i;
  for (i = first; i < first + count; ++i)
    if (!isfinite(inst->r[i])) {
      fj_fmu_log_error(inst, "%s %s = %g at t = %g s is not finite", what,
                       FJ_FMU_REAL_NAME[i], inst->r[i], inst->time);
      return 0;
    }
  return 1;
}

static fj_fmu_t *checked(fmi2Component c, const char *fn) {
  fj_fmu_t *inst = (fj_fmu_t *)c;
  if (inst == NULL) return NULL;
  if (inst->phase == PHASE_ERROR) {
    logf_(inst, fmi2Error, "logStatusError", "%s: the instance is in an error state", fn);
    return NULL;
  }
  return inst;
}

static fmi2Status fail(fj_fmu_t *inst) {
  inst->phase = PHASE_ERROR;
  return fmi2Error;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                               const fmi2String categories[]) {
  fj_fmu_t *inst = (fj_fmu_t *)c;
  (void)n;
  (void)categories;
  if (inst == NULL) return fmi2Error;
  inst->logging = on;
  return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String location, const fmi2CallbackFunctions *cb,
                              fmi2Boolean visible, fmi2Boolean logging) {
  fj_fmu_t *inst;
  (void)location;
  (void)visible;
  if (cb == NULL || cb->allocateMemory == NULL || cb->freeMemory == NULL) return NULL;
  if (guid == NULL || strcmp(guid, FJ_FMU_GUID) != 0) {
    if (cb->logger) {
      char text[200];
      snprintf(text, sizeof text, "GUID %.60s does not match this FMU's %s",
               guid ? guid : "(null)", FJ_FMU_GUID);
      cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError", text);
    }
    return NULL;
  }
  if ((type == fmi2ModelExchange && !FJ_FMU_MODEL_EXCHANGE) ||
      (type == fmi2CoSimulation && !FJ_FMU_CO_SIMULATION))
    return NULL;
  inst = (fj_fmu_t *)cb->allocateMemory(1, sizeof(fj_fmu_t));
  if (inst == NULL) return NULL;
  memset(inst, 0, sizeof *inst);
  inst->cb = *cb;
  inst->name = name ? name : FJ_FMU_MODEL_IDENTIFIER;
  inst->logging = logging;
  inst->type = type;
  memcpy(inst->r, FJ_FMU_REAL_START, sizeof inst->r);
  inst->phase = PHASE_INSTANTIATED;
  fj_fmu_kind_reset(inst);
  return inst;
}

void fmi2FreeInstance(fmi2Component c) {
  fj_fmu_t *inst = (fj_fmu_t *)c;
  if (inst != NULL) inst->cb.freeMemory(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined,
                               fmi2Real tolerance, fmi2Real start, fmi2Boolean stop_defined,
                               fmi2Real stop) {
  fj_fmu_t *inst = checked(c, "fmi2SetupExperiment");
  (void)tolerance_defined;
  (void)tolerance;
  (void)stop_defined;
  (void)stop;
  if (inst == NULL) return fmi2Error;
  if (!isfinite(start)) {
    fj_fmu_log_error(inst, "fmi2SetupExperiment: start time %g is not finite", start);
    return fail(inst);
  }
  inst->time = start;
  return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  fj_fmu_t *inst = checked(c, "fmi2EnterInitializationMode");
  if (inst == NULL) return fmi2Error;
  inst->phase = PHASE_INIT;
  return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  fj_fmu_t *inst = checked(c, "fmi2ExitInitializationMode");
  if (inst == NULL) return fmi2Error;
  if (fj_fmu_kind_start(inst) != fmi2OK) return fail(inst);
  inst->phase = inst->type == fmi2CoSimulation ? PHASE_STEP : PHASE_EVENT;
  return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
  fj_fmu_t *inst = (fj_fmu_t *)c;
  if (inst == NULL) return fmi2Error;
  inst->phase = PHASE_TERMINATED;
  return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
  fj_fmu_t *inst = (fj_fmu_t *)c;
  if (inst == NULL) return fmi2Error;
  memcpy(inst->r, FJ_FMU_REAL_START, sizeof inst->r);
  inst->time = 0.0;
  inst->phase = PHASE_INSTANTIATED;
  fj_fmu_kind_reset(inst);
  return fmi2OK;
}

static int valid_vr(fj_fmu_t *inst, fmi2ValueReference vr, const char *fn) {
  if (vr >= FJ_FMU_N_REAL) {
    fj_fmu_log_error(inst, "%s: no Real variable has value reference %u", fn, (unsigned)vr);
    return 0;
  }
  return 1;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       fmi2Real value[]) {
  fj_fmu_t *inst = checked(c, "fmi2GetReal");
  size_t i;
  if (inst == NULL) return fmi2Error;
  if (n > 0 && (vr == NULL || value == NULL)) return fmi2Error;
  if (inst->phase != PHASE_INSTANTIATED && fj_fmu_kind_outputs(inst) != fmi2OK)
    return fail(inst);
  for (i = 0; i < n; ++i) {
    if (!valid_vr(inst, vr[i], "fmi2GetReal")) return fmi2Error;
    value[i] = inst->r[vr[i]];
  }
  return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real value[]) {
  fj_fmu_t *inst = checked(c, "fmi2SetReal");
  size_t i;
  if (inst == NULL) return fmi2Error;
  if (n > 0 && (vr == NULL || value == NULL)) return fmi2Error;
  for (i = 0; i < n; ++i) {
    fmi2ValueReference k = vr[i];
    int role;
    if (!valid_vr(inst, k, "fmi2SetReal")) return fmi2Error;
    role = FJ_FMU_REAL_ROLE[k];
    if (role == FJ_FMU_OUTPUT || role == FJ_FMU_DERIVATIVE ||
        (role == FJ_FMU_PARAMETER && inst->phase != PHASE_INSTANTIATED &&
         inst->phase != PHASE_INIT) ||
        (role == FJ_FMU_STATE && inst->phase != PHASE_INSTANTIATED &&
         inst->phase != PHASE_INIT)) {
      fj_fmu_log_error(inst, "fmi2SetReal: %s cannot be set now (its causality or the "
                       "instance's state forbids it)", FJ_FMU_REAL_NAME[k]);
      return fmi2Error;
    }
    if (!in_range(value[i], FJ_FMU_REAL_LOW[k], FJ_FMU_REAL_HIGH[k], FJ_FMU_REAL_FLAGS[k])) {
      fj_fmu_log_error(inst, "fmi2SetReal: %s = %g is out of range; allowed %s%g, %g%s",
                       FJ_FMU_REAL_NAME[k], value[i], (FJ_FMU_REAL_FLAGS[k] & 1) ? "(" : "[",
                       FJ_FMU_REAL_LOW[k], FJ_FMU_REAL_HIGH[k],
                       (FJ_FMU_REAL_FLAGS[k] & 2) ? ")" : "]");
      return fmi2Error;
    }
  }
  for (i = 0; i < n; ++i) inst->r[vr[i]] = value[i];
  return fmi2OK;
}

static fmi2Status no_such(fj_fmu_t *inst, const char *what, size_t n) {
  if (n == 0) return fmi2OK;
  fj_fmu_log_error(inst, "this FMU has no %s variables", what);
  return fmi2Error;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer value[]) {
  (void)vr;
  (void)value;
  return no_such((fj_fmu_t *)c, "Integer", n);
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer value[]) {
  (void)vr;
  (void)value;
  return no_such((fj_fmu_t *)c, "Integer", n);
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Boolean value[]) {
  (void)vr;
  (void)value;
  return no_such((fj_fmu_t *)c, "Boolean", n);
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Boolean value[]) {
  (void)vr;
  (void)value;
  return no_such((fj_fmu_t *)c, "Boolean", n);
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         fmi2String value[]) {
  (void)vr;
  (void)value;
  return no_such((fj_fmu_t *)c, "String", n);
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         const fmi2String value[]) {
  (void)vr;
  (void)value;
  return no_such((fj_fmu_t *)c, "String", n);
}

static fmi2Status unsupported(fmi2Component c, const char *fn) {
  fj_fmu_log_error((fj_fmu_t *)c, "%s is not supported by this FMU", fn);
  return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
  (void)s;
  return unsupported(c, "fmi2GetFMUstate");
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
  (void)s;
  return unsupported(c, "fmi2SetFMUstate");
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
  (void)s;
  return unsupported(c, "fmi2FreeFMUstate");
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
  (void)s;
  (void)n;
  return unsupported(c, "fmi2SerializedFMUstateSize");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
  (void)s;
  (void)b;
  (void)n;
  return unsupported(c, "fmi2SerializeFMUstate");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n,
                                   fmi2FMUstate *s) {
  (void)b;
  (void)n;
  (void)s;
  return unsupported(c, "fmi2DeSerializeFMUstate");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                        size_t nu, const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real du[], fmi2Real dz[]) {
  (void)u;
  (void)nu;
  (void)z;
  (void)nz;
  (void)du;
  (void)dz;
  return unsupported(c, "fmi2GetDirectionalDerivative");
}

/* ---- Model Exchange ---------------------------------------------------------------- */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
  fj_fmu_t *inst = checked(c, "fmi2EnterEventMode");
  if (inst == NULL) return fmi2Error;
  inst->phase = PHASE_EVENT;
  return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
  fj_fmu_t *inst = checked(c, "fmi2NewDiscreteStates");
  if (inst == NULL || info == NULL) return fmi2Error;
  memset(info, 0, sizeof *info);
  if (fj_fmu_kind_event(inst, info) != fmi2OK) return fail(inst);
  return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
  fj_fmu_t *inst = checked(c, "fmi2EnterContinuousTimeMode");
  if (inst == NULL) return fmi2Error;
  inst->phase = PHASE_CONTINUOUS;
  return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_set_prior,
                                       fmi2Boolean *enter_event, fmi2Boolean *terminate) {
  fj_fmu_t *inst = checked(c, "fmi2CompletedIntegratorStep");
  (void)no_set_prior;
  if (inst == NULL) return fmi2Error;
  if (enter_event) *enter_event = fmi2False;
  if (terminate) *terminate = fmi2False;
  return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) {
  fj_fmu_t *inst = checked(c, "fmi2SetTime");
  if (inst == NULL) return fmi2Error;
  if (!isfinite(t)) {
    fj_fmu_log_error(inst, "fmi2SetTime: t = %g is not finite", t);
    return fmi2Error;
  }
  inst->time = t;
  return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
  fj_fmu_t *inst = checked(c, "fmi2SetContinuousStates");
  size_t i;
  if (inst == NULL || (nx > 0 && x == NULL)) return fmi2Error;
  if (nx != FJ_FMU_N_STATES) {
    fj_fmu_log_error(inst, "fmi2SetContinuousStates: %u states given; the FMU has %d",
                     (unsigned)nx, FJ_FMU_N_STATES);
    return fmi2Error;
  }
  for (i = 0; i < nx; ++i)
    if (!isfinite(x[i])) {
      fj_fmu_log_error(inst, "fmi2SetContinuousStates: %s = %g is not finite",
                       FJ_FMU_REAL_NAME[FJ_FMU_VR_STATES + i], x[i]);
      return fmi2Error;
    }
  for (i = 0; i < nx; ++i) inst->r[FJ_FMU_VR_STATES + i] = x[i];
  return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
  fj_fmu_t *inst = checked(c, "fmi2GetContinuousStates");
  size_t i;
  if (inst == NULL || nx != FJ_FMU_N_STATES || (nx > 0 && x == NULL)) return fmi2Error;
  for (i = 0; i < nx; ++i) x[i] = inst->r[FJ_FMU_VR_STATES + i];
  return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
  fj_fmu_t *inst = checked(c, "fmi2GetDerivatives");
  size_t i;
  if (inst == NULL || nx != FJ_FMU_N_STATES || (nx > 0 && dx == NULL)) return fmi2Error;
  if (nx == 0) return fmi2OK;
  if (fj_fmu_kind_derivatives(inst) != fmi2OK) return fail(inst);
  if (!fj_fmu_all_finite(inst, FJ_FMU_VR_DERIVATIVES, FJ_FMU_N_STATES, "derivative"))
    return fail(inst);
  for (i = 0; i < nx; ++i) dx[i] = inst->r[FJ_FMU_VR_DERIVATIVES + i];
  return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t nz) {
  (void)z;
  return nz == 0 && c != NULL ? fmi2OK : fmi2Error;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
  size_t i;
  if (c == NULL || nx != FJ_FMU_N_STATES || (nx > 0 && x == NULL)) return fmi2Error;
  for (i = 0; i < nx; ++i) x[i] = 1.0;
  return fmi2OK;
}

/* ---- Co-Simulation ------------------------------------------------------------------ */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t n, const fmi2Integer order[],
                                       const fmi2Real value[]) {
  (void)vr;
  (void)n;
  (void)order;
  (void)value;
  return unsupported(c, "fmi2SetRealInputDerivatives");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t n, const fmi2Integer order[],
                                        fmi2Real value[]) {
  (void)vr;
  (void)n;
  (void)order;
  (void)value;
  return unsupported(c, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set_prior) {
  fj_fmu_t *inst = checked(c, "fmi2DoStep");
  (void)no_set_prior;
  if (inst == NULL) return fmi2Error;
  if (inst->type != fmi2CoSimulation || inst->phase != PHASE_STEP) {
    fj_fmu_log_error(inst, "fmi2DoStep: allowed only in Co-Simulation between "
                     "fmi2ExitInitializationMode and fmi2Terminate (the FMU is %s)",
                     inst->type != fmi2CoSimulation ? "a Model Exchange instance" :
                     inst->phase == PHASE_TERMINATED ? "terminated" :
                     inst->phase == PHASE_INSTANTIATED ? "not initialized" :
                     inst->phase == PHASE_INIT ? "in initialization mode" : "not stepping");
    return fmi2Error;
  }
  if (!(h > 0.0) || !isfinite(h) || !isfinite(t)) {
    fj_fmu_log_error(inst, "fmi2DoStep: communication step %g at t = %g: allowed h > 0", h, t);
    return fmi2Error;
  }
  if (fabs(t - inst->time) > 1e-9 * (1.0 + fabs(t))) {
    fj_fmu_log_error(inst, "fmi2DoStep: t = %g but the FMU is at %g", t, inst->time);
    return fmi2Error;
  }
  if (fj_fmu_kind_do_step(inst, t, h) != fmi2OK) return fail(inst);
  inst->time = t + h;
  return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep"); }

static fmi2Status no_status(fmi2Component c) {
  return unsupported(c, "fmi2Get*Status");
}
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) {
  (void)s;
  (void)v;
  return no_status(c);
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
  (void)s;
  (void)v;
  return no_status(c);
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) {
  (void)s;
  (void)v;
  return no_status(c);
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
  (void)s;
  (void)v;
  return no_status(c);
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) {
  (void)s;
  (void)v;
  return no_status(c);
}
