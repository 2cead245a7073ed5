"""A spatial robot's rigid dynamics linear in its inertial parameters: the regressor
Y(q, q̇, v, a) and its base parameters, derived from the bodies' energies.

The rigid arm with the rotors locked (their reflected inertia N² J_m on each joint,
Pinocchio's ``armature``), in the form Slotine–Li adaptation needs,

    M(q) a + C(q, q̇) v + G(q) = Y(q, q̇, v, a) θ,

with C the Christoffel form (so that v = q̇, a = q̈ gives the inverse dynamics),

    C(q, q̇) v = ½ [∂(M v)/∂q q̇ + ∂(M q̇)/∂q v − ∂(q̇ᵀ M v)/∂q],

each term a directional derivative (AD) of M from ∂²T/∂q̇². θ holds the 10 standard
parameters of each body (``spatial._STANDARD``: m, m c, the inertia about the body's
origin; Pinocchio's order, so Y equals ``pinocchio.computeJointTorqueRegressor``), then
one armature per joint. The energy is linear in them, so Y = ∂τ/∂θ (a CasADi Jacobian)
holds exactly and does not depend on θ. Unlike the planar regressor (``core.regressor``,
whose links keep their centres of mass on the link axis), any body is allowed: a centre of
mass anywhere, a full inertia tensor.

Base parameters (Gautier's numerical method, 1990): Y is evaluated at random states and
stacked; the columns are taken in θ's order (body 1 first, armature last), a column that
is zero is dropped, one that is a combination of columns kept before it is regrouped into
them (θ_base = θ_kept + K θ_dropped, K fitted by least squares on the stacked samples),
the rest are the base parameters. Link-side friction is not in θ: Makkar's law (eq. 14)
is not linear in its shape parameters.

Examples
--------
>>> from fjmodel.core.urdf import example_urdf, load_robot
>>> base = base_regressor(load_robot(example_urdf("ur5")))
>>> base.n_base, len(base.names)
(40, 40)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from .chain import Robot
from .choices import vector
from .spatial import _STANDARD, _chain, pack_parameters, parameter_names

__all__ = ["BaseRegressor", "base_regressor", "standard_names"]

#: samples stacked per identified column (Gautier: well more rows than columns)
SAMPLES_PER_COLUMN = 3
#: a column below this, relative to the largest, moves nothing (a URDF's rpy of 1.5708
#: rad leaves entries of 1e-12), and one whose residual, relative to its norm, is below
#: it is a combination of those kept before it
NEGLIGIBLE = 1e-9


def standard_names(robot: Robot) -> tuple[str, ...]:
    """θ's names: each body's standard parameters, then each joint's armature."""
    n = robot.n_joints
    return tuple([f"{s}_{i + 1}" for i in range(n) for s in _STANDARD] +
                 [f"armature_{i + 1}" for i in range(n)])


def standard_values(robot: Robot) -> np.ndarray:
    """θ of the robot: its bodies' standard parameters, and N² J_m of each drive (0
    without drives)."""
    n = robot.n_joints
    p = pack_parameters(robot)
    arm = np.array([d.gear_ratio ** 2 * d.rotor_inertia for d in robot.drives]) \
        if robot.drives is not None else np.zeros(n)
    return np.concatenate([p[:10 * n], arm])


def _regressor_function(robot: Robot) -> ca.Function:
    """Y(q, q̇, v, a, p): (n, 11 n), exact in θ (module docstring)."""
    n = robot.n_joints
    names = parameter_names(robot)
    P = ca.vertcat(*[ca.SX.sym(s) for s in names])
    q, dq, v, a = (ca.SX.sym(s, n) for s in ("q", "dq", "v", "a"))
    armature = ca.SX.sym("armature", n)
    kin = _chain(robot, q, dq, P)
    M = ca.hessian(kin.T, dq)[0] + ca.diag(armature)
    Mv, Mdq = ca.mtimes(M, v), ca.mtimes(M, dq)
    Cv = 0.5 * (ca.jtimes(Mv, q, dq) + ca.jtimes(Mdq, q, v) -
                ca.gradient(ca.dot(dq, Mv), q))
    tau = ca.mtimes(M, a) + Cv + ca.gradient(kin.U, q)
    theta = ca.vertcat(P[:10 * n], armature)
    Y = ca.jacobian(tau, theta)
    # Y does not depend on θ: its symbols set to zero leave the structure alone
    Y = ca.substitute(Y, theta, ca.DM.zeros(theta.shape[0]))
    return ca.Function(f"regressor_{n}", [q, dq, v, a, P], [Y],
                       ["q", "dq", "v", "a", "p"], ["Y"], {"cse": True})


@dataclass(frozen=True, eq=False)
class BaseRegressor:
    """A robot's base parameters and their regressor (module docstring)."""

    robot: Robot
    #: the base parameters' names: the kept standard parameters (each regrouping the
    #: dropped ones it carries)
    names: tuple[str, ...]
    #: the robot's base parameters
    theta: np.ndarray
    #: the standard parameters kept (indices into ``standard_names``)
    kept: tuple[int, ...]
    #: θ_base = θ[kept] + K θ[dropped] (dropped: the columns that are combinations)
    K: np.ndarray
    dropped: tuple[int, ...]
    function: ca.Function

    @property
    def n_base(self) -> int:
        return len(self.kept)

    def full(self, q, dq, v, a) -> np.ndarray:
        """Y(q, q̇, v, a) of every standard parameter (n × 11 n)."""
        n = self.robot.n_joints
        args = [vector(x, n, s) for x, s in ((q, "q"), (dq, "dq"), (v, "v"), (a, "a"))]
        return np.asarray(self.function(*args, pack_parameters(self.robot)))

    def regressor(self, q, dq, v, a) -> np.ndarray:
        """Y_base(q, q̇, v, a): n × n_base, with Y_base θ = M a + C(q, q̇) v + G."""
        return self.full(q, dq, v, a)[:, list(self.kept)]

    def torque(self, q, dq, v, a) -> np.ndarray:
        """Y_base θ: M(q) a + C(q, q̇) v + G(q) of the robot."""
        return self.regressor(q, dq, v, a) @ self.theta

    def base_values(self, theta_standard) -> np.ndarray:
        """The base parameters of another set of standard parameters (same kinematics)."""
        t = vector(theta_standard, len(standard_names(self.robot)), "theta_standard")
        return t[list(self.kept)] + self.K @ t[list(self.dropped)]


def _samples(robot: Robot, count: int, seed: int) -> list[np.ndarray]:
    """``count`` random (q, q̇, v, a), each (count, n)."""
    rng = np.random.default_rng(seed)
    n = robot.n_joints
    return [rng.uniform(-np.pi, np.pi, (count, n)), *(rng.uniform(-2, 2, (count, n))
                                                      for _ in range(3))]


@lru_cache(maxsize=16)
def _structure(robot: Robot, seed: int) -> tuple:
    f = _regressor_function(robot)
    n, cols = robot.n_joints, 11 * robot.n_joints
    count = max(20, SAMPLES_PER_COLUMN * cols // n)
    Q, DQ, V, A = _samples(robot, count, seed)
    p = pack_parameters(robot)
    W = np.asarray(f.map(count)(Q.T, DQ.T, V.T, A.T, np.tile(p[:, None], (1, count))))
    W = W.reshape(n, count, cols).transpose(1, 0, 2).reshape(count * n, cols)
    scale = max(np.linalg.norm(W, axis=0).max(), 1e-300)
    kept, dropped, basis = [], [], np.zeros((W.shape[0], 0))
    for j in range(cols):
        w = W[:, j]
        norm = np.linalg.norm(w)
        if norm <= NEGLIGIBLE * scale:
            continue                                       # moves nothing: no parameter
        r = w - basis @ (basis.T @ w)
        r = r - basis @ (basis.T @ r)                      # Gram-Schmidt, twice
        if np.linalg.norm(r) <= NEGLIGIBLE * norm:
            dropped.append(j)
        else:
            kept.append(j)
            basis = np.column_stack([basis, r / np.linalg.norm(r)])
    K = np.linalg.lstsq(W[:, kept], W[:, dropped], rcond=None)[0] if dropped else \
        np.zeros((len(kept), 0))
    return f, tuple(kept), tuple(dropped), K


def base_regressor(robot: Robot, seed: int = 0) -> BaseRegressor:
    """The base parameters of ``robot`` (a ``Robot``: ``load_robot(urdf)`` or
    ``robot_from_arm(params)``) and their regressor; numpy in, numpy out.

    Parameters
    ----------
    robot : Robot
        The mechanism; its drives (if any) give the armature N² J_m of each joint.
    seed : int
        The random states the structure is identified at.

    Returns
    -------
    BaseRegressor
        ``n_base``, ``names``, ``theta`` (the robot's base parameters) and
        ``regressor(q, dq, v, a)``.
    """
    if not isinstance(robot, Robot):
        raise ValueError(f"robot must be a Robot (load_robot(urdf)); got "
                         f"{type(robot).__name__}")
    f, kept, dropped, K = _structure(robot, int(seed))
    names = standard_names(robot)
    theta_all = standard_values(robot)
    theta = theta_all[list(kept)] + K @ theta_all[list(dropped)]
    return BaseRegressor(robot, tuple(names[j] for j in kept), theta, kept, K, dropped, f)
