"""The plant alone under a given torque history (no law): ``simulate_plant``.

The torque is held between its samples (zero-order hold, as a sampled controller holds
it) or interpolated linearly; each interval is one cvodes integration of the model's
forward dynamics (BDF, tolerances ``rtol``, ``atol``), all of them in one mapped CasADi
call.

Examples
--------
>>> import numpy as np, fjmodel as fj
>>> m = fj.build_model("linear")
>>> t = np.linspace(0.0, 1.0, 11)
>>> run = simulate_plant(m, m.rest_state([0.0, 0.0]), t, np.zeros((11, 2)))
>>> run.x.shape, float(np.abs(run.x).max())
((11, 8), 0.0)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..core.choices import Choice, Range, vector

__all__ = ["PlantRun", "Hold", "simulate_plant"]

_TOL = Range(0, 0.1, low_open=True)
#: the most torque samples one call takes
MAX_SAMPLES = 1_000_000


class Hold(Choice):
    """How the torque varies between its samples."""

    ZERO_ORDER = "zero_order"
    LINEAR = "linear"
    label = classmethod(lambda cls: "hold")


@dataclass(frozen=True)
class PlantRun:
    """States ``x`` (one row per time ``t``, ``model.state`` order) under torques ``tau``."""

    t: np.ndarray
    x: np.ndarray
    tau: np.ndarray
    state_names: tuple


@lru_cache(maxsize=64)
def _interval(f: ca.Function, rtol: float, atol: float) -> ca.Function:
    """x(1) from x(0) of ẋ = dt f(x, τ0 + s (τ1 − τ0), p) on s ∈ [0, 1] (``f`` the model's
    forward dynamics, planar or spatial)."""
    x, s = ca.SX.sym("x", f.numel_in(0)), ca.SX.sym("s")
    tau0, tau1 = ca.SX.sym("tau0", f.numel_in(1)), ca.SX.sym("tau1", f.numel_in(1))
    dt, p = ca.SX.sym("dt"), ca.SX.sym("p", f.numel_in(2))
    ode = dt * f(x, tau0 + s * (tau1 - tau0), p)
    return ca.integrator("fj_plant_interval", "cvodes",
                         {"x": x, "t": s, "p": ca.vertcat(tau0, tau1, dt, p), "ode": ode},
                         0.0, 1.0, {"abstol": atol, "reltol": rtol, "max_num_steps": 100000})


def simulate_plant(model, x0, t, tau, hold: Hold | str = Hold.ZERO_ORDER,
                   rtol: float = 1e-9, atol: float = 1e-11) -> PlantRun:
    """The plant from ``x0`` under the torque samples ``tau`` (N × n) at the times ``t``
    (N, increasing): the state at every sample time.

    Raises ``ValueError`` (one line, naming the argument) for a bad input, and for a run
    whose state leaves the finite numbers (naming the time)."""
    n = model.n_links
    x0 = vector(x0, model.state.size, f"simulate_plant: x0 {model.state.names}")
    t = np.asarray(t, dtype=float).ravel()
    if t.size < 2 or t.size > MAX_SAMPLES or not np.all(np.isfinite(t)) or \
            np.any(np.diff(t) <= 0):
        raise ValueError(f"simulate_plant: t must be 2 to {MAX_SAMPLES:,} finite, strictly "
                         f"increasing times [s]; got {t.size} of them")
    tau = np.asarray(tau, dtype=float)
    if tau.shape != (t.size, n) or not np.all(np.isfinite(tau)):
        raise ValueError(f"simulate_plant: tau must be {t.size} x {n} finite torques [N·m] "
                         f"(one row per time); got shape {tau.shape}")
    hold = Hold.parse(hold)
    rtol = _TOL.check("simulate_plant", "rtol", rtol)
    atol = _TOL.check("simulate_plant", "atol", atol)
    F = _interval(model.functions["forward_dynamics"], rtol, atol).mapaccum(t.size - 1)
    tau1 = tau[1:] if hold is Hold.LINEAR else tau[:-1]
    P = np.vstack([tau[:-1].T, tau1.T, np.diff(t)[None, :],
                   np.tile(model.p[:, None], (1, t.size - 1))])
    try:
        X = np.asarray(F(x0=x0, p=P)["xf"]).T
    except RuntimeError as err:
        raise ValueError(f"simulate_plant: the integration failed ({str(err)[:120]}): the "
                         "state left the finite numbers or the model is too stiff for the "
                         "tolerances") from None
    X = np.vstack([x0, X])
    bad = ~np.isfinite(X).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(f"simulate_plant: the state is not finite at t = {t[k]:g} s")
    return PlantRun(t, X, tau, tuple(model.state.names))
