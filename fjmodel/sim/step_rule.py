"""The largest step a fixed-step RK4 integration of a model may take.

An explicit step h is stable for a linear mode of eigenvalue λ when |R(hλ)| ≤ 1, with
R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 the RK4 stability function (the real-axis limit is
|hλ| ≤ 2.785, the imaginary one 2.828). The rule linearizes the system (the plant, or the
closed loop with its law and reference model) at rest at points spread over its
operating range (the path's points, at rest, the springs holding the links against
gravity), takes every eigenvalue of every Jacobian, finds for each the largest h with
|R(hλ)| ≤ 1 (bisection), and keeps ``SAFETY`` of the smallest. At rest is where a
smoothed Coulomb friction f = γ4 tanh(γ5 v) is steepest (slope γ4 γ5): its mode λ ≈
−γ4 γ5 / J (−41,700 1/s for a 0.05 N·m motor Coulomb smoothed over 0.1 rad/s on a 1.2e-5
kg·m² rotor) is what makes a 1 ms step unstable on a geared arm.

Choosing the smoothing: γ5 sets how sharp the stick–slip transition is; the mode it adds
is γ4 γ5 / J (for motor friction on the rotor side, J is the rotor's own inertia). Keep
γ5 small enough that γ4 γ5 / J stays below ~2.5 / h for the step h you mean to run (1 ms:
2,500 1/s), or let the fixed-step paths sub-step (what they do), or integrate with the
adaptive ``compiled`` or ``cvodes`` integrators, which choose their own steps.

Examples
--------
>>> import fjmodel as fj
>>> rule = plant_step(fj.build_model("linear"))
>>> rule.h_max > 1e-3, rule.describe().startswith("fastest mode")
(True, True)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..core.linearization import holding_torque

__all__ = ["StepRule", "plant_step", "closed_loop_step", "rk4_stable_step", "SAFETY"]

#: the fraction of the linearization's limit a step may take (the modes move with the
#: state and the adaptive gains between the points the rule samples)
SAFETY = 0.8
#: the rule's answer is never asked below this (a model that needs smaller steps is refused)
MIN_STEP = 1e-7


def _rk4_growth(z: complex) -> float:
    return abs(1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24)


def rk4_stable_step(eigenvalue: complex) -> float:
    """The largest h with |R(hλ)| ≤ 1 for one eigenvalue λ (inf where Re λ ≥ 0 and no h
    is stable: that mode grows in the model itself, or is undamped and marginal).

    >>> round(rk4_stable_step(-1.0), 3), round(rk4_stable_step(1j), 3)
    (2.785, 2.828)
    """
    lam = complex(eigenvalue)
    if abs(lam) == 0 or lam.real > 0:
        return np.inf
    if lam.real == 0:
        return float(2 * np.sqrt(2) / abs(lam))
    lo, hi = 0.0, 4.0 / abs(lam)              # |R| > 1 beyond |hλ| ≈ 2.8 in every direction
    if _rk4_growth(hi * lam) <= 1:
        return hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _rk4_growth(mid * lam) <= 1 + 1e-12:
            lo = mid
        else:
            hi = mid
    return lo


@dataclass(frozen=True)
class StepRule:
    """The rule's answer: ``h_max`` [s] (``SAFETY`` × the stable limit of the fastest
    mode), that mode's eigenvalue [1/s] and the link angles [rad] where it was found."""

    h_max: float
    eigenvalue: complex
    at: tuple

    def describe(self) -> str:
        lam = self.eigenvalue
        text = f"{lam.real:.4g}" + (f" {'+' if lam.imag >= 0 else '-'} {abs(lam.imag):.4g}j"
                                    if abs(lam.imag) > 1e-9 * abs(lam) else "")
        return (f"fastest mode {text} 1/s at rest at q = "
                f"{[round(float(v), 3) for v in self.at]} rad: RK4 is stable for steps up to "
                f"{self.h_max / SAFETY:.3g} s, the rule allows {self.h_max:.3g} s")

    def steps_for(self, duration: float, h_wanted: float) -> int:
        """Steps of at most min(h_wanted, h_max) that cover ``duration``."""
        h = min(h_wanted, self.h_max)
        return max(1, int(np.ceil(duration / h - 1e-9)))

    def check(self, h: float, what: str) -> None:
        """Refuse (``ValueError`` with the step needed) a step beyond the rule."""
        if h > self.h_max * (1 + 1e-12):
            raise ValueError(f"{what} = {h:g} s is beyond RK4's stability for this model "
                             f"({self.describe()}); allowed up to {self.h_max:.3g} s")


def _worst(jacobians, points) -> StepRule:
    best = (np.inf, 0j, points[0])
    for J, q in zip(jacobians, points):
        for lam in np.linalg.eigvals(J):
            h = rk4_stable_step(lam)
            if h < best[0]:
                best = (h, complex(lam), q)
    if not np.isfinite(best[0]):
        return StepRule(np.inf, best[1], tuple(best[2]))
    if SAFETY * best[0] < MIN_STEP:
        raise ValueError(f"the model's fastest mode ({best[1]:.4g} 1/s at q = "
                         f"{np.round(best[2], 3).tolist()} rad) needs RK4 steps below "
                         f"{MIN_STEP:g} s: it is too stiff for a fixed-step integration "
                         "(a stiff friction smoothing or a very light rotor): use the "
                         "compiled or cvodes integrator, or smooth the friction less sharply")
    return StepRule(SAFETY * best[0], best[1], tuple(float(v) for v in best[2]))


def _points(model, path, samples: int, elbow="up") -> list[np.ndarray]:
    """Link configurations spread over the run: the path's points by inverse kinematics,
    or three configurations of the model alone."""
    from .trajectory import path_configurations
    n = model.n_links
    if path is None:
        return [np.zeros(n), np.full(n, 0.5), np.r_[-np.pi / 2, np.zeros(n - 1)]]
    lengths = tuple(link.length for link in model.params.links)
    return list(path_configurations(path, lengths, elbow, samples))


def plant_step(model, path=None, samples: int = 5) -> StepRule:
    """The rule for the plant alone (torque held): ∂ẋ/∂x at rest at ``samples`` points of
    ``path`` (default: three configurations), the holding torque applied."""
    jac = _plant_jacobian(model.symbolic)
    points, jacobians = _points(model, path, samples), []
    for q in points:
        x0 = model.rest_state(q)
        hold = holding_torque(model, x0)
        jacobians.append(np.asarray(jac(x0, hold, model.p)))
    return _worst(jacobians, points)


def robot_plant_step(model, configurations) -> StepRule:
    """The rule for a robot's plant (a ``SpatialModel``), torque held: ∂ẋ/∂x at rest in
    each of ``configurations`` (joint angles [rad]), the springs holding gravity and the
    motors holding the springs."""
    f = model.functions["forward_dynamics"]
    x, tau = ca.SX.sym("x", model.state.size), ca.SX.sym("tau", model.n_links)
    jac = ca.Function("robot_plant_jacobian", [x, tau],
                      [ca.jacobian(f(x, tau, model.p), x)])
    points, jacobians = [np.asarray(q, dtype=float) for q in configurations], []
    for q in points:
        x0 = model.rest_state(q)
        hold = np.asarray(model.gravity(q)).ravel()
        jacobians.append(np.asarray(jac(x0, hold)))
    return _worst(jacobians, points)


@lru_cache(maxsize=None)
def _plant_jacobian(symbolic) -> ca.Function:
    f = symbolic.functions["forward_dynamics"]
    x, tau, p = (ca.SX.sym(n, f.numel_in(i)) for i, n in enumerate(("x", "tau", "p")))
    return ca.Function("fj_plant_jacobian", [x, tau, p], [ca.jacobian(f(x, tau, p), x)])


@lru_cache(maxsize=None)
def _closed_loop_jacobian(cl) -> ca.Function:
    f = cl.ode
    X, s, c, P = (ca.SX.sym(n, f.numel_in(i)) for i, n in enumerate(("X", "s", "c", "P")))
    return ca.Function("fj_closed_loop_jacobian", [X, s, c, P],
                       [ca.jacobian(f(X, s, c, P), X)])


def closed_loop_step(cl, X0: np.ndarray, P: np.ndarray, c: np.ndarray, model, path,
                     elbow="up", samples: int = 5) -> StepRule:
    """The rule for a closed loop (``control.closed_loop``): ∂Ẋ/∂X at its start ``X0`` and
    with the plant at rest at ``samples`` points of ``path`` (the reference and law states
    as at the start), segment coefficients ``c``."""
    jac = _closed_loop_jacobian(cl)
    lay = cl.layout
    points = [X0[:model.n_links]] + _points(model, path, samples, elbow)
    jacobians = []
    for k, q in enumerate(points):
        Xk = X0.copy()
        if k:
            Xk[lay.plant] = model.rest_state(q)
        jacobians.append(np.asarray(jac(Xk, 0.0, c, P)))
    return _worst(jacobians, points)


def run_step(model, path, settings, reference, elbow="up", initial=None,
             samples: int = 5) -> StepRule:
    """The rule for the closed loop of one run (``simulate``'s arguments): its law at its
    starting gains, its reference model, the plant at rest over the path."""
    from ..control.closed_loop import closed_loop
    from .simulate import closed_loop_initial_state
    cl = closed_loop(model.symbolic, settings.law, settings.tracks, reference.form,
                     path.degree)
    X0 = closed_loop_initial_state(model, path, settings, reference, elbow, initial)
    P = np.concatenate([model.p, settings.pack(), reference.pack()])
    c = path.segment_at(0.0).padded(path.degree)
    return closed_loop_step(cl, X0, P, c, model, path, elbow, samples)
