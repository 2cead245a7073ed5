"""A spatial robot's plant and closed loop linearized at rest (``fjm stability --urdf``).

At q0 the plant rests with its springs holding gravity (``model.rest_state``); under a
joint-space law holding the command at q0 the closed loop (``sim.robot_run``: plant,
reference model, law state) is at equilibrium there. Both are linearized by CasADi's
Jacobians of the derived equations: the plant ẋ = A_p δx (the holding torque fixed), the
closed loop Ẋ = A δX + B δq_d (the held command as input), y = δq. The plant's elastic
modes are its poles with a non-zero imaginary part; the closed loop is stable when every
pole has a negative real part, except an adaptation without leakage (Slotine–Li's θ̂,
which any constant θ̂ leaves at rest): those poles are zero, and reported as marginal.

Examples
--------
>>> import fjmodel as fj
>>> from fjmodel.core.urdf import example_urdf
>>> from fjmodel.core.chain import Drive
>>> r = fj.load_robot(example_urdf("ur5")).with_drives((Drive(5000.0, 1e-4, 100.0),) * 6)
>>> m = fj.build_model("linear", r)
>>> q0 = [0.0, -1.0, 1.0, 0.0, 0.5, 0.0]
>>> lin = linearize_robot(m, fj.joint_gains(m, "nonadaptive", q0), q0)
>>> lin.summary()["stable"]
True
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..control.robot_laws import law_initial_state, law_state_size, reference_start
from ..core.choices import vector
from .robot_run import _loop

__all__ = ["RobotLinearization", "linearize_robot", "MARGINAL"]

#: a pole within this of the imaginary axis [1/s] is marginal
MARGINAL = 1e-7


@dataclass(frozen=True)
class RobotLinearization:
    """The plant's A_p and the closed loop's (A, B, C) at rest in q0 (module docstring)."""

    q0: np.ndarray
    A_plant: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    #: |f(X0)|: how far the linearization point is from an equilibrium
    residual: float
    law: str
    n_law_state: int
    #: the lowest elastic mode of the springs against links and rotors [rad/s]
    resonance: float
    #: "adapting" (the law's state a state of the loop) or "frozen at ..." (constants)
    law_state: str

    def plant_poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.A_plant)

    def poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    def summary(self) -> dict:
        """The lowest joint resonance [rad/s] (the springs against links and rotors), the
        plant's slowest oscillation with the holding torque fixed (gravity's pendulum
        modes included) and its damping ratio, the closed loop's largest real part [1/s]
        (marginal poles apart), their count, and the verdict."""
        p = self.plant_poles()
        osc = p[np.abs(p.imag) > 1e-6]
        w = np.abs(osc)
        k = int(np.argmin(w)) if w.size else None
        cl = self.poles()
        marginal = np.abs(cl.real) <= MARGINAL
        rest = cl[~marginal]
        return {"q0": self.q0.tolist(), "law": self.law, "law_state": self.law_state,
                "lowest_joint_resonance_rad_s": self.resonance,
                "plant_slowest_oscillation_rad_s": float(w[k]) if k is not None else None,
                "its_damping_ratio": float(-osc[k].real / w[k]) if k is not None else None,
                "closed_loop_max_real": float(rest.real.max()) if rest.size else 0.0,
                "marginal_poles": int(marginal.sum()),
                "stable": bool(rest.size == 0 or rest.real.max() < 0),
                "equilibrium_residual": self.residual}

    def to_control(self):
        """The closed loop as a python-control ``StateSpace`` (δq_d in, δq out)."""
        import control
        return control.ss(self.A, self.B, self.C, np.zeros((self.C.shape[0], self.B.shape[1])))


def linearize_robot(model, gains, q0, frozen_law_state=None) -> RobotLinearization:
    """The plant and the closed loop under ``gains`` linearized at rest in ``q0``.

    Parameters
    ----------
    model : SpatialModel
        A flexible model of the robot (``build_model("linear" | "nonlinear", robot)``).
    gains : JointNonadaptiveSettings, JointMsacSettings or JointSliSettings
        The joint-space law.
    q0 : array-like
        The configuration [rad].
    frozen_law_state : array-like, optional
        The law's state held constant (MSAC's integral gains [K_Ip, K_Id], as the
        planar constant-gain maps do): MSAC's proportional gains Γ e² vanish at rest, so
        with K_I = 0 its linearization there has no stiffness at all.

    Returns
    -------
    RobotLinearization
        ``summary()``, ``poles()``, ``plant_poles()``, ``to_control()``.
    """
    from ..core.spatial import SpatialModel
    if not isinstance(model, SpatialModel) or not model.flexible:
        raise ValueError("linearize_robot: a flexible model of a robot (build_model("
                         "'linear' | 'nonlinear', robot))")
    n = model.n_links
    q0 = vector(q0, n, "linearize_robot: q0")
    ode, _, nX = _loop(model, gains)
    x0 = model.rest_state(q0)
    X0 = np.concatenate([x0, reference_start(model, gains, q0),
                         law_initial_state(model, gains)])
    X, t, u = ca.SX.sym("X", nX), ca.SX.sym("t"), ca.SX.sym("u", n)
    c = ca.vertcat(u, u, ca.SX.zeros(4 * n), 0, 1)            # the command held at u
    f = ode(X, t, c, model.p)
    lin = ca.Function("lin", [X, t, u], [f, ca.jacobian(f, X), ca.jacobian(f, u)])
    nz = law_state_size(model, gains)
    state = "adapting"
    if frozen_law_state is not None:
        z = vector(frozen_law_state, nz, "linearize_robot: frozen_law_state")
        X0[nX - nz:] = z
        state = "frozen"
    f0, A, B = (np.asarray(v) for v in lin(X0, 0.0, q0))
    if frozen_law_state is not None:         # the law's state a constant: out of the loop
        A, B, f0 = A[:nX - nz, :nX - nz], B[:nX - nz], f0[:nX - nz]
        nX -= nz
    nx = model.state.size
    tau = ca.SX.sym("tau", n)
    xs = ca.SX.sym("x", nx)
    fd = model.functions["forward_dynamics"](xs, tau, model.p)
    Ap = np.asarray(ca.Function("ap", [xs, tau], [ca.jacobian(fd, xs)])(
        x0, model.gravity(q0)))
    C = np.zeros((n, nX))
    C[:, :n] = np.eye(n)
    from ..control.joint_space import _lowest_resonance
    return RobotLinearization(q0, Ap, A, B, C, float(np.abs(f0).max()), gains.law, nz,
                              _lowest_resonance(model, q0), state)
