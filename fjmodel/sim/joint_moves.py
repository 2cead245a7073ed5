"""Joint-space moves for a robot: minimum-jerk segments between waypoints, with dwells.

Between waypoints q_a and q_b in T seconds, q_d(t) = q_a + (q_b − q_a) s(τ), τ = t / T,
s = 10 τ³ − 15 τ⁴ + 6 τ⁵ (zero rate and acceleration at both ends); a dwell holds q_b.
A waypoints file (TOML, schema 1) lists ``[[waypoints]]`` with ``q = [...]`` [rad] (one
angle per movable joint), each after the first with ``duration`` [s] (the move to it),
and any with ``dwell`` [s] (the hold once there).

Examples
--------
>>> m = JointTrajectory(((0.0, 0.0), (1.0, -1.0)), (2.0,), (0.0, 1.0))
>>> m.duration, m.command(1.0)[0].tolist()
(3.0, [0.5, -0.5])
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..core.choices import Range, vector
from ..files import input_path, read_toml

__all__ = ["JointTrajectory", "read_joint_trajectory", "hold"]

_DURATION = Range(0, 1e5, low_open=True, unit="s")
_DWELL = Range(0, 1e5, unit="s")


@dataclass(frozen=True)
class JointTrajectory:
    """Waypoints (k × n) [rad], the k − 1 move durations [s] and the k dwells [s]."""

    waypoints: tuple
    durations: tuple
    dwells: tuple = ()
    name: str = "joint moves"

    def __post_init__(self) -> None:
        w = np.atleast_2d(np.asarray(self.waypoints, dtype=float))
        if w.ndim != 2 or w.shape[0] < 1 or not np.all(np.isfinite(w)):
            raise ValueError(f"{self.name}: waypoints must be k x n finite angles [rad]")
        k = w.shape[0]
        d = tuple(self.durations)
        if len(d) != k - 1:
            raise ValueError(f"{self.name}: {k} waypoints need {k - 1} durations; got {len(d)}")
        dw = tuple(self.dwells) or (0.0,) * k
        if len(dw) != k:
            raise ValueError(f"{self.name}: {k} waypoints need {k} dwells; got {len(dw)}")
        d = tuple(_DURATION.check(self.name, f"durations[{i}]", x) for i, x in enumerate(d))
        dw = tuple(_DWELL.check(self.name, f"dwells[{i}]", x) for i, x in enumerate(dw))
        if k == 1 and dw[0] == 0:
            raise ValueError(f"{self.name}: one waypoint needs a dwell > 0 (a hold)")
        object.__setattr__(self, "waypoints", tuple(map(tuple, w)))
        object.__setattr__(self, "durations", d)
        object.__setattr__(self, "dwells", dw)

    @property
    def n_joints(self) -> int:
        return len(self.waypoints[0])

    def segments(self) -> list[tuple[float, float, np.ndarray, np.ndarray]]:
        """(t0, t1, q_a, q_b) of each move and dwell, in time order."""
        out, t = [], 0.0
        w = np.array(self.waypoints)
        for i in range(len(w)):
            if i:
                out.append((t, t + self.durations[i - 1], w[i - 1], w[i]))
                t += self.durations[i - 1]
            if self.dwells[i]:
                out.append((t, t + self.dwells[i], w[i], w[i]))
                t += self.dwells[i]
        return out

    @property
    def duration(self) -> float:
        return self.segments()[-1][1]

    def command(self, t) -> tuple[np.ndarray, np.ndarray]:
        """(q_d, q̇_d) at the time t [s] (held at the end)."""
        for t0, t1, a, b in self.segments():
            if t <= t1:
                break
        s, ds, _ = _min_jerk(np.clip((t - t0) / (t1 - t0), 0.0, 1.0), t1 - t0)
        return a + (b - a) * s, (b - a) * ds


def _min_jerk(tau, T):
    """s(τ), ds/dt and d²s/dt² for a move of T seconds (numpy or CasADi)."""
    s = tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)
    ds = 30 * tau ** 2 * (1 - tau) ** 2 / T
    dds = 60 * tau * (1 - tau) * (1 - 2 * tau) / T ** 2
    return s, ds, dds


def segment_command(a, b, t0, T, t):
    """The command (q_d, q̇_d, q̈_d) of one segment as CasADi expressions of t."""
    tau = ca.fmin(ca.fmax((t - t0) / T, 0), 1)
    s, ds, dds = _min_jerk(tau, T)
    return a + (b - a) * s, (b - a) * ds, (b - a) * dds


def hold(q, seconds: float) -> JointTrajectory:
    """Rest at q for ``seconds``."""
    return JointTrajectory((tuple(q),), (), (seconds,), name="hold")


def read_joint_trajectory(file, n_joints: int | None = None) -> JointTrajectory:
    """A ``JointTrajectory`` from a waypoints file (module docstring); with ``n_joints``,
    every ``q`` must have that many angles."""
    file = input_path(file, "read_joint_trajectory")
    data = read_toml(file)
    where = str(file)
    unknown = set(data) - {"schema", "waypoints"}
    if unknown:
        raise ValueError(f"{where}: unknown key {sorted(unknown)[0]!r}; allowed: schema, "
                         "waypoints")
    pts = data.get("waypoints")
    if not isinstance(pts, list) or not pts:
        raise ValueError(f"{where}: at least one [[waypoints]] with q = [...] [rad]")
    qs, durations, dwells = [], [], []
    for i, p in enumerate(pts):
        if not isinstance(p, dict):
            raise ValueError(f"{where}: waypoints[{i}] must be a table")
        bad = set(p) - {"q", "duration", "dwell"}
        if bad:
            raise ValueError(f"{where}: waypoints[{i}]: unknown key {sorted(bad)[0]!r}; "
                             "allowed: q, duration, dwell")
        if "q" not in p:
            raise ValueError(f"{where}: waypoints[{i}]: missing key 'q' (angles [rad])")
        n = n_joints if n_joints is not None else len(np.atleast_1d(p["q"]))
        qs.append(tuple(vector(p["q"], n, f"{where}: waypoints[{i}].q")))
        if i and "duration" not in p:
            raise ValueError(f"{where}: waypoints[{i}]: missing key 'duration' (the move "
                             "to it [s])")
        if not i and "duration" in p:
            raise ValueError(f"{where}: waypoints[0]: unknown key 'duration' (the first "
                             "waypoint is the start)")
        if i:
            durations.append(_number(p["duration"], f"{where}: waypoints[{i}].duration"))
        dwells.append(_number(p.get("dwell", 0.0), f"{where}: waypoints[{i}].dwell"))
    return JointTrajectory(tuple(qs), tuple(durations), tuple(dwells), name=where)


def _number(v, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{what} = {v!r} is not a number")
    return float(v)
