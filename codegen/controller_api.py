"""The embedded controller API (``fj_controller.h``, ``fj_controller.c``) and the table of
its controllers (``fj_controllers.h``, ``fj_controllers.c``), rendered from the law objects
for every law of the export (``templates/controller/``): a law registered in Python has
its ``fj_<law>_init``/``_step`` in C, in the harness, the FMU and the C++ wrapper, with no
C written by hand.

What a law contributes is read from it: its settings, state and monitor (sizes, names),
its kernel ``fj_<law>_law`` (``Law.functions``), the state's upper bounds
(``Law.state_ceilings``: the projection of MSAC's integral gains), whether its monitor is
bounded (``Law.monitor_bound``: MSAC's K_e), z(0) (``Law.initial_state``). Whether a law
may see the link angles wrapped to [−π, π) is not assumed: ``periodic_in_angles`` checks
the kernel at random states shifted by 2π.

The statuses are one table (``STATUSES``): the C enum, ``fj_status_name`` and the C++
``fj::Status`` are rendered from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fjmodel.control.law import Law

from .registry import ExportConfig, registry
from .render import render

__all__ = ["Status", "STATUSES", "controller_api_files", "api_kernels", "periodic_in_angles"]

#: the reference model's kernels every controller calls (eq. 49: its start, each form's step)
REFERENCE_KERNELS = ("fj_reference_feedforward_rk4_step", "fj_reference_initial_state",
                     "fj_reference_printed_rk4_step", "fj_reference_second_order_rk4_step")


def api_kernels(laws) -> list[str]:
    """The generated kernels the embedded API of ``laws`` calls (what an FMU or a firmware
    compiles beside ``fj_controller.c``)."""
    return sorted([f"fj_{law.name}_law" for law in laws] + list(REFERENCE_KERNELS))


@dataclass(frozen=True)
class Status:
    """One fj_status_t: its C name, code, ``fj_status_name`` text and meaning."""

    c: str
    code: int
    text: str
    doc: str

    @property
    def cpp(self) -> str:
        """Its ``fj::Status`` enumerator (``FJ_ERR_BAD_DT`` -> ``BadDt``)."""
        return "".join(w.capitalize() for w in
                       self.c.removeprefix("FJ_").removeprefix("ERR_").split("_"))


STATUSES = tuple(Status(c, i, text, doc) for i, (c, text, doc) in enumerate((
    ("FJ_OK", "ok", "success"),
    ("FJ_ERR_NULL", "null pointer", "a NULL pointer argument"),
    ("FJ_ERR_BAD_PARAMS", "bad parameters", "parameters non-finite or out of range (init)"),
    ("FJ_ERR_NONFINITE_INPUT", "non-finite input", "a measurement or command entry is NaN "
                                                   "or Inf"),
    ("FJ_ERR_BAD_DT", "bad time step", "dt <= 0, not finite, or beyond the limit"),
    ("FJ_ERR_GAIN_BOUND", "adaptive gain out of bound", "a reported gain left "
                                                        "[-max_gain, max_gain]"),
    ("FJ_ERR_NONFINITE_OUTPUT", "non-finite torque", "the torque or the state came out "
                                                     "NaN or Inf"),
    ("FJ_ERR_WORKSPACE", "kernel work memory too small", "a generated kernel needs more "
                                                         "work memory than reserved"),
    ("FJ_ERR_IMPLAUSIBLE_STATE", "implausible measurement", "|q|, |dq|, or the torsion "
                                                            "beyond its limit"),
    ("FJ_ERR_IMPLAUSIBLE_COMMAND", "implausible command", "the command outside the "
                                                          "workspace or too fast"),
    ("FJ_ERR_TORQUE_BOUND", "torque beyond its limit", "the torque would exceed "
                                                       "limits[FJ_LIMIT_MAX_TORQUE]"),
    ("FJ_ERR_NOT_INITIALIZED", "controller not initialized", "the controller was not "
                                                             "accepted by its init"),
    ("FJ_ERR_PARAMS_CHANGED", "parameters changed after init", "its parameters changed "
                                                               "after init (checksum)"))))

#: random states at which a law's periodicity in the link angles is checked
_SAMPLES = 16


def periodic_in_angles(law: Law, settings, config: ExportConfig) -> bool:
    """True when the law's kernel gives the same torque, monitor and state rate (to 1e-9
    relative) at random states with a link angle q_i shifted by ±2π: it depends on the
    link angles only through sin and cos, so the API may wrap them (the rotor angles are
    never wrapped)."""
    fns = law.functions_for(config.params)
    n = config.n_links
    rng = np.random.default_rng(20)
    g, p = settings.pack(), config.params.pack()
    um = config.square.command(0.0)
    for _ in range(_SAMPLES):
        x = np.concatenate([rng.uniform(-np.pi, np.pi, n), rng.uniform(-1, 1, n),
                            rng.uniform(-np.pi, np.pi, n), rng.uniform(-1, 1, n)])
        z = rng.uniform(0.0, 1.0, len(law.state))
        base = [np.asarray(v).ravel() for v in fns.step(*fns.call_args(x, um, z, g, p))]
        for i in range(n):
            for shift in (2 * np.pi, -2 * np.pi):
                xs = x.copy()
                xs[i] += shift                   # the link angle alone, as the API wraps
                got = [np.asarray(v).ravel() for v in fns.step(*fns.call_args(xs, um, z, g, p))]
                for a, b in zip(base, got):
                    if not np.allclose(a, b, rtol=1e-9, atol=1e-9 * (1 + np.abs(a).max(
                            initial=0.0))):
                        return False
    return True


def _work(config: ExportConfig, kernels) -> dict:
    """The largest work of ``kernels`` (one reservation on the stack of a call): their
    ports; an SX kernel's registers are locals of its generated C, so it needs no iw or w
    (init checks each kernel's own figures against the reservation)."""
    fns = [e.function for e in registry(config) if e.name in kernels]

    def need(f, k):
        return 0 if k in ("iw", "w") and f.is_a("SXFunction") else getattr(f, f"sz_{k}")()
    return {k: max(1, *(need(f, k) for f in fns)) for k in ("arg", "res", "iw", "w")}


def _law_context(settings, config: ExportConfig) -> dict:
    law = settings.law
    up = law.name.upper()
    ceilings = [(i, f"FJ_{up}_G_{bound.upper()}") for i, bound in
                enumerate(law.state_ceilings) if bound is not None]
    return {"name": law.name, "UP": up, "title": law.title, "settings": law.settings,
            "state": law.state, "monitor": law.monitor, "n_z": len(law.state),
            "n_monitor": len(law.monitor), "ranged": bool(law.settings_ranges),
            "kernel": f"fj_{law.name}_law", "ceilings": ceilings,
            "monitor_bound": law.monitor_bound,
            "state_error": "FJ_ERR_GAIN_BOUND" if law.composite and law.composite.integral_gains
            else "FJ_ERR_NONFINITE_OUTPUT",
            "wraps": periodic_in_angles(law, settings, config),
            "work": _work(config, [f"fj_{law.name}_law"]),
            "cls": "".join(w.capitalize() for w in law.name.split("_")) + "Controller"}


def controller_api_files(config: ExportConfig) -> dict[str, str]:
    """The texts of fj_controller.h/.c, fj_controllers.h/.c and fj_controller.hpp for the
    laws of ``config``."""
    laws = [_law_context(s, config) for s in config.settings]
    kernels = api_kernels(config.laws)
    context = {"laws": laws, "statuses": STATUSES, "kernels": kernels,
               "work": _work(config, REFERENCE_KERNELS), "wraps": any(law["wraps"] for law in laws)}
    return {name: render(f"controller/{name}.j2", **context) for name in
            ("fj_controller.h", "fj_controller.c", "fj_controllers.h", "fj_controllers.c",
             "fj_controller.hpp")}
