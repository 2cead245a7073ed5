"""Your own trajectory: smooth point-to-point moves with dwells, and sampled paths.

* ``point_to_point(waypoints, durations, dwell)``: rest-to-rest moves through the
  waypoints, each of the given duration, with a dwell at rest after each. The profile is
  ``minimum_jerk`` (the quintic p0 + (p1 − p0)(10σ³ − 15σ⁴ + 6σ⁵), σ = s/T: zero velocity
  and acceleration at both ends, the smoothest rest-to-rest move in the sense of Flash &
  Hogan) or ``linear`` (constant speed, velocity steps at the ends, as the paper's square).
* ``sampled_path(t, xy, v=None)``: a path through samples, cubic between them: with
  velocities, the cubic Hermite interpolant (position and velocity as given); without,
  scipy's not-a-knot cubic spline (continuous acceleration).
* ``read_path_csv(file)``: the same from a CSV with a header ``t, x, y`` or
  ``t, x, y, vx, vy`` (s, m, m/s).
* ``read_trajectory(file)``: a ``.csv`` as above, or a ``.toml`` of waypoints::

      profile = "minimum_jerk"     # or "linear"
      [[waypoints]]                # the start (only x, y)
      x = 0.8
      y = 0.2
      [[waypoints]]                # each next one: the move's duration, then a dwell
      x = 0.6
      y = 0.6
      duration = 2.0               # s, required
      dwell = 1.0                  # s, default 0

Every one is a ``trajectory.Trajectory``: ``simulate`` takes it as is.

Examples
--------
>>> p = point_to_point([(0.8, 0.2), (0.6, 0.6)], durations=[2.0], dwell=1.0)
>>> p.duration, [round(s.t, 3) for s in p.stops], p.degree
(3.0, [2.0], 5)
>>> p.command(1.0).round(4).tolist()                 # half-way, at peak speed
[0.7, 0.4, -0.1875, 0.375]
"""

from __future__ import annotations

import csv
from pathlib import Path as FilePath

import numpy as np

from ..core.choices import Choice, Range
from ..files import input_path, read_toml
from .trajectory import Segment, Trajectory

__all__ = ["Profile", "point_to_point", "sampled_path", "read_path_csv", "read_trajectory",
           "MAX_SAMPLES"]

#: the most samples a sampled path may have (each is a segment the simulator restarts at)
MAX_SAMPLES = 100_000
_DURATION = Range(0, 1e6, low_open=True, unit="s")
_DWELL = Range(0, 1e6, unit="s")
_COORD = Range(-1e3, 1e3, unit="m")
_SPEED = Range(-1e3, 1e3, unit="m/s")


class Profile(Choice):
    MINIMUM_JERK = "minimum_jerk"
    LINEAR = "linear"
    label = classmethod(lambda cls: "profile")


def _points(name: str, value, min_rows: int) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers, got {value!r}") from None
    if a.ndim != 2 or a.shape[1] != 2 or a.shape[0] < min_rows:
        raise ValueError(f"{name}: expected at least {min_rows} (x, y) rows; got shape "
                         f"{a.shape}")
    for v in a.ravel():
        _COORD.check(name, "coordinate", v)
    return a


def _minimum_jerk(t0: float, T: float, a: np.ndarray, b: np.ndarray) -> Segment:
    """p(s) = a + (b − a)(10 (s/T)³ − 15 (s/T)⁴ + 6 (s/T)⁵)."""
    d = b - a
    coeffs = [a, 0 * d, 0 * d, 10 * d / T**3, -15 * d / T**4, 6 * d / T**5]
    return Segment(t0, t0 + T, tuple(map(tuple, coeffs)))


def point_to_point(waypoints, durations, dwell=0.0,
                   profile: Profile | str = Profile.MINIMUM_JERK,
                   name: str = "point-to-point") -> Trajectory:
    """Rest-to-rest moves from ``waypoints[0]`` through the others; move k takes
    ``durations[k]`` s (one number: every move) and is followed by ``dwell`` s at rest
    (one number or one per move; the last dwell ends the path).

    Parameters
    ----------
    waypoints : array_like
        (k, 2) points [m].
    durations : float or sequence of float
        Each move's time [s].
    dwell : float or sequence of float, optional
        Rest after each move [s] (default 0).
    profile : Profile or str, optional
        The moves' shape (default minimum jerk).
    name : str, optional
        Shown in reports.

    Returns
    -------
    Trajectory
    """
    pts = _points("point_to_point: waypoints", waypoints, 2)
    n = len(pts) - 1
    T = np.broadcast_to(np.asarray(durations, dtype=float), (n,)) \
        if np.ndim(durations) == 0 else np.asarray(durations, dtype=float)
    W = np.broadcast_to(np.asarray(dwell, dtype=float), (n,)) \
        if np.ndim(dwell) == 0 else np.asarray(dwell, dtype=float)
    if T.shape != (n,) or W.shape != (n,):
        raise ValueError(f"point_to_point: {n} moves need {n} durations and {n} dwells (or "
                         f"one of each); got {T.size} and {W.size}")
    profile = Profile.parse(profile)
    segs, t = [], 0.0
    for k in range(n):
        Tk = _DURATION.check("point_to_point", f"durations[{k}]", T[k])
        Wk = _DWELL.check("point_to_point", f"dwell[{k}]", W[k])
        a, b = pts[k], pts[k + 1]
        segs.append(_minimum_jerk(t, Tk, a, b) if profile is Profile.MINIMUM_JERK
                    else Segment.linear(t, t + Tk, a, (b - a) / Tk))
        t += Tk
        if Wk > 0:
            segs.append(Segment(t, t + Wk, (tuple(b),)))
            t += Wk
    return Trajectory(tuple(segs), name=name)


def sampled_path(t, xy, v=None, name: str = "sampled") -> Trajectory:
    """A path through the samples ``xy`` (N × 2) at times ``t`` (N, from 0, increasing),
    with velocities ``v`` (N × 2; cubic Hermite) or without (not-a-knot cubic spline).

    Parameters
    ----------
    t : array_like
        Sample times [s], from 0, increasing.
    xy : array_like
        (N, 2) positions [m].
    v : array_like, optional
        (N, 2) velocities [m/s].
    name : str, optional
        Shown in reports.

    Returns
    -------
    Trajectory
    """
    from scipy.interpolate import CubicHermiteSpline, CubicSpline

    t = np.asarray(t, dtype=float).ravel()
    xy = _points(f"{name}: positions", xy, 2)
    if t.shape[0] != xy.shape[0]:
        raise ValueError(f"{name}: {t.shape[0]} times for {xy.shape[0]} positions")
    if t.shape[0] > MAX_SAMPLES:
        raise ValueError(f"{name}: {t.shape[0]} samples; allowed up to {MAX_SAMPLES}")
    if not np.all(np.isfinite(t)) or t[0] != 0.0 or np.any(np.diff(t) <= 0):
        bad = int(np.argmax(np.r_[t[0] != 0.0, np.diff(t) <= 0] | ~np.isfinite(t)))
        raise ValueError(f"{name}: times must start at 0 and increase strictly; sample {bad} "
                         f"has t = {t[bad]:g} s")
    if v is not None:
        v = np.asarray(v, dtype=float)
        if v.shape != xy.shape:
            raise ValueError(f"{name}: velocities have shape {v.shape}; expected {xy.shape}")
        for e in v.ravel():
            _SPEED.check(name, "velocity", e)
        spline = CubicHermiteSpline(t, xy, v, axis=0)
    else:
        spline = CubicSpline(t, xy, axis=0) if len(t) > 2 else \
            CubicHermiteSpline(t, xy, np.tile((xy[1] - xy[0]) / t[1], (2, 1)), axis=0)
    c = spline.c                                    # (4, N − 1, 2), highest power first
    segs = tuple(Segment(t[k], t[k + 1], tuple(map(tuple, c[::-1, k, :])))
                 for k in range(len(t) - 1))
    return Trajectory(segs, name=name)


def read_path_csv(file) -> Trajectory:
    """A sampled path from a CSV whose header is ``t,x,y`` or ``t,x,y,vx,vy`` (s, m,
    m/s). A bad file is one line naming the file, the row and the column."""
    file = FilePath(file)
    try:
        with open(file, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except UnicodeDecodeError:
        raise ValueError(f"{file}: not a text CSV file") from None
    rows = [r for r in rows if r and any(cell.strip() for cell in r)]
    if not rows:
        raise ValueError(f"{file}: empty; expected a header t,x,y[,vx,vy] and samples")
    header = [h.strip() for h in rows[0]]
    if header not in (["t", "x", "y"], ["t", "x", "y", "vx", "vy"]):
        raise ValueError(f"{file}: header {','.join(header)!r}; expected 't,x,y' or "
                         "'t,x,y,vx,vy'")
    data = []
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ValueError(f"{file}: row {i} has {len(row)} columns; expected {len(header)}")
        try:
            data.append([float(cell) for cell in row])
        except ValueError:
            raise ValueError(f"{file}: row {i}: not a number in {row}") from None
    if len(data) < 2:
        raise ValueError(f"{file}: {len(data)} samples; expected at least 2")
    a = np.asarray(data)
    if not np.all(np.isfinite(a)):
        i, j = np.argwhere(~np.isfinite(a))[0]
        raise ValueError(f"{file}: row {i + 2}, column {header[j]}: not finite")
    return sampled_path(a[:, 0], a[:, 1:3], a[:, 3:5] if a.shape[1] == 5 else None,
                        name=str(file))


def _waypoints_from_dict(data: dict, source: str) -> Trajectory:
    from ..schema import Reader
    r = Reader(source)
    r.table("", data)
    r.keys("", data, ("name", "profile", "waypoints"))
    wps = data.get("waypoints")
    if not isinstance(wps, list) or len(wps) < 2 or not all(isinstance(w, dict) for w in wps):
        raise r.fail("", "expected at least two [[waypoints]] tables (the start, then each "
                     "target)")
    pts, durations, dwells = [], [], []
    for i, w in enumerate(wps):
        where = f"waypoints[{i}]"
        r.keys(where, w, ("x", "y") if i == 0 else ("x", "y", "duration", "dwell"))
        r.required(where, w, ("x", "y") + (("duration",) if i else ()),
                   lambda key: "a number: m, or s for a duration")
        v = {key: r.number(where, key, value, _ANY) for key, value in w.items()}
        pts.append((v["x"], v["y"]))
        if i:
            durations.append(v["duration"])
            dwells.append(v.get("dwell", 0.0))
    try:
        return point_to_point(pts, durations, dwells, data.get("profile", "minimum_jerk"),
                              name=str(data.get("name", FilePath(source).name)))
    except ValueError as err:
        raise r.fail("", str(err)) from None


#: a waypoint's coordinates and times: any finite number (point_to_point checks the rest)
_ANY = Range()


def read_trajectory(file) -> Trajectory:
    """A path from a file: ``.csv`` samples (``read_path_csv``) or ``.toml`` waypoints.

    Parameters
    ----------
    file : str or pathlib.Path
        The file.

    Returns
    -------
    Trajectory

    Raises
    ------
    ValueError
        One line naming the file, the key or row, and the allowed values.
    """
    file = input_path(file, "read_trajectory")
    suffix = file.suffix.lower()
    if suffix == ".csv":
        return read_path_csv(file)
    if suffix != ".toml":
        raise ValueError(f"{file}: a trajectory is a .csv of samples or a .toml of waypoints")
    return _waypoints_from_dict(read_toml(file), str(file))
