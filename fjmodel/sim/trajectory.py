"""Desired task-space paths u_m(t) = [x_d, y_d, ẋ_d, ẏ_d] (paper Section VI).

The benchmark is the 12.6 × 12.6 m square, 15 s per side (0.84 m/s), counterclockwise,
starting at rest at the lower-right corner. The paper does not say where the square sits:
with the 9 m reach of two 4.5 m links, the only placement that fits is centred on the
base, with corners 6.3·√2 = 8.91 m out (a square placed anywhere else puts a corner
beyond the reach). We use that placement.

Every path here is piecewise linear in time: position and velocity on each segment are
``p0 + v (t − t0)`` and ``v``. The segment boundaries (``breakpoints``) are where the
commanded velocity jumps; the simulator restarts its integrator there, so the jumps are
not smeared. The direction changes (``corner_times``) are what the overshoot metric looks
at. After the last segment the command holds its final point at rest.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..control import limits, presets
from ..core.choices import Range, vector
from ..core.kinematics import Elbow, inverse_kinematics

__all__ = ["Segment", "Path", "square", "circle", "line", "check_workspace",
           "path_configurations", "WORKSPACE_MARGIN", "PAPER_SQUARE_SIDE",
           "PAPER_TIME_PER_SIDE"]

#: the paper's square: side [m] and time per side [s] (0.84 m/s)
PAPER_SQUARE_SIDE = presets.PAPER_SQUARE_SIDE
PAPER_TIME_PER_SIDE = presets.PAPER_TIME_PER_SIDE
#: how close to the reach limit (and to the inner limit |l1 − l2|) a path may come [m]
WORKSPACE_MARGIN = limits.WORKSPACE_MARGIN


@dataclass(frozen=True)
class Segment:
    """Constant-velocity piece: position p0 + v (t − t0) for t in [t0, t1)."""

    t0: float
    t1: float
    p0: tuple[float, float]
    v: tuple[float, float]

    def position(self, t) -> np.ndarray:
        return np.asarray(self.p0) + np.multiply.outer(np.asarray(t) - self.t0,
                                                       np.asarray(self.v))


@dataclass(frozen=True)
class Path:
    """A desired path: segments in time order, then rest at the end point."""

    segments: tuple[Segment, ...]
    name: str = "path"

    @property
    def duration(self) -> float:
        return self.segments[-1].t1

    @property
    def breakpoints(self) -> np.ndarray:
        """Times where the commanded velocity may jump (0, …, duration)."""
        return np.array([s.t0 for s in self.segments] + [self.duration])

    @property
    def corner_times(self) -> np.ndarray:
        """Interior breakpoints where the direction of motion changes."""
        out = []
        for a, b in zip(self.segments[:-1], self.segments[1:]):
            va, vb = np.asarray(a.v), np.asarray(b.v)
            if np.linalg.norm(va) > 0 and np.linalg.norm(vb) > 0 and \
                    abs(np.dot(va, vb) / (np.linalg.norm(va) * np.linalg.norm(vb)) - 1) > 1e-9:
                out.append(b.t0)
        return np.array(out)

    def segment_at(self, t: float) -> Segment:
        """The segment in force at t (the last one holds at rest after the end)."""
        k = int(np.searchsorted(self._starts, t, side="right")) - 1
        return self._hold if k >= len(self.segments) or t >= self.duration else \
            self.segments[max(k, 0)]

    @cached_property
    def _starts(self) -> np.ndarray:
        return np.array([s.t0 for s in self.segments])

    @cached_property
    def _hold(self) -> Segment:
        last = self.segments[-1]
        return Segment(last.t1, np.inf, tuple(last.position(last.t1)), (0.0, 0.0))

    @cached_property
    def _table(self) -> np.ndarray:
        """Rows [t0, p0x, p0y, vx, vy] of every segment, then the hold."""
        return np.array([[s.t0, *s.p0, *s.v] for s in self.segments + (self._hold,)])

    def segment_table(self, t, left: bool = False) -> np.ndarray:
        """For each time, [t0, p0x, p0y, vx, vy] of the segment in force (right-continuous,
        or left-continuous with ``left``); shape (len(t), 5)."""
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        k = np.searchsorted(self._starts, ts, side="left" if left else "right") - 1
        k = np.where(ts >= self.duration if not left else ts > self.duration,
                     len(self.segments), np.clip(k, 0, None))
        return self._table[k]

    def command(self, t) -> np.ndarray:
        """u_m(t) = [x_d, y_d, ẋ_d, ẏ_d]; shape (4,) or (len(t), 4). Right-continuous."""
        seg = self.segment_table(t)
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.column_stack([seg[:, 1:3] + (ts - seg[:, 0])[:, None] * seg[:, 3:5],
                               seg[:, 3:5]])
        return out[0] if np.ndim(t) == 0 else out

    def direction_before(self, t_corner: float) -> np.ndarray:
        """Unit direction of motion just before the corner at ``t_corner``."""
        v = np.asarray(self.segment_at(t_corner - 1e-9).v)
        return v / np.linalg.norm(v)

    def sample(self, n: int = 2000) -> np.ndarray:
        """Positions along the whole path (for workspace checks and plots)."""
        return self.command(np.linspace(0.0, self.duration, n))[:, :2]


_LENGTH = Range(0, 1e3, low_open=True, unit="m")
_DURATION = Range(0, 1e6, low_open=True, unit="s")
_COORD = Range(-1e3, 1e3, unit="m")


def _count(name: str, value, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or \
            not low <= value <= high:
        raise ValueError(f"{name} = {value!r}: allowed range [{low}, {high}] (an integer)")
    return int(value)


def _point(name: str, value) -> np.ndarray:
    p = vector(value, 2, name)
    for v in p:
        _COORD.check("path", name, v)
    return p


def square(side: float = PAPER_SQUARE_SIDE, time_per_side: float = PAPER_TIME_PER_SIDE,
           repetitions: int = 1,
           center: tuple[float, float] = (0.0, 0.0)) -> Path:
    """The paper's square: counterclockwise from rest at the lower-right corner.

    Examples
    --------
    >>> p = square()
    >>> p.duration, p.corner_times.tolist(), p.command(0.0).tolist()
    (60.0, [15.0, 30.0, 45.0], [6.3, -6.3, 0.0, 0.84])
    """
    side = _LENGTH.check("square", "side", side)
    time_per_side = _DURATION.check("square", "time_per_side", time_per_side)
    repetitions = _count("repetitions", repetitions, 1, 10_000)
    h = side / 2
    cx, cy = _point("center", center)
    corners = [(cx + h, cy - h), (cx + h, cy + h), (cx - h, cy + h), (cx - h, cy - h)]
    segs, t = [], 0.0
    for _ in range(repetitions):
        for k in range(4):
            a, b = np.asarray(corners[k]), np.asarray(corners[(k + 1) % 4])
            segs.append(Segment(t, t + time_per_side, tuple(a), tuple((b - a) / time_per_side)))
            t += time_per_side
    return Path(tuple(segs), name=f"square {side:g} m x{repetitions}")


def circle(radius: float, period: float, center: tuple[float, float] = (0.0, 0.0),
           repetitions: int = 1, pieces_per_turn: int = 720) -> Path:
    """Counterclockwise circle from its rightmost point, as a fine polygon (the simulator
    restarts at each vertex; 720 pieces keep the chord error below radius·1e-5)."""
    radius = _LENGTH.check("circle", "radius", radius)
    period = _DURATION.check("circle", "period", period)
    repetitions = _count("repetitions", repetitions, 1, 1_000)
    pieces_per_turn = _count("pieces_per_turn", pieces_per_turn, 3, 100_000)
    center = _point("center", center)
    n = pieces_per_turn * repetitions
    angles = np.linspace(0.0, 2 * np.pi * repetitions, n + 1)
    pts = np.column_stack([center[0] + radius * np.cos(angles),
                           center[1] + radius * np.sin(angles)])
    dt = period / pieces_per_turn
    segs = tuple(Segment(k * dt, (k + 1) * dt, tuple(pts[k]), tuple((pts[k + 1] - pts[k]) / dt))
                 for k in range(n))
    return Path(segs, name=f"circle r={radius:g} m")


def line(start: tuple[float, float], end: tuple[float, float], duration: float) -> Path:
    """Straight line at constant speed from rest at ``start``."""
    duration = _DURATION.check("line", "duration", duration)
    a, b = _point("start", start), _point("end", end)
    return Path((Segment(0.0, duration, tuple(a), tuple((b - a) / duration)),), name="line")


def check_workspace(path: Path, lengths: tuple[float, ...],
                    margin: float = WORKSPACE_MARGIN) -> None:
    """Reject a path that leaves the annulus |l1 − l2 − …| + margin ≤ r ≤ Σl − margin."""
    reach = float(sum(lengths))
    inner = max(0.0, 2 * max(lengths) - reach)
    pts = path.sample()
    r = np.hypot(pts[:, 0], pts[:, 1])
    k = int(np.argmax(r))
    if r[k] > reach - margin:
        raise ValueError(f"path '{path.name}' leaves the workspace: point ({pts[k, 0]:.3f}, "
                         f"{pts[k, 1]:.3f}) m is {r[k]:.3f} m from the base; the reach is "
                         f"{reach:g} m and paths must stay {margin:g} m inside it")
    k = int(np.argmin(r))
    if r[k] < inner + margin:
        raise ValueError(f"path '{path.name}' enters the inner singular region: point "
                         f"({pts[k, 0]:.3f}, {pts[k, 1]:.3f}) m is {r[k]:.3f} m from the base; "
                         f"paths must stay {inner + margin:g} m out")


def path_configurations(path: Path, lengths: tuple[float, float], elbow: Elbow | str,
                        n_points: int) -> np.ndarray:
    """Link angles (n_points × 2) at points spread along the path, by two-link inverse
    kinematics (the configurations the stability analysis checks)."""
    if isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)) or \
            n_points < 1:
        raise ValueError(f"n_points = {n_points!r}: allowed range [1, inf) (an integer)")
    return np.array([inverse_kinematics(pt, lengths, elbow) for pt in path.sample(n_points)])
