"""The ideal (reference) model of eq. (49), driven by the command u_m = [x_d, y_d, ẋ_d, ẏ_d].

``second_order`` (default) is the filter eq. (49) means,

    ẍ_m = ω_n² (x_d − x_m) − 2ξω_n ẋ_m   (per axis),

``feedforward`` adds the commanded velocity, ẍ_m = ω_n²(x_d − x_m) + 2ξω_n(ẋ_d − ẋ_m);
``printed`` is eq. (49) as printed, whose A and B are garbled: the position states merely
integrate the desired velocity (ẋ_m = ẋ_d) and the velocity states then see
ω_n²(x_d − x_m) = 0 and decay, so y_m carries the right positions but no velocity.
State and output x_m = y_m = [x_m, y_m, ẋ_m, ẏ_m]; settings r = [ω_n, ξ].
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from .settings import ReferenceForm, ReferenceSettings, ReferenceStart

__all__ = ["reference_matrices", "reference_functions", "reference_initial_state",
           "reference_start_function", "ReferenceModel"]


def reference_matrices(form: ReferenceForm, wn, xi) -> tuple:
    """(A, B) of ẋ_m = A x_m + B u_m, eq. (49) (CasADi SX or numbers)."""
    z, one = 0 * wn, 0 * wn + 1
    w2, d = wn * wn, 2 * xi * wn
    if form is ReferenceForm.SECOND_ORDER:
        A = [[z, z, one, z], [z, z, z, one], [-w2, z, -d, z], [z, -w2, z, -d]]
        B = [[z, z, z, z], [z, z, z, z], [w2, z, z, z], [z, w2, z, z]]
    elif form is ReferenceForm.FEEDFORWARD:
        A = [[z, z, one, z], [z, z, z, one], [-w2, z, -d, z], [z, -w2, z, -d]]
        B = [[z, z, z, z], [z, z, z, z], [w2, z, d, z], [z, w2, z, d]]
    else:
        A = [[z, z, z, z], [z, z, z, z], [-w2, z, -d, z], [z, -w2, z, -d]]
        B = [[z, z, one, z], [z, z, z, one], [w2, z, z, z], [z, w2, z, z]]
    return A, B


@lru_cache(maxsize=None)
def reference_functions(form: ReferenceForm) -> dict[str, ca.Function]:
    """``fj_reference_<form>(xm, um, r) -> xm_dot`` with r = [ω_n, ξ]."""
    xm, um, r = ca.SX.sym("xm", 4), ca.SX.sym("um", 4), ca.SX.sym("r", 2)
    A, B = reference_matrices(form, r[0], r[1])
    xm_dot = ca.vertcat(*[sum(A[i][j] * xm[j] + B[i][j] * um[j] for j in range(4))
                          for i in range(4)])
    name = f"fj_reference_{form.value}"
    return {"reference": ca.Function(name, [xm, um, r], [ca.simplify(xm_dot)],
                                     ["xm", "um", "r"], ["xm_dot"], {"cse": True})}


@lru_cache(maxsize=None)
def reference_start_function() -> ca.Function:
    """``fj_reference_initial_state(um, on_command) -> xm0``: the first command point,
    with the command's velocity when on_command = 1, at rest when 0 (``ReferenceStart``).
    Python and the generated C both start the reference model with it."""
    um, on = ca.SX.sym("um", 4), ca.SX.sym("on_command")
    return ca.Function("fj_reference_initial_state", [um, on],
                       [ca.vertcat(um[0], um[1], on * um[2], on * um[3])],
                       ["um", "on_command"], ["xm0"])


def reference_initial_state(settings: ReferenceSettings, um0) -> np.ndarray:
    """x_m(0): the first command point at rest, or the command itself (``on_command``)."""
    on = float(settings.initial is ReferenceStart.ON_COMMAND)
    um0 = np.asarray(um0, dtype=float)
    return np.array(_reference_start(tuple(um0.ravel().tolist()), on))


@lru_cache(maxsize=64)
def _reference_start(um0: tuple, on: float) -> tuple:
    """``fj_reference_initial_state`` at one command (a sweep's runs share it)."""
    return tuple(np.asarray(reference_start_function()(np.array(um0), on),
                            dtype=float).ravel().tolist())


class ReferenceModel:
    """numpy wrapper of eq. (49) for one ``ReferenceSettings``."""

    def __init__(self, settings: ReferenceSettings = ReferenceSettings()):
        self.settings = settings
        self.function = reference_functions(settings.form)["reference"]

    def derivative(self, xm, um) -> np.ndarray:
        """ẋ_m for state x_m and command u_m."""
        return np.asarray(self.function(xm, um, self.settings.pack()), dtype=float).ravel()

    def initial_state(self, um0) -> np.ndarray:
        return reference_initial_state(self.settings, um0)
