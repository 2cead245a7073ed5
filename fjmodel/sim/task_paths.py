"""Task-space paths of a robot's frame (a straight line, a circle, in 3-D) as joint paths,
by inverse kinematics on the derived kinematics (``SpatialModel.frame_position``,
``frame_jacobian``).

The frame's position follows the path with a minimum-jerk time scaling (at rest at both
ends); at samples every ``dt`` the joint angles are found by damped least squares from the
previous sample's (the first from the start configuration q0): the redundancy of an arm
with more joints than the task's three coordinates is resolved by the smallest joint
motion from one sample to the next. The rates are q̇ = J⁺ ṗ and the accelerations
q̈ = J⁺ (p̈ − J̇ q̇) (J⁺ the damped pseudo-inverse), so the joint path through the samples
(``SampledJointTrajectory``, quintic between them) carries the frame along the path.
A point out of reach is one line naming it and how close the frame gets.

Examples
--------
>>> import fjmodel as fj
>>> from fjmodel.core.urdf import example_urdf
>>> m = fj.build_model("rigid", fj.load_robot(example_urdf("ur5")))
>>> q0 = [0.0, -1.0, 1.0, -1.57, -1.57, 0.0]
>>> p0 = m.frame_position(q0, m.robot.task_frame)
>>> path = task_line(m, q0, p0 + [0.0, 0.1, 0.0], 1.0)
>>> bool(abs(m.frame_position(path.final, m.robot.task_frame) - p0 - [0, 0.1, 0]).max() < 1e-9)
True
"""

from __future__ import annotations

import numpy as np

from ..core.choices import Range, vector
from .joint_moves import SampledJointTrajectory

__all__ = ["inverse_kinematics", "task_line", "task_circle", "IK_TOLERANCE_M"]

#: inverse kinematics converges when the frame is this close to the point [m]
IK_TOLERANCE_M = 1e-10
#: damping of the least squares [m]
DAMPING = 1e-4
_DURATION = Range(0, 1e4, low_open=True, unit="s")
_DT = Range(0, 1, low_open=True, unit="s")


def inverse_kinematics(model, point, q_start, frame: str | None = None,
                       max_iter: int = 200) -> np.ndarray:
    """Joint angles that put ``frame`` (default the robot's task frame) at ``point``,
    by damped least squares from ``q_start`` (the nearest solution to it)."""
    frame = frame or model.robot.task_frame
    n = model.n_links
    point = vector(point, 3, "inverse_kinematics: point")
    q = vector(q_start, n, "inverse_kinematics: q_start").copy()
    best = np.inf
    for _ in range(max_iter):
        e = point - model.frame_position(q, frame)
        err = float(np.linalg.norm(e))
        best = min(best, err)
        if err <= IK_TOLERANCE_M:
            return q
        J = model.frame_jacobian(q, frame)
        q = q + J.T @ np.linalg.solve(J @ J.T + DAMPING ** 2 * np.eye(3), e)
    raise ValueError(f"the point ({point[0]:.4g}, {point[1]:.4g}, {point[2]:.4g}) m is out of "
                     f"reach of {frame}: the closest it gets is {best:.3g} m away")


def _pinv(J):
    return J.T @ np.linalg.inv(J @ J.T + DAMPING ** 2 * np.eye(J.shape[0]))


def _sampled(model, q0, position, duration, frame, dt, name) -> SampledJointTrajectory:
    """The joint path of the frame through ``position(s)`` (s ∈ [0, 1] → (p, dp/ds,
    d²p/ds²)), s(t) minimum jerk over ``duration``."""
    duration = _DURATION.check(name, "duration", duration)
    dt = _DT.check(name, "dt", dt)
    frame = frame or model.robot.task_frame
    k = max(int(np.ceil(duration / dt)), 2)
    t = np.linspace(0.0, duration, k + 1)
    tau = t / duration
    s = tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)
    ds = 30 * tau ** 2 * (1 - tau) ** 2 / duration
    dds = 60 * tau * (1 - tau) * (1 - 2 * tau) / duration ** 2
    q = vector(q0, model.n_links, f"{name}: q0")
    Q, DQ, DDQ = [], [], []
    for si, dsi, ddsi in zip(s, ds, dds):
        p, dp, ddp = position(si)
        q = inverse_kinematics(model, p, q, frame)
        J = model.frame_jacobian(q, frame)
        Jp = _pinv(J)
        dq = Jp @ (dp * dsi)
        h = 1e-6
        Jdot_dq = (model.frame_jacobian(q + h * dq, frame) - J) @ dq / h
        Q.append(q)
        DQ.append(dq)
        DDQ.append(Jp @ (ddp * dsi ** 2 + dp * ddsi - Jdot_dq))
    return SampledJointTrajectory(tuple(t), tuple(map(tuple, Q)), tuple(map(tuple, DQ)),
                                  tuple(map(tuple, DDQ)), name=name)


def task_line(model, q0, end, duration: float, frame: str | None = None,
              dt: float = 0.02) -> SampledJointTrajectory:
    """The frame (default the task frame) from where it is at q0 to ``end`` [m] in a
    straight line, in ``duration`` seconds (module docstring).

    Parameters
    ----------
    model : SpatialModel
        The robot's model.
    q0 : array_like
        The start [rad].
    end : array_like
        The line's end [m].
    duration : float
        [s], minimum jerk along the line.
    frame : str, optional
        The frame (default the robot's task frame).
    dt : float, optional
        The joint path's sample spacing [s] (default 0.02).

    Returns
    -------
    SampledJointTrajectory
    """
    frame = frame or model.robot.task_frame
    p0 = model.frame_position(vector(q0, model.n_links, "task_line: q0"), frame)
    p1 = vector(end, 3, "task_line: end")
    d = p1 - p0
    return _sampled(model, q0, lambda s: (p0 + s * d, d, np.zeros(3)), duration, frame, dt,
                    f"line to ({p1[0]:.3g}, {p1[1]:.3g}, {p1[2]:.3g}) m")


def task_circle(model, q0, center, axis, duration: float, frame: str | None = None,
                dt: float = 0.02) -> SampledJointTrajectory:
    """One turn of the frame (default the task frame) about ``center`` [m] and the unit
    ``axis`` (right hand), through where it is at q0, in ``duration`` seconds.

    Parameters
    ----------
    model : SpatialModel
        The robot's model.
    q0 : array_like
        The start [rad].
    center, axis : array_like
        The circle's centre [m] and axis.
    duration : float
        [s].
    frame : str, optional
        The frame (default the robot's task frame).
    dt : float, optional
        The joint path's sample spacing [s].

    Returns
    -------
    SampledJointTrajectory
    """
    frame = frame or model.robot.task_frame
    p0 = model.frame_position(vector(q0, model.n_links, "task_circle: q0"), frame)
    c = vector(center, 3, "task_circle: center")
    a = vector(axis, 3, "task_circle: axis")
    if np.linalg.norm(a) == 0:
        raise ValueError("task_circle: axis must not be zero")
    a = a / np.linalg.norm(a)
    r = p0 - c - a * np.dot(p0 - c, a)
    if np.linalg.norm(r) < 1e-6:
        raise ValueError("task_circle: the frame's start lies on the axis (radius 0)")
    b = np.cross(a, r)
    base = c + a * np.dot(p0 - c, a)

    def position(s):
        th = 2 * np.pi * s
        p = base + r * np.cos(th) + b * np.sin(th)
        dp = 2 * np.pi * (-r * np.sin(th) + b * np.cos(th))
        ddp = -(2 * np.pi) ** 2 * (r * np.cos(th) + b * np.sin(th))
        return p, dp, ddp
    return _sampled(model, q0, position, duration, frame, dt,
                    f"circle of radius {np.linalg.norm(r):.3g} m")
