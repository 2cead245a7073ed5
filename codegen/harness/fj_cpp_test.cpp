// The C++17 wrapper (fj_controller.hpp) against the C API it wraps: the same torques and
// statuses step for step, the statuses as fj::Status, a refused init as fj::Error.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "fj_controller.hpp"
extern "C" {
#include "fj_harness.h"
}

static int passed = 0, failed = 0;

static void check(bool ok, const char *what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    std::printf("FAIL: %s\n", what);
  }
}

static void start(fj::State &x, fj::Command &um, fj_measurement_t &m) {
  std::copy(FJ_X0_PLANT, FJ_X0_PLANT + FJ_N_X, x.begin());
  std::copy(FJ_SQUARE_SEGMENTS[0], FJ_SQUARE_SEGMENTS[0] + 4, um.begin());
  std::copy(x.begin(), x.end(), m.x);
  std::copy(um.begin(), um.end(), m.um);
}

template <class Cpp, class CParams, class CState, class Defaults, class Init, class Step>
static void same_as_c(const char *law, Defaults defaults, Init init, Step step) {
  Cpp cpp;
  CParams p;
  defaults(&p);
  static CState c;
  check(init(&c, &p) == FJ_OK, law);
  fj::State x;
  fj::Command um;
  fj_measurement_t m;
  start(x, um, m);
  bool same = true;
  for (int k = 0; k < 2000; ++k) {
    fj::Torque tau{};
    fj_real tc[FJ_N_LINKS];
    const fj::Status s = cpp.step(static_cast<fj::Real>(1e-3), x, um, tau);
    const fj_status_t sc = step(&c, static_cast<fj_real>(1e-3), &m, tc);
    same = same && static_cast<int>(s) == static_cast<int>(sc) && s == fj::Status::Ok;
    for (int j = 0; j < FJ_N_LINKS; ++j) same = same && tau[j] == tc[j];
  }
  check(same, "2000 steps: the same status and torques, bit for bit");
  fj::Torque tau{};
  check(cpp.step(static_cast<fj::Real>(-1.0), x, um, tau) == fj::Status::BadDt,
        "a negative dt is fj::Status::BadDt");
  fj::State bad = x;
  bad[0] = static_cast<fj::Real>(NAN);
  check(cpp.step(static_cast<fj::Real>(1e-3), bad, um, tau) == fj::Status::NonfiniteInput,
        "a NaN state is fj::Status::NonfiniteInput");
  check(std::string(fj::name(fj::Status::BadDt)) ==
            fj_status_name(static_cast<fj_status_t>(FJ_ERR_BAD_DT)),
        "fj::name is fj_status_name");
}

template <class Cpp>
static void refused_init(const char *law) {
  typename Cpp::Params p = Cpp::default_params();
  p.r[0] = static_cast<fj::Real>(-1.0);  // a negative natural frequency
  try {
    Cpp cpp(p);
    check(false, law);
  } catch (const fj::Error &e) {
    check(e.status() == fj::Status::BadParams, "a refused init throws BadParams");
    check(std::string(e.what()).find("_init") != std::string::npos, "its message names init");
  }
}

int main() {
  same_as_c<fj::MsacController, fj_msac_params_t, fj_msac_t>(
      "msac init", fj_msac_default_params, fj_msac_init, fj_msac_step);
  same_as_c<fj::NonadaptiveController, fj_nonadaptive_params_t, fj_nonadaptive_t>(
      "nonadaptive init", fj_nonadaptive_default_params, fj_nonadaptive_init,
      fj_nonadaptive_step);
  refused_init<fj::MsacController>("msac refused");
  refused_init<fj::NonadaptiveController>("nonadaptive refused");
#ifdef FJ_HAS_CONTROLLER_SLI  /* a law of two links in double precision */
  same_as_c<fj::SliController, fj_sli_params_t, fj_sli_t>("sli init", fj_sli_default_params,
                                                          fj_sli_init, fj_sli_step);
  refused_init<fj::SliController>("sli refused");
#endif
  std::printf("%d passed, %d failed\n", passed, failed);
  return failed != 0;
}
