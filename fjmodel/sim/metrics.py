"""Performance figures of a closed-loop run (the numbers Section VI quotes).

Overshoot at a direction change. At a corner C of the path, reached at time t_c, the
motion turns from the unit direction d_in to d_out; the new side lies on the line through
C along d_out. The overshoot is the largest excursion of the end effector beyond that
line, in the old direction of motion,

    overshoot = max(0, max_{t ∈ W} (p(t) − C) · d_in),

over the window W = [t_c − T_in/4, t_c + T_out/2] (T_in, T_out: durations of the segments
before and after the corner), so that each corner is judged on its own.

The overshoot does not see a path that cuts the corner short, so the corner distance is
reported beside it: the closest approach of the end effector to C within W. Corners are
the path's (``Trajectory.corner_times``: turns of more than ``CORNER_ANGLE_DEG``).

At a stop (``Trajectory.stops``: a move ends at P in direction d and the command rests for a
dwell, or to the end) the window is the rest [t_s, t_s + dwell]; the stop overshoot is
max(0, max (p(t) − P) · d) over it and the settling time the time after t_s from which
the end effector stays within ``SETTLING_FRACTION`` of the move's length of P (None: it
does not settle within the window).

Peak torques are per joint, over the whole run and after the initial transient (the
first quarter of the first segment, where the command's step from rest dominates), with
the time at which each happens. RMS errors are of the end-effector position against the
desired path u_m and against the reference model y_m, and their maxima. The torque rate
is the finite difference of the sampled torques.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .simulate import SimResult
from .trajectory import Trajectory

__all__ = ["Metrics", "corner_overshoots", "corner_distances", "stop_overshoots",
           "settling_times", "side_oscillations", "lateral_error", "evaluate",
           "SETTLING_FRACTION"]

#: the settling band around a stop: this fraction of the move's length (the 2 % rule)
SETTLING_FRACTION = 0.02


def _corner_windows(t: np.ndarray, path: Trajectory):
    """(corner point, incoming direction, window mask) of each corner ``t`` covers."""
    for tc in path.corner_times:
        if tc >= t[-1]:
            break
        before, after = path.segment_at(tc - 1e-9), path.segment_at(tc)
        w = _window(t, tc - (before.t1 - before.t0) / 4, tc + (after.t1 - after.t0) / 2)
        yield np.asarray(after.position(tc)), path.direction_before(tc), w


def _window(t: np.ndarray, a: float, b: float) -> slice:
    """The samples with a <= t <= b (t ascending), as a slice."""
    return slice(int(np.searchsorted(t, a, side="left")),
                 int(np.searchsorted(t, b, side="right")))


def _nonempty(w: slice) -> bool:
    return w.stop > w.start


def corner_overshoots(t: np.ndarray, position: np.ndarray, path: Trajectory) -> list[float]:
    """Overshoot [m] at each direction change of ``path`` that ``t`` covers."""
    out = []
    for corner, d_in, w in _corner_windows(t, path):
        excursion = (position[w] - corner) @ d_in
        out.append(float(max(0.0, excursion.max())) if excursion.size else 0.0)
    return out


def corner_distances(t: np.ndarray, position: np.ndarray, path: Trajectory) -> list[float]:
    """Closest approach [m] of the end effector to each corner (corner cutting)."""
    return [float(np.hypot(*(position[w] - corner).T).min()) if _nonempty(w) else float("nan")
            for corner, _, w in _corner_windows(t, path)]


def side_oscillations(t: np.ndarray, position: np.ndarray, path: Trajectory) -> list[float]:
    """RMS [m] of the end effector's distance to each straight side's line over the second
    half of the side (after the corner transient): the sustained oscillation a law leaves
    along a side (Section VI's "fail to properly converge ... along each side"). One
    number per constant-velocity segment that ``t`` covers to its end."""
    out = []
    for seg in path.segments:
        if seg.degree != 1 or not seg.moves or seg.t1 > t[-1] + 1e-9:
            continue
        w = _window(t, seg.t0 + seg.duration / 2, seg.t1)
        off = (position[w] - seg.p0) @ _normal(seg)
        out.append(float(np.sqrt(np.mean(off ** 2))) if off.size else float("nan"))
    return out


def _normal(seg) -> np.ndarray:
    """The unit normal (left of the motion) of a segment's line at its start."""
    v = np.asarray(seg.velocity(seg.t0))
    return np.array([-v[1], v[0]]) / max(np.hypot(*v), 1e-12)


def lateral_error(t: np.ndarray, position: np.ndarray, path: Trajectory) -> np.ndarray:
    """Signed distance [m] of the end effector to the line of the segment in force (NaN
    after the path's end)."""
    out = np.full(len(t), np.nan)
    for seg in path.segments:
        w = _window(t, seg.t0, seg.t1)
        out[w] = (position[w] - seg.p0) @ _normal(seg)
    return out


def _stop_windows(t: np.ndarray, path: Trajectory):
    """(stop, window mask) of each stop with samples after it."""
    for stop in path.stops:
        w = _window(t, stop.t, stop.t + stop.rest)
        if t[-1] > stop.t and _nonempty(w):
            yield stop, w


def stop_overshoots(t: np.ndarray, position: np.ndarray, path: Trajectory) -> list[float]:
    """Overshoot [m] beyond each stop point, along the move that ended there."""
    return [float(max(0.0, ((position[w] - stop.point) @ np.asarray(stop.direction)).max()))
            for stop, w in _stop_windows(t, path)]


def settling_times(t: np.ndarray, position: np.ndarray, path: Trajectory,
                   fraction: float = SETTLING_FRACTION) -> list[float | None]:
    """Time [s] after each stop from which the end effector stays within ``fraction`` of
    the move's length of the stop point (None: not within the rest that follows)."""
    out = []
    for stop, w in _stop_windows(t, path):
        band = fraction * max(stop.move_length, 1e-9)
        dist = np.hypot(*(position[w] - stop.point).T)
        outside = np.nonzero(dist > band)[0]
        tw = t[w]
        if outside.size == 0:
            out.append(0.0)
        elif outside[-1] == len(tw) - 1:
            out.append(None)
        else:
            out.append(float(tw[outside[-1] + 1] - stop.t))
    return out


@dataclass(frozen=True)
class Metrics:
    overshoot_m: list[float]
    corner_distance_m: list[float]
    stop_overshoot_m: list[float]
    settling_time_s: list[float | None]
    peak_torque_Nm: list[float]
    peak_torque_time_s: list[float]
    peak_torque_after_transient_Nm: list[float]
    peak_torque_after_transient_time_s: list[float]
    rms_error_desired_m: float
    rms_error_reference_m: float
    max_error_desired_m: float
    max_error_reference_m: float
    peak_torque_rate_Nm_s: list[float]
    final_gains: list[float]
    peak_gains: list[float]

    def as_dict(self) -> dict:
        return asdict(self)


def evaluate(result: SimResult) -> Metrics:
    """All the figures of ``result``.

    Parameters
    ----------
    result : SimResult
        A run of ``simulate``.

    Returns
    -------
    Metrics
        Overshoots at the corners and stops, errors, peak torques, final gains.

    Examples
    --------
    >>> from fjmodel import NonadaptiveSettings, build_model, simulate, square
    >>> m = evaluate(simulate(build_model("linear"), square(), NonadaptiveSettings()))
    >>> [round(v, 3) for v in m.overshoot_m], [round(v, 2) for v in m.peak_torque_Nm]
    ([0.553, 0.553, 0.553], [52.92, 30.24])
    """
    t, tau = result.t, result.tau
    pos = result.end_effector[:, :2]
    first = result.path.segments[0]
    late = t >= first.t0 + (first.t1 - first.t0) / 4
    abs_tau = np.abs(tau)
    i_all = abs_tau.argmax(axis=0)
    i_late = np.where(late[:, None], abs_tau, -np.inf).argmax(axis=0)
    rate = np.abs(np.diff(tau, axis=0) / np.diff(t)[:, None]) if len(t) > 1 else \
        np.zeros((1, tau.shape[1]))
    err_d = np.hypot(*(pos - result.desired[:, :2]).T)
    err_r = np.hypot(*(pos - result.reference[:, :2]).T)
    return Metrics(
        overshoot_m=corner_overshoots(t, pos, result.path),
        corner_distance_m=corner_distances(t, pos, result.path),
        stop_overshoot_m=stop_overshoots(t, pos, result.path),
        settling_time_s=settling_times(t, pos, result.path),
        peak_torque_Nm=abs_tau[i_all, range(tau.shape[1])].tolist(),
        peak_torque_time_s=t[i_all].tolist(),
        peak_torque_after_transient_Nm=abs_tau[i_late, range(tau.shape[1])].tolist(),
        peak_torque_after_transient_time_s=t[i_late].tolist(),
        rms_error_desired_m=float(np.sqrt(np.mean(err_d**2))),
        rms_error_reference_m=float(np.sqrt(np.mean(err_r**2))),
        max_error_desired_m=float(err_d.max()),
        max_error_reference_m=float(err_r.max()),
        peak_torque_rate_Nm_s=rate.max(axis=0).tolist(),
        final_gains=result.monitor[-1].tolist(),
        peak_gains=result.monitor.max(axis=0).tolist(),
    )
