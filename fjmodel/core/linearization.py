"""Linearizations of the models: δẋ = A δx + B δu, δy = C δx + D δu about an operating point.

``linearize_plant`` is the open loop (the plant alone): the torque τ in, the link angles
q and the motor angles q_m out (the rigid model: q), about a state (default: at rest in a
configuration, the springs holding the links against gravity, under the torque that
holds it there). The closed loop's is ``control.analysis.linearize``. Both give a
``Linearization``, whose ``to_control()`` is a python-control ``StateSpace``.

Examples
--------
>>> import fjmodel as fj
>>> lin = linearize_plant(fj.build_model("linear"), q=[0.3, 0.5])
>>> lin.A.shape, lin.B.shape, lin.outputs[:3]
((8, 8), (8, 2), ('q1', 'q2', 'qm1'))
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from .choices import vector

__all__ = ["Linearization", "linearize_plant", "holding_torque"]


@dataclass(frozen=True)
class Linearization:
    """δẋ = A δx + B δu, δy = C δx + D δu about one operating point."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]

    @property
    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    @property
    def spectral_abscissa(self) -> float:
        """max Re λ(A) [1/s]: negative means the linearization is exponentially stable."""
        return float(self.eigenvalues.real.max())

    def to_control(self):
        """The python-control ``StateSpace`` (``pip install 'fjmodel[control]'``)."""
        try:
            import control
        except ImportError:
            raise ImportError("to_control() needs python-control: pip install "
                              "'fjmodel[control]'") from None
        return control.ss(self.A, self.B, self.C, self.D, states=list(self.states),
                          inputs=list(self.inputs), outputs=list(self.outputs))


@lru_cache(maxsize=None)
def _jacobians(symbolic) -> ca.Function:
    f = symbolic.functions["forward_dynamics"]
    x, tau, p = (ca.SX.sym(n, f.numel_in(i)) for i, n in enumerate(("x", "tau", "p")))
    xdot = f(x, tau, p)
    return ca.Function(f"{symbolic.name}_plant_jacobians", [x, tau, p],
                       [ca.jacobian(xdot, x), ca.jacobian(xdot, tau), xdot],
                       ["x", "tau", "p"], ["A", "B", "xdot"])


def holding_torque(model, x) -> np.ndarray:
    """The torque [N·m] that keeps a state at rest: the springs' torque on the rotors
    (the rigid model: G(q)); zero without gravity."""
    x = vector(x, model.state.size, f"holding_torque: x {model.state.names}")
    n = model.n_links
    if not model.kind.flexible:
        return model.gravity(x[:n])
    return model.stiffness_torque(x[:n], x[2 * n:3 * n])


def linearize_plant(model, x=None, tau=None, *, q=None) -> Linearization:
    """The plant alone linearized about state ``x`` and torque ``tau``.

    Parameters
    ----------
    model : Model
    x : array-like, optional
        The state (``model.state`` order). Default: at rest in configuration ``q``
        (``Model.rest_state``; q = 0 when neither is given).
    tau : array-like, optional
        The torque [N·m]; default: the one that holds ``x`` at rest (``holding_torque``).
    q : array-like, optional
        Link angles [rad] of the rest state, instead of ``x``.

    Returns
    -------
    Linearization
        Inputs τ; outputs the link angles q and, for a flexible model, the motor angles
        q_m (the motor encoders); ``to_control()`` for python-control.
    """
    n = model.n_links
    if x is not None and q is not None:
        raise ValueError("linearize_plant: give the state x or the rest configuration q, "
                         "not both")
    if x is None:
        x = model.rest_state(np.zeros(n) if q is None else vector(q, n, "linearize_plant: q"))
    x = vector(x, model.state.size, f"linearize_plant: x {model.state.names}")
    tau = holding_torque(model, x) if tau is None else vector(tau, n, "linearize_plant: tau")
    A, B, _ = _jacobians(model.symbolic)(x, tau, model.p)
    lay = model.state
    rows = list(range(n)) + (list(range(2 * n, 3 * n)) if lay.flexible else [])
    C = np.zeros((len(rows), lay.size))
    C[np.arange(len(rows)), rows] = 1.0
    names = lay.names
    return Linearization(np.asarray(A), np.asarray(B), C, np.zeros((len(rows), n)),
                         tuple(names), tuple(f"tau{i + 1}" for i in range(n)),
                         tuple(names[r] for r in rows))
