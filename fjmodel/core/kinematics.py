"""Kinematics of a planar serial chain (paper Section IV, eqs. 45–48), derived symbolically.

For link angles ``q`` (each relative to the previous link) the absolute angle of link i is
``θ_i = q_1 + … + q_i`` and the end effector sits at

    Ω(q) = [Σ l_i cos θ_i, Σ l_i sin θ_i]                      eq. (45)

with the analytical Jacobian ``J(q) = ∂Ω/∂q`` (eq. 47) and the task-space output
``y_p = [x_p, y_p, ẋ_p, ẏ_p] = [Ω(q), J(q) q̇]`` (eqs. 46, 48).
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from .choices import Choice
from .params import ArmParameters, ParameterLayout

__all__ = [
    "absolute_angles",
    "forward_kinematics",
    "jacobian",
    "task_output",
    "kinematics_functions",
    "Kinematics",
    "Elbow",
    "inverse_kinematics",
]


def absolute_angles(q: ca.SX) -> list:
    """``[θ_1, …, θ_n]`` with ``θ_i = q_1 + … + q_i``."""
    theta, out = 0, []
    for i in range(q.shape[0]):
        theta = theta + q[i]
        out.append(theta)
    return out


def forward_kinematics(q: ca.SX, lengths: list) -> ca.SX:
    """End-effector position Ω(q), eq. (45); 2×1."""
    theta = absolute_angles(q)
    x = sum(l * ca.cos(t) for l, t in zip(lengths, theta))
    y = sum(l * ca.sin(t) for l, t in zip(lengths, theta))
    return ca.vertcat(x, y)


def jacobian(q: ca.SX, lengths: list) -> ca.SX:
    """Analytical Jacobian J(q) = ∂Ω/∂q, eq. (47); 2×n."""
    return ca.jacobian(forward_kinematics(q, lengths), q)


def task_output(q: ca.SX, dq: ca.SX, lengths: list) -> ca.SX:
    """Task-space output y_p = [x_p, y_p, ẋ_p, ẏ_p], eq. (48); 4×1."""
    return ca.vertcat(forward_kinematics(q, lengths), ca.mtimes(jacobian(q, lengths), dq))


@lru_cache(maxsize=None)
def kinematics_functions(n_links: int) -> dict[str, ca.Function]:
    """Named CasADi Functions of the n-link kinematics, parameters packed as ``p``."""
    layout = ParameterLayout(n_links)
    q = ca.vertcat(*[ca.SX.sym(f"q{i + 1}") for i in range(n_links)])
    dq = ca.vertcat(*[ca.SX.sym(f"dq{i + 1}") for i in range(n_links)])
    p = ca.vertcat(*[ca.SX.sym(name) for name in layout.names])
    lengths = layout.split(p)["l"]
    opts = {"cse": True}
    return {
        "fj_forward_kinematics": ca.Function(
            "fj_forward_kinematics", [q, p], [forward_kinematics(q, lengths)], ["q", "p"],
            ["position"], opts),
        "fj_jacobian": ca.Function(
            "fj_jacobian", [q, p], [jacobian(q, lengths)], ["q", "p"], ["J"], opts),
        "fj_task_output": ca.Function(
            "fj_task_output", [q, dq, p], [task_output(q, dq, lengths)], ["q", "dq", "p"],
            ["y_p"], opts),
    }


class Kinematics:
    """Numeric kinematics of one parameter set (numpy in, numpy out).

    Parameters
    ----------
    params : ArmParameters
        The arm.
    """

    def __init__(self, params: ArmParameters) -> None:
        self.params = params
        self.functions = kinematics_functions(params.n_links)
        self._p = params.pack()

    def position(self, q) -> np.ndarray:
        """Ω(q) [m], eq. (45).

        Parameters
        ----------
        q : array_like
            Link angles [rad].

        Returns
        -------
        numpy.ndarray
            The tip's (x, y) [m].
        """
        return np.asarray(self.functions["fj_forward_kinematics"](q, self._p)).ravel()

    def jacobian(self, q) -> np.ndarray:
        """J(q) [m/rad], eq. (47).

        Parameters
        ----------
        q : array_like
            Link angles [rad].

        Returns
        -------
        numpy.ndarray
            2 × n.
        """
        return np.asarray(self.functions["fj_jacobian"](q, self._p))

    def task_output(self, q, dq) -> np.ndarray:
        """y_p = [x, y, ẋ, ẏ] [m, m/s], eq. (48).

        Parameters
        ----------
        q, dq : array_like
            Link angles [rad] and rates [rad/s].

        Returns
        -------
        numpy.ndarray
            (4,).
        """
        return np.asarray(self.functions["fj_task_output"](q, dq, self._p)).ravel()

    @property
    def reach(self) -> float:
        """Outer reach Σ l_i [m]."""
        return float(sum(link.length for link in self.params.links))


class Elbow(Choice):
    """Which inverse-kinematics branch: ``DOWN`` has q2 < 0 (elbow clockwise of the
    base–tip line), ``UP`` has q2 > 0."""

    UP = "up"
    DOWN = "down"
    label = classmethod(lambda cls: "elbow")


def inverse_kinematics(point, lengths: tuple[float, ...], elbow: Elbow | str) -> np.ndarray:
    """Link angles placing the tip of a planar chain at ``point``.

    Two links: the closed form, the branch ``elbow`` names. More links (a redundant arm:
    a family of solutions), the *equal-bend* solution: every joint after the first bent
    by the same angle b (of the sign ``elbow`` names, up: b > 0), the b smallest in magnitude that
    brings the tip to the point's distance, then q_1 turns the chain onto the point. It
    is deterministic, smooth along a path and far from the singular stretched pose; any
    other configuration is a ``simulate(..., initial=q)`` away.

    Parameters
    ----------
    point : tuple of float
        (x, y) [m] within reach.
    lengths : tuple of float
        The links' lengths [m].
    elbow : Elbow or str
        ``"up"`` or ``"down"``.

    Returns
    -------
    numpy.ndarray
        The link angles [rad].

    Examples
    --------
    >>> inverse_kinematics((9.0, 0.0), (4.5, 4.5), "up").round(6).tolist()
    [0.0, 0.0]
    >>> q = inverse_kinematics((0.8, 0.3), (0.6, 0.45, 0.3), "up")
    >>> q.round(4).tolist()
    [-0.474, 1.1606, 1.1606]
    """
    lengths = tuple(float(v) for v in lengths)
    sign = 1.0 if Elbow.parse(elbow) is Elbow.UP else -1.0
    x, y = (float(v) for v in point)
    if len(lengths) == 1:
        if abs(np.hypot(x, y) - lengths[0]) > 1e-9 * lengths[0]:
            raise ValueError(f"point ({x}, {y}) is out of reach: a one-link arm reaches only "
                             f"the circle of radius {lengths[0]:g} m")
        return np.array([np.arctan2(y, x)])
    if len(lengths) == 2:
        l1, l2 = lengths
        c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
        if not np.isfinite(c2) or abs(c2) > 1 + 1e-12:
            raise ValueError(f"point ({x}, {y}) is out of reach (between {abs(l1 - l2):g} and "
                             f"{l1 + l2:g} m from the base)")
        q2 = np.arccos(np.clip(c2, -1.0, 1.0)) * sign
        q1 = np.arctan2(y, x) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
        return np.array([q1, q2])
    return _equal_bend(x, y, np.asarray(lengths), sign)


def _equal_bend(x: float, y: float, lengths: np.ndarray, sign: float) -> np.ndarray:
    n = len(lengths)
    rho = float(np.hypot(x, y))
    k = np.arange(n)

    def tip(b: float) -> complex:
        return complex(np.sum(lengths * np.exp(1j * k * b)))

    grid = np.linspace(0.0, np.pi, 4097)
    r = np.abs(np.exp(1j * np.outer(grid, k)) @ lengths)
    below = np.nonzero(r <= rho)[0]
    if rho > r[0] * (1 + 1e-12) or below.size == 0:
        raise ValueError(f"point ({x}, {y}) is out of reach of the equal-bend configuration "
                         f"(between {r.min():.4g} and {r[0]:g} m from the base)")
    j = int(below[0])
    if j == 0:
        b = 0.0
    else:
        lo, hi = grid[j - 1], grid[j]
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if abs(tip(mid)) > rho else (lo, mid)
            if hi - lo <= 4e-16 * max(1.0, hi):
                break
        b = 0.5 * (lo + hi)
    q = np.full(n, sign * b)
    q[0] = np.arctan2(y, x) - np.angle(tip(sign * b))
    return q
