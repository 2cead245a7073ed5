"""Desired task-space paths u_m(t) = [x_d, y_d, ẋ_d, ẏ_d] (paper Section VI, and yours).

The benchmark is the 12.6 × 12.6 m square, 15 s per side (0.84 m/s), counterclockwise,
starting at rest at the lower-right corner. The paper does not say where the square sits:
with the 9 m reach of two 4.5 m links, the only placement that fits is centred on the
base, with corners 6.3·√2 = 8.91 m out (a square placed anywhere else puts a corner
beyond the reach). We use that placement.

A path is a sequence of polynomial segments in local time s = t − t0,

    p(s) = Σ_k a_k s^k,   ṗ(s) = Σ_k k a_k s^(k−1),   a_k ∈ R²,   degree ≤ 5,

contiguous in time and continuous in position: the paper's pieces are linear (a_0 = p0,
a_1 = v), the smooth moves of ``sim.moves`` quintic, its sampled paths cubic. The segment
boundaries (``breakpoints``) are where the command's velocity or acceleration may jump;
the simulator restarts its integrator there. After the last segment the command holds its
final point at rest.

Two kinds of events are what the metrics judge (``sim.metrics``):

* corners (``corner_times``): breakpoints where the direction of motion turns by more
  than ``CORNER_ANGLE_DEG`` while moving on both sides (the square's four; none on a
  720-piece circle, whose vertices turn by 0.5°);
* stops (``stops``): breakpoints where the motion ends and the command rests (a dwell, or
  the end of the path), with the point and the direction of the move that ended there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..control import limits, presets
from ..core.choices import Range, vector
from ..core.kinematics import Elbow, inverse_kinematics

__all__ = ["Segment", "Stop", "Trajectory", "square", "fitted_square", "fitted_square_dimensions",
           "default_square", "circle",
           "line", "check_workspace",
           "path_configurations", "WORKSPACE_MARGIN", "PAPER_SQUARE_SIDE",
           "PAPER_TIME_PER_SIDE", "CORNER_ANGLE_DEG", "MAX_DEGREE"]

#: the paper's square: side [m] and time per side [s] (0.84 m/s)
PAPER_SQUARE_SIDE = presets.PAPER_SQUARE_SIDE
PAPER_TIME_PER_SIDE = presets.PAPER_TIME_PER_SIDE
#: the largest gap between the points the workspace check takes along a path [m]
WORKSPACE_SPACING = 0.005
#: how close to the reach limit (and to the inner limit |l1 − l2|) a path may come [m]
WORKSPACE_MARGIN = limits.WORKSPACE_MARGIN
#: a breakpoint is a corner when the direction of motion turns by more than this [deg]
CORNER_ANGLE_DEG = 20.0
#: the highest polynomial degree of a segment (quintic)
MAX_DEGREE = 5

_COORD = Range(-1e3, 1e3, unit="m")
_TIME = Range(0, 1e6, unit="s")
#: speeds below this [m/s] are rest
_REST_SPEED = 1e-12


@dataclass(frozen=True)
class Segment:
    """One polynomial piece for t in [t0, t1): position Σ_k a_k (t − t0)^k with
    ``coefficients`` = ((a_0x, a_0y), (a_1x, a_1y), …)."""

    t0: float
    t1: float
    coefficients: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        t0 = _TIME.check("Segment", "t0", self.t0)
        t1 = _TIME.check("Segment", "t1", self.t1)
        if not t1 > t0:
            raise ValueError(f"Segment: t1 = {t1:g} s must be after t0 = {t0:g} s")
        a = np.asarray(self.coefficients, dtype=float)
        if a.ndim != 2 or a.shape[1] != 2 or not 1 <= a.shape[0] <= MAX_DEGREE + 1 or \
                not np.all(np.isfinite(a)):
            raise ValueError(f"Segment.coefficients: expected 1 to {MAX_DEGREE + 1} finite "
                             f"(x, y) pairs (degree <= {MAX_DEGREE}); got shape {a.shape}")
        object.__setattr__(self, "t0", t0)
        object.__setattr__(self, "t1", t1)
        object.__setattr__(self, "coefficients", tuple(tuple(map(float, r)) for r in a))

    @classmethod
    def linear(cls, t0: float, t1: float, p0, v) -> "Segment":
        """Constant velocity: p0 + v (t − t0)."""
        return cls(t0, t1, (tuple(p0), tuple(v)))

    def _moved(self, t0: float, t1: float) -> "Segment":
        """This segment's polynomial over [t0, t1), checked times given (a square of
        10,000 laps repeats its four sides: their coefficients are not checked again)."""
        out = object.__new__(Segment)
        for name, value in (("t0", t0), ("t1", t1), ("coefficients", self.coefficients)):
            object.__setattr__(out, name, value)
        return out

    @property
    def degree(self) -> int:
        return len(self.coefficients) - 1

    @property
    def duration(self) -> float:
        return self.t1 - self.t0

    @cached_property
    def _a(self) -> np.ndarray:
        return np.asarray(self.coefficients)

    def position(self, t) -> np.ndarray:
        s = np.asarray(t, dtype=float) - self.t0
        return _polyval(s, self._a).T

    @cached_property
    def _da(self) -> np.ndarray:
        a = self._a
        return np.array([j * a[j] for j in range(1, len(a))]) if self.degree else \
            np.zeros((1, 2))

    def velocity(self, t) -> np.ndarray:
        s = np.asarray(t, dtype=float) - self.t0
        return _polyval(s, self._da).T

    @property
    def p0(self) -> np.ndarray:
        return self._a[0]

    @property
    def end(self) -> np.ndarray:
        return self.position(self.t1)

    @property
    def moves(self) -> bool:
        """False for a dwell (the command at rest throughout)."""
        return bool(self.degree and np.abs(self._a[1:]).max() > 0)

    def padded(self, degree: int) -> np.ndarray:
        """The closed loop's segment parameter c = [a_0x, a_0y, a_1x, a_1y, …] to
        ``degree`` (the linear case: [p0x, p0y, vx, vy])."""
        a = np.zeros((degree + 1, 2))
        a[:self.degree + 1] = self._a
        return a.ravel()


@dataclass(frozen=True)
class Stop:
    """Where a move ends and the command rests: the time, the point, the unit direction
    of the move that ended, its length [m] (from the previous rest), and how long the
    command rests there before it moves again (inf: to the end)."""

    t: float
    point: tuple[float, float]
    direction: tuple[float, float]
    move_length: float
    rest: float


@dataclass(frozen=True)
class Trajectory:
    """A desired path u_m(t): segments in time order from t = 0, contiguous in time and
    continuous in position, then rest at the end point. (Called ``Path`` before 0.3,
    which clashed with ``pathlib.Path``; that name still works, with a warning.)

    Parameters
    ----------
    segments : sequence of Segment
        From t = 0, contiguous in time, continuous in position.
    name : str, optional
        Shown in reports and errors.

    Examples
    --------
    >>> line((0.0, 0.0), (1.0, 0.0), 2.0).command(1.0).tolist()
    [0.5, 0.0, 0.5, 0.0]
    """

    segments: tuple[Segment, ...]
    name: str = "path"

    def __post_init__(self) -> None:
        segs = tuple(self.segments)
        if not segs or not all(isinstance(s, Segment) for s in segs):
            raise ValueError(f"path '{self.name}': expected at least one Segment")
        if segs[0].t0 != 0.0:
            raise ValueError(f"path '{self.name}' must start at t = 0; starts at {segs[0].t0:g} s")
        # every segment at once (the same arithmetic as one by one: Segment.end's Horner
        # steps, the zero coefficients of a lower degree adding exact zeros)
        t0, t1 = (np.array([getattr(s, f) for s in segs]) for f in ("t0", "t1"))
        degree = max(s.degree for s in segs)
        a = np.zeros((len(segs), degree + 1, 2))
        for k, s in enumerate(segs):
            a[k, :s.degree + 1] = s._a
        d = (t1 - t0)[:, None]
        end = a[:, -1] + d * 0
        for i in range(2, degree + 2):
            end = a[:, -i] + end * d
        apart = np.abs(t0[1:] - t1[:-1]) > 1e-9 * np.maximum(1.0, t1[:-1])
        jump = np.hypot(*(a[1:, 0] - end[:-1]).T)
        jumps = jump > 1e-9 * np.maximum(1.0, np.abs(end[:-1]).max(axis=1))
        if apart.any() or jumps.any():
            k = int(np.argmax(apart | jumps))
            if apart[k]:
                raise ValueError(f"path '{self.name}': segment {k + 1} starts at "
                                 f"{segs[k + 1].t0:g} s, segment {k} ends at {segs[k].t1:g} s; "
                                 "segments must be contiguous")
            raise ValueError(f"path '{self.name}': the position jumps by {jump[k]:.3g} m at "
                             f"t = {segs[k + 1].t0:g} s (segment {k + 1}); a path must be "
                             "continuous")
        p0 = a[:, 0]
        outside = ~(((p0 > _COORD.low) if _COORD.low_open else (p0 >= _COORD.low)) &
                    ((p0 < _COORD.high) if _COORD.high_open else (p0 <= _COORD.high)))
        if outside.any():
            _COORD.check(f"path '{self.name}'", "position", p0[outside][0])
        object.__setattr__(self, "segments", segs)

    @property
    def duration(self) -> float:
        return self.segments[-1].t1

    @cached_property
    def degree(self) -> int:
        """The largest degree of its segments (at least 1): the closed loop's."""
        return max(1, max(s.degree for s in self.segments))

    @property
    def breakpoints(self) -> np.ndarray:
        """Times where the commanded velocity may jump (0, …, duration)."""
        return np.array([s.t0 for s in self.segments] + [self.duration])

    def corners(self, angle_deg: float = CORNER_ANGLE_DEG) -> np.ndarray:
        """Interior breakpoints where the motion turns by more than ``angle_deg`` while
        moving on both sides.

        Parameters
        ----------
        angle_deg : float, optional
            The turn [deg] in [0, 180) (default ``CORNER_ANGLE_DEG``).

        Returns
        -------
        numpy.ndarray
            The corners' times [s].
        """
        angle_deg = Range(0, 180, high_open=True, unit="deg").check("corners", "angle_deg",
                                                                   angle_deg)
        out, cos_max = [], math.cos(math.radians(angle_deg))
        for a, b in zip(self.segments[:-1], self.segments[1:]):
            va, vb = a.velocity(a.t1), b.velocity(b.t0)
            na, nb = np.linalg.norm(va), np.linalg.norm(vb)
            if na > _REST_SPEED and nb > _REST_SPEED and np.dot(va, vb) / (na * nb) < cos_max:
                out.append(b.t0)
        return np.array(out)

    @cached_property
    def corner_times(self) -> np.ndarray:
        """``corners()`` at the default threshold, ``CORNER_ANGLE_DEG``."""
        return self.corners()

    @cached_property
    def stops(self) -> tuple[Stop, ...]:
        """Every place a move ends and the command rests (a dwell or the end)."""
        out, travelled, segs = [], 0.0, self.segments
        for k, seg in enumerate(segs):
            if not seg.moves:
                continue
            travelled += _arc_length(seg)
            nxt = segs[k + 1] if k + 1 < len(segs) else None
            if nxt is not None and nxt.moves:
                continue
            rest = math.inf
            for later in segs[k + 1:]:
                if later.moves:
                    rest = later.t0 - seg.t1
                    break
            move = seg.end - seg.p0
            direction = move / np.linalg.norm(move) if np.linalg.norm(move) > 0 else \
                seg.velocity(seg.t0) / max(np.linalg.norm(seg.velocity(seg.t0)), 1e-300)
            out.append(Stop(seg.t1, tuple(seg.end), tuple(direction), travelled, rest))
            travelled = 0.0
        return tuple(out)

    def segment_at(self, t: float) -> Segment:
        """The segment in force at t (the last one holds at rest after the end).

        Parameters
        ----------
        t : float
            [s].

        Returns
        -------
        Segment
        """
        k = int(np.searchsorted(self._starts, t, side="right")) - 1
        return self._hold if k >= len(self.segments) or t >= self.duration else \
            self.segments[max(k, 0)]

    @cached_property
    def _start(self) -> np.ndarray:
        """u_m(0) (every run's start reads it: computed once per path)."""
        return self.command(0.0)

    def start(self) -> np.ndarray:
        """u_m(0) = [x_d, y_d, ẋ_d, ẏ_d] at t = 0 (a copy: ``command(0.0)``)."""
        return self._start.copy()

    @cached_property
    def _starts(self) -> np.ndarray:
        return np.array([s.t0 for s in self.segments])

    @cached_property
    def _hold(self) -> Segment:
        last = self.segments[-1]
        return Segment(last.t1, last.t1 + 1.0, (tuple(last.end),))

    @cached_property
    def _table(self) -> np.ndarray:
        """Rows [t0, c] of every segment, then the hold (c: ``Segment.padded``)."""
        return np.array([[s.t0, *s.padded(self.degree)] for s in self.segments + (self._hold,)])

    def segment_table(self, t, left: bool = False) -> np.ndarray:
        """For each time, [t0, c] of the segment in force (right-continuous, or
        left-continuous with ``left``).

        Parameters
        ----------
        t : float or array_like
            [s].
        left : bool, optional
            Left-continuous at the breakpoints (default right).

        Returns
        -------
        numpy.ndarray
            Shape (len(t), 1 + 2 (degree + 1)).
        """
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        k = np.searchsorted(self._starts, ts, side="left" if left else "right") - 1
        k = np.where(ts >= self.duration if not left else ts > self.duration,
                     len(self.segments), np.clip(k, 0, None))
        return self._table[k]

    def command(self, t) -> np.ndarray:
        """u_m(t) = [x_d, y_d, ẋ_d, ẏ_d], right-continuous.

        Parameters
        ----------
        t : float or array_like
            [s].

        Returns
        -------
        numpy.ndarray
            Shape (4,) or (len(t), 4) [m, m/s].
        """
        return self.command_on(self.segment_table(t), t)

    def command_on(self, seg: np.ndarray, t) -> np.ndarray:
        """u_m(t) on the rows ``seg`` of ``segment_table(t)`` (computed once by a caller
        that needs both).

        Parameters
        ----------
        seg : numpy.ndarray
            ``segment_table(t)``.
        t : float or array_like
            [s].

        Returns
        -------
        numpy.ndarray
            As ``command``.
        """
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        s = ts - seg[:, 0]
        if self.degree == 1:                     # p0 + v s, v (the paper's pieces)
            out = np.empty((len(ts), 4))
            out[:, :2] = seg[:, 1:3] + s[:, None] * seg[:, 3:5]
            out[:, 2:] = seg[:, 3:5]
            return out[0] if np.ndim(t) == 0 else out
        a = seg[:, 1:].reshape(len(ts), self.degree + 1, 2)
        powers = s[:, None] ** np.arange(self.degree + 1)[None, :]
        pos = np.einsum("nk,nkd->nd", powers, a)
        k = np.arange(1, self.degree + 1)
        vel = np.einsum("nk,nkd->nd", k * powers[:, :-1], a[:, 1:])
        out = np.column_stack([pos, vel])
        return out[0] if np.ndim(t) == 0 else out

    def direction_before(self, t_corner: float) -> np.ndarray:
        """Unit direction of motion just before the corner at ``t_corner``.

        Parameters
        ----------
        t_corner : float
            A corner's time [s].

        Returns
        -------
        numpy.ndarray
            (2,).
        """
        seg = self.segment_at(t_corner - 1e-9)
        v = seg.velocity(min(t_corner, seg.t1))
        return v / np.linalg.norm(v)

    def sample(self, n: int = 2000) -> np.ndarray:
        """Positions along the whole path (for workspace checks and plots): ``n`` evenly
        in time and every breakpoint.

        Parameters
        ----------
        n : int, optional
            Samples evenly in time (default 2000).

        Returns
        -------
        numpy.ndarray
            (m, 2) [m].
        """
        if n == 2000:
            return self._sample_2000.copy()
        t = _union(np.linspace(0.0, self.duration, n), self.breakpoints)
        return self.command(t)[:, :2]

    @cached_property
    def _sample_2000(self) -> np.ndarray:
        t = _union(np.linspace(0.0, self.duration, 2000), self.breakpoints)
        return self.command(t)[:, :2]

    @cached_property
    def workspace_points(self) -> np.ndarray:
        """Positions dense in space along every segment (however short its time: a long
        dwell never thins out a move), at most ``WORKSPACE_SPACING`` m apart, with the
        exact closest approach to the base of every straight segment."""
        pts = []
        for seg in self.segments:
            length = _arc_length(seg)
            k = int(min(4096, max(16, np.ceil(length / WORKSPACE_SPACING))))
            pts.append(seg.position(np.linspace(seg.t0, seg.t1, k + 1)))
            if seg.degree == 1 and seg.moves:
                p0, v = seg.p0, seg.velocity(seg.t0)
                s = np.clip(-float(p0 @ v) / float(v @ v), 0.0, seg.duration)
                pts.append(seg.position(np.array([seg.t0 + s])))
        return np.vstack(pts)

    @cached_property
    def peak_speed(self) -> float:
        """The largest commanded speed [m/s] (sampled, and at every breakpoint)."""
        t = _union(np.linspace(0.0, self.duration, 4001), self.breakpoints)
        return float(np.hypot(*self.command(t)[:, 2:].T).max())


def _polyval(x: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Σ_k c_k x^k by Horner's rule, for coefficient rows c (k, 2): numpy's
    ``polynomial.polyval`` step for step (the same numbers bit for bit), without importing
    ``numpy.polynomial`` at every process start."""
    c = c.reshape(c.shape + (1,) * x.ndim)
    c0 = c[-1] + x * 0
    for i in range(2, len(c) + 1):
        c0 = c[-i] + c0 * x
    return c0


def _union(a: np.ndarray, b) -> np.ndarray:
    """The sorted distinct values of ``a`` and ``b`` (``np.union1d``, which imports
    ``numpy.ma`` on its first call: 30 ms of a process start)."""
    t = np.sort(np.concatenate([np.ravel(a), np.ravel(np.asarray(b, dtype=float))]))
    return t[np.r_[True, t[1:] != t[:-1]]] if t.size else t


def _arc_length(seg: Segment) -> float:
    s = np.linspace(seg.t0, seg.t1, 65)
    return float(np.sum(np.hypot(*np.diff(seg.position(s), axis=0).T)))


_LENGTH = Range(0, 1e3, low_open=True, unit="m")
_DURATION = Range(0, 1e6, low_open=True, unit="s")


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
           center: tuple[float, float] = (0.0, 0.0)) -> Trajectory:
    """The paper's square: counterclockwise from rest at the lower-right corner.

    Parameters
    ----------
    side : float, optional
        [m] (default the paper's 12.6).
    time_per_side : float, optional
        [s] (default the paper's 15).
    repetitions : int, optional
        Laps (default 1).
    center : tuple of float, optional
        (x, y) [m] (default the base).

    Returns
    -------
    Trajectory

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
    sides = [Segment.linear(0.0, time_per_side, np.asarray(corners[k]),
                            (np.asarray(corners[(k + 1) % 4]) - corners[k]) / time_per_side)
             for k in range(4)]
    times = [0.0]
    for _ in range(4 * repetitions):
        times.append(times[-1] + time_per_side)
    _TIME.check("Segment", "t1", times[-1])
    segs = [sides[k % 4]._moved(times[k], times[k + 1]) for k in range(4 * repetitions)]
    return Trajectory(tuple(segs), name=f"square {side:g} m x{repetitions}")


#: a square fitted to an arm: its corners at this fraction of the reach, and its speed
#: the paper's per metre of reach (0.84 m/s for 9 m)
FITTED_CORNER_REACH = 0.8
FITTED_SPEED_PER_REACH = PAPER_SQUARE_SIDE / PAPER_TIME_PER_SIDE / 9.0


def fitted_square_dimensions(params) -> tuple[float, float]:
    """(side [m], time per side [s]) of the square fitted to an arm: centred on the base,
    corners at ``FITTED_CORNER_REACH`` of the reach, the paper's speed per metre of reach,
    the time rounded to 0.1 s (so a 1 ms step and a 10 ms sample period divide it)."""
    reach = sum(link.length for link in params.links)
    side = FITTED_CORNER_REACH * reach * math.sqrt(2.0)
    return side, max(0.1, round(side / (FITTED_SPEED_PER_REACH * reach), 1))


def fitted_square(params, repetitions: int = 1) -> Trajectory:
    """The paper's square scaled to an arm (``params``, ``fitted_square_dimensions``),
    counterclockwise from rest at the lower-right corner. The paper's arm would get a
    10.18 m square, 12.1 s per side.

    Parameters
    ----------
    params : ArmParameters
        The arm.
    repetitions : int, optional
        Laps (default 1).

    Returns
    -------
    Trajectory
    """
    side, time_per_side = fitted_square_dimensions(params)
    return square(side, time_per_side, repetitions)


def default_square(params=None, side: float | None = None, repetitions: int = 1) -> Trajectory:
    """The square every command runs when given no trajectory (one rule everywhere):
    the paper's (12.6 m, 15 s a side) for the paper's arm (``params`` None), the square
    fitted to an arm otherwise (``fitted_square``); a ``side`` given keeps the arm's speed
    (the paper's 0.84 m/s, or the fitted speed per metre of reach), so its time per side
    is side / speed, rounded to 0.1 s as the fitted one is.

    >>> default_square().name, default_square(side=10.18).duration / 4
    ('square 12.6 m x1', 12.1)
    """
    if params is None:
        if side is None:
            return square(repetitions=repetitions)
        speed = PAPER_SQUARE_SIDE / PAPER_TIME_PER_SIDE
    else:
        if side is None:
            return fitted_square(params, repetitions)
        speed = FITTED_SPEED_PER_REACH * sum(link.length for link in params.links)
    side = _LENGTH.check("square", "side", side)
    return square(side, max(0.1, round(side / speed, 1)), repetitions)


def circle(radius: float, period: float, center: tuple[float, float] = (0.0, 0.0),
           repetitions: int = 1, pieces_per_turn: int = 720) -> Trajectory:
    """Counterclockwise circle from its rightmost point, as a fine polygon (the simulator
    restarts at each vertex; 720 pieces keep the chord error below radius·1e-5).

    Parameters
    ----------
    radius : float
        [m].
    period : float
        [s] per turn.
    center : tuple of float, optional
        (x, y) [m].
    repetitions : int, optional
        Turns (default 1).
    pieces_per_turn : int, optional
        The polygon's sides per turn (default 720).

    Returns
    -------
    Trajectory
    """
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
    segs = tuple(Segment.linear(k * dt, (k + 1) * dt, pts[k], (pts[k + 1] - pts[k]) / dt)
                 for k in range(n))
    return Trajectory(segs, name=f"circle r={radius:g} m")


def line(start: tuple[float, float], end: tuple[float, float], duration: float) -> Trajectory:
    """Straight line at constant speed from rest at ``start``.

    Parameters
    ----------
    start, end : tuple of float
        (x, y) [m].
    duration : float
        [s].

    Returns
    -------
    Trajectory
    """
    duration = _DURATION.check("line", "duration", duration)
    a, b = _point("start", start), _point("end", end)
    return Trajectory((Segment.linear(0.0, duration, a, (b - a) / duration),), name="line")


def check_workspace(path: Trajectory, lengths: tuple[float, ...],
                    margin: float = WORKSPACE_MARGIN) -> None:
    """Reject a path that leaves the annulus |l1 − l2 − …| + margin ≤ r ≤ Σl − margin."""
    reach = float(sum(lengths))
    inner = max(0.0, 2 * max(lengths) - reach)
    pts = path.workspace_points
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


def path_configurations(path: Trajectory, lengths: tuple[float, ...], elbow: Elbow | str,
                        n_points: int) -> np.ndarray:
    """Link angles (n_points × n) at points spread along the path, by inverse kinematics
    (the configurations the stability analysis checks)."""
    if isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)) or \
            n_points < 1:
        raise ValueError(f"n_points = {n_points!r}: allowed range [1, inf) (an integer)")
    t = np.linspace(0.0, path.duration, n_points)
    return np.array([inverse_kinematics(pt, lengths, elbow) for pt in path.command(t)[:, :2]])


def __getattr__(name: str):
    if name == "Path":                       # the name before 0.3 (one release)
        import warnings
        warnings.warn("fjmodel.sim.trajectory.Path is now Trajectory (Path clashed with "
                      "pathlib.Path)", DeprecationWarning, stacklevel=2)
        return Trajectory
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
