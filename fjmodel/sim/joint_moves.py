"""Joint-space moves for a robot: minimum-jerk segments between waypoints, with dwells,
and paths sampled in joint space (``SampledJointTrajectory``: the task-space lines and
circles of ``sim.task_paths``).

Every segment is a quintic Hermite polynomial between its ends' (q, q̇, q̈): a move
between waypoints has zero rate and acceleration at both (minimum jerk), a sampled path
the rates and accelerations of its samples.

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

__all__ = ["JointTrajectory", "SampledJointTrajectory", "read_joint_trajectory", "hold"]

_DURATION = Range(0, 1e5, low_open=True, unit="s")
_DWELL = Range(0, 1e5, unit="s")


class _JointPath:
    """What both joint paths answer from their ``segments()``, ``start`` and ``final``."""

    @property
    def n_joints(self) -> int:
        return len(self.start)

    @property
    def duration(self) -> float:
        return self.segments()[-1][1]

    def command(self, t) -> tuple[np.ndarray, np.ndarray]:
        """(q_d, q̇_d) at the time t [s] (held at the end)."""
        for t0, t1, c in self.segments():
            if t <= t1:
                break
        n = self.n_joints
        tau = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
        h, dh, _ = _hermite(tau, t1 - t0)
        blocks = [c[i * n:(i + 1) * n] for i in range(6)]
        return (sum(hi * b for hi, b in zip(h, blocks)),
                sum(di * b for di, b in zip(dh, blocks)))


@dataclass(frozen=True)
class JointTrajectory(_JointPath):
    """Minimum-jerk joint moves through waypoints, with dwells.

    Parameters
    ----------
    waypoints : array_like
        (k, n) angles [rad].
    durations : sequence of float
        The k − 1 moves' times [s].
    dwells : sequence of float, optional
        The k rests [s] (default none).
    name : str, optional
        Shown in reports.
    """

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

    def segments(self) -> list[tuple[float, float, np.ndarray]]:
        """(t0, t1, [q_a, q_b, q̇_a, q̇_b, q̈_a, q̈_b]) of each move and dwell, in time
        order (rates and accelerations zero: minimum jerk)."""
        out, t = [], 0.0
        w = np.array(self.waypoints)
        z = np.zeros(4 * w.shape[1])
        for i in range(len(w)):
            if i:
                out.append((t, t + self.durations[i - 1], np.concatenate([w[i - 1], w[i], z])))
                t += self.durations[i - 1]
            if self.dwells[i]:
                out.append((t, t + self.dwells[i], np.concatenate([w[i], w[i], z])))
                t += self.dwells[i]
        return out

    @property
    def start(self) -> np.ndarray:
        return np.array(self.waypoints[0])

    @property
    def final(self) -> np.ndarray:
        return np.array(self.waypoints[-1])



@dataclass(frozen=True)
class SampledJointTrajectory(_JointPath):
    """A joint path through samples (t_k, q_k, q̇_k, q̈_k), quintic between them."""

    t: tuple
    q: tuple
    dq: tuple
    ddq: tuple
    name: str = "sampled joint path"

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        arrays = [np.atleast_2d(np.asarray(getattr(self, k), dtype=float))
                  for k in ("q", "dq", "ddq")]
        if t.ndim != 1 or len(t) < 2 or t[0] != 0.0 or np.any(np.diff(t) <= 0):
            raise ValueError(f"{self.name}: sample times must rise from t = 0 (two at least)")
        if any(a.shape != (len(t), arrays[0].shape[1]) or not np.all(np.isfinite(a))
               for a in arrays):
            raise ValueError(f"{self.name}: q, dq, ddq need one finite row per sample")
        object.__setattr__(self, "t", tuple(t))
        for k, a in zip(("q", "dq", "ddq"), arrays):
            object.__setattr__(self, k, tuple(map(tuple, a)))

    @property
    def start(self) -> np.ndarray:
        return np.array(self.q[0])

    @property
    def final(self) -> np.ndarray:
        return np.array(self.q[-1])

    def segments(self) -> list[tuple[float, float, np.ndarray]]:
        q, dq, ddq = (np.array(v) for v in (self.q, self.dq, self.ddq))
        return [(self.t[k], self.t[k + 1], np.concatenate([q[k], q[k + 1], dq[k], dq[k + 1],
                                                           ddq[k], ddq[k + 1]]))
                for k in range(len(self.t) - 1)]


def _hermite(tau, T):
    """The quintic Hermite weights of (q_a, q_b, q̇_a, q̇_b, q̈_a, q̈_b) at τ ∈ [0, 1] for a
    segment of T seconds, and their first and second time derivatives (numpy floats or
    CasADi)."""
    t2, t3, t4, t5 = tau ** 2, tau ** 3, tau ** 4, tau ** 5
    h = (1 - 10 * t3 + 15 * t4 - 6 * t5, 10 * t3 - 15 * t4 + 6 * t5,
         T * (tau - 6 * t3 + 8 * t4 - 3 * t5), T * (-4 * t3 + 7 * t4 - 3 * t5),
         T ** 2 * 0.5 * (t2 - 3 * t3 + 3 * t4 - t5), T ** 2 * 0.5 * (t3 - 2 * t4 + t5))
    dh = ((-30 * t2 + 60 * t3 - 30 * t4) / T, (30 * t2 - 60 * t3 + 30 * t4) / T,
          1 - 18 * t2 + 32 * t3 - 15 * t4, -12 * t2 + 28 * t3 - 15 * t4,
          T * 0.5 * (2 * tau - 9 * t2 + 12 * t3 - 5 * t4), T * 0.5 * (3 * t2 - 8 * t3 + 5 * t4))
    ddh = ((-60 * tau + 180 * t2 - 120 * t3) / T ** 2, (60 * tau - 180 * t2 + 120 * t3) / T ** 2,
           (-36 * tau + 96 * t2 - 60 * t3) / T, (-24 * tau + 84 * t2 - 60 * t3) / T,
           0.5 * (2 - 18 * tau + 36 * t2 - 20 * t3), 0.5 * (6 * tau - 24 * t2 + 20 * t3))
    return h, dh, ddh


def segment_command(c, n: int, t0, T, t):
    """The command (q_d, q̇_d, q̈_d) of one segment (``c`` its six blocks of n) as CasADi
    expressions of t: the Hermite weights' own derivatives at the clipped τ (the
    derivative of the clip itself is ambiguous at the segment's ends, where a sampled
    path's rate is not zero: CasADi's gave q̇_d = 0 there)."""
    tau = ca.fmin(ca.fmax((t - t0) / T, 0), 1)
    h, dh, ddh = _hermite(tau, T)
    blocks = [c[i * n:(i + 1) * n] for i in range(6)]
    return tuple(sum(w[i] * blocks[i] for i in range(6)) for w in (h, dh, ddh))


def hold(q, seconds: float) -> JointTrajectory:
    """Rest at q for ``seconds``."""
    return JointTrajectory((tuple(q),), (), (seconds,), name="hold")


def read_joint_trajectory(file, n_joints: int | None = None) -> JointTrajectory:
    """A ``JointTrajectory`` from a waypoints file (module docstring).

    Parameters
    ----------
    file : str or pathlib.Path
        The TOML file.
    n_joints : int, optional
        Every ``q`` must have that many angles.

    Returns
    -------
    JointTrajectory
    """
    from ..schema import Reader
    file = input_path(file, "read_joint_trajectory")
    data = read_toml(file)
    where = str(file)
    r = Reader(where)
    r.table("", data)
    r.keys("", data, ("schema", "waypoints"))
    pts = r.array(data, "waypoints", "at least one, with q = [...] [rad]")
    qs, durations, dwells = [], [], []
    for i, p in enumerate(pts):
        at = f"waypoints[{i}]"
        # the first waypoint is the start: it has no move (no duration) to it
        r.keys(at, p, ("q", "dwell") if i == 0 else ("q", "duration", "dwell"))
        r.required(at, p, ("q", "duration") if i else ("q",),
                   lambda key: "angles [rad]" if key == "q" else "the move to it [s]")
        n = n_joints if n_joints is not None else len(np.atleast_1d(p["q"]))
        qs.append(tuple(vector(p["q"], n, f"{where}: {at}.q")))
        if i:
            durations.append(r.number(at, "duration", p["duration"], _ANY))
        dwells.append(r.number(at, "dwell", p.get("dwell", 0.0), _ANY))
    return JointTrajectory(tuple(qs), tuple(durations), tuple(dwells), name=where)


#: a duration or dwell: a number (JointTrajectory checks its range)
_ANY = Range()
