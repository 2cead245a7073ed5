"""A spatial robot's law, joint space (``control.joint_space``) or task space
(``control.task_space``), seen the same way by the closed loop, its linearization and
the export: its expressions, the size and start of its reference model and of its own
state."""

from __future__ import annotations

import numpy as np

from . import joint_space, task_space

__all__ = ["ROBOT_SETTINGS", "robot_law", "is_task_space", "reference_size", "reference_start",
           "law_state_size", "law_initial_state"]


#: a robot's laws, "space:law" -> their settings class (``fjm laws`` lists their settings)
ROBOT_SETTINGS = {
    "joint:nonadaptive": joint_space.JointNonadaptiveSettings,
    "joint:msac": joint_space.JointMsacSettings,
    "joint:sli": joint_space.JointSliSettings,
    "task:nonadaptive": task_space.TaskNonadaptiveSettings,
    "task:msac": task_space.TaskMsacSettings,
}


def is_task_space(gains) -> bool:
    return getattr(gains, "space", "joint") == "task"


def robot_law(model, gains, x, qd, dqd, ddqd, xr, z) -> joint_space.JointLaw:
    """τ, the reference model's rates and the law state's rates (symbolic)."""
    law = task_space.task_law if is_task_space(gains) else joint_space.joint_law
    return law(model, gains, x, qd, dqd, ddqd, xr, z)


def reference_size(model, gains) -> int:
    """The reference model's state: [p_r, ṗ_r] (3 + 3) in task space, [q_r, q̇_r] (2n)."""
    return 6 if is_task_space(gains) else 2 * model.n_links


def reference_start(model, gains, q0) -> np.ndarray:
    """The reference model at rest where the robot starts: at p(q0), or q0."""
    if is_task_space(gains):
        return np.r_[np.asarray(model.frame_position(q0, gains.frame)).ravel(), np.zeros(3)]
    return np.r_[np.asarray(q0, dtype=float), np.zeros(model.n_links)]


def law_state_size(model, gains) -> int:
    """The size of the law's own state (MSAC's integral gains, Slotine–Li's θ̂)."""
    if is_task_space(gains):
        return 6 if isinstance(gains, task_space.TaskMsacSettings) else 0
    return joint_space.law_state_size(model, gains)


def law_initial_state(model, gains) -> np.ndarray:
    """The law's own state at the start (K_I = 0; θ̂ = prior × θ)."""
    if is_task_space(gains):
        return np.zeros(law_state_size(model, gains))
    return joint_space.law_initial_state(model, gains)
