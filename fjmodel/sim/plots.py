"""Figures of closed-loop runs (paper Figs. 6–15): the path in the plane, the adaptive
gains, the joint torques and the tracking error against time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .simulate import SimResult

__all__ = ["path_figure", "torque_comparison_figure", "stability_maps_figure", "save_figure"]


def save_figure(fig, path: Path, dpi: int = 110) -> Path:
    """Save ``fig`` as PNG atomically (a temporary sibling renamed into place)."""
    from ..files import replacing
    with replacing(Path(path)) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    return Path(path)


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def path_figure(result: SimResult, title: str, out: Path) -> Path:
    """Desired vs actual path; gains (adaptive) or torques; position error vs time; the
    joints' torsions q_m − q (and the motor angles beside the link angles)."""
    plt = _pyplot()
    adaptive = result.law_state is not None
    fig, axes = plt.subplots(1, 4, figsize=(19, 4.6))
    ax = axes[0]
    ax.plot(result.desired[:, 0], result.desired[:, 1], "k--", lw=1, label="desired $u_m$")
    ax.plot(result.end_effector[:, 0], result.end_effector[:, 1], lw=1.2,
            label="end effector $y_p$")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="center", fontsize=8)
    ax.grid(True, alpha=0.3)
    ax = axes[1]
    if adaptive:
        for k, label in enumerate(result.law.monitor):
            ax.plot(result.t, result.monitor[:, k], lw=1, label=label)
        ax.set_ylabel(f"{result.law.name} gains")
    else:
        for j in range(result.tau.shape[1]):
            ax.plot(result.t, result.tau[:, j], lw=1, label=f"joint {j + 1}")
        ax.set_ylabel("motor torque [N·m]")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax = axes[2]
    err = result.end_effector[:, :2] - result.desired[:, :2]
    ax.plot(result.t, np.hypot(err[:, 0], err[:, 1]), lw=1, label="vs desired")
    err = result.end_effector[:, :2] - result.reference[:, :2]
    ax.plot(result.t, np.hypot(err[:, 0], err[:, 1]), lw=1, label="vs reference model")
    for tc in result.corner_times[result.corner_times <= result.t[-1]]:
        ax.axvline(tc, color="grey", lw=0.5, ls=":")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position error [m]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax = axes[3]
    n = result.model.n_links
    q, qm = result.x[:, :n], result.x[:, 2 * n:3 * n]
    for j in range(n):
        ax.plot(result.t, 1e3 * (qm[:, j] - q[:, j]), lw=1, label=f"torsion {j + 1}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("joint torsion $q_m - q$ [mrad]")
    twin = ax.twinx()
    for j in range(n):
        twin.plot(result.t, q[:, j], lw=0.6, ls="--", color=f"C{j}", alpha=0.5)
    twin.set_ylabel("link angles $q$ [rad] (dashed)")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, out, dpi=110)
    plt.close(fig)
    return out


def torque_comparison_figure(runs: dict[str, SimResult], joint: int, title: str,
                             out: Path) -> Path:
    """One joint's torque under several laws (paper Figs. 8 and 9)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 4))
    for label, r in runs.items():
        ax.plot(r.t, r.tau[:, joint], lw=1, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"joint {joint + 1} torque [N·m]")
    ax.set_title(title)
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save_figure(fig, out, dpi=110)
    plt.close(fig)
    return out


def stability_maps_figure(maps, trajectories: dict, bounds, out: Path) -> Path:
    """Constant-gain stability maps (spectral abscissa over K_p × K_d), one panel per
    plant, with the integral gains (K_Ie11, K_Ie13) of that plant's long run drawn over
    them and the box of the bounded adaptation."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(maps), figsize=(5.2 * len(maps), 4.6), squeeze=False)
    for ax, m in zip(axes[0], maps):
        a = np.clip(m.abscissa, -2.0, 2.0)
        mesh = ax.pcolormesh(m.kd, m.kp, a, cmap="RdBu_r", vmin=-2, vmax=2, shading="auto")
        if min(m.abscissa.shape) >= 2 and (m.abscissa.min() < 0 < m.abscissa.max()):
            ax.contour(m.kd, m.kp, m.abscissa, levels=[0.0], colors="k", linewidths=1.2)
        traj = trajectories.get(m.label)
        if traj is not None:
            ax.plot(traj[:, 1], traj[:, 0], "-", color="orange", lw=0.8,
                    label="$K_{Ie}$ of the long run")
            ax.plot(traj[-1, 1], traj[-1, 0], "x", color="orange", ms=8)
        if bounds is not None:
            ax.plot([0, bounds[1], bounds[1]], [bounds[0], bounds[0], 0], "g--", lw=1.2,
                    label="bound of the projection")
        ax.set_xlabel("$K_d$ [N·s/m]")
        ax.set_ylabel("$K_p$ [N/m]")
        ax.set_title(f"{m.label}: max Re λ, $K_v$ = {m.kv:g}")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper right")
    fig.colorbar(mesh, ax=axes[0].tolist(), label="spectral abscissa [1/s] (clipped ±2)")
    save_figure(fig, out, dpi=100)
    plt.close(fig)
    return out
