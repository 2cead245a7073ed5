"""Figures 4 and 5 of the paper: the nonlinear joint stiffness and the friction curve.

Both curves are evaluated through the model's own CasADi Functions (derived from the
energies), not retyped: Fig. 4 is k(q, q_m)(q_m − q) of eq. (18) against the torsion
q_m − q, beside Spong's linear k (q_m − q); Fig. 5 is f(q̇) of eq. (14). Beyond the
paper: the long runs' gains and frozen-gain spectral abscissa (``long_run_figure``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.choices import Choice
from ..core.mapping import evaluate_columns
from ..core.models import build_model
from ..core.params import ArmParameters, paper_parameters
from ..sim.plots import save_figure

__all__ = ["ModelFigure", "stiffness_figure", "friction_figure", "draw_model_figures",
           "long_run_figure"]


class ModelFigure(Choice):
    STIFFNESS = "stiffness"
    FRICTION = "friction"

    label = classmethod(lambda cls: "figure")

    @classmethod
    def parse_list(cls, text: str) -> list["ModelFigure"]:
        return [cls.parse(item) for item in filter(None, (s.strip() for s in text.split(",")))]


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _on_columns(model, name: str, *columns: np.ndarray) -> np.ndarray:
    """The model's Function ``name`` at every column of ``columns`` (each n_links × N), the
    model's parameters last: one evaluation, not N (its output, n_links × N)."""
    return evaluate_columns(model.functions[name], columns[0].shape[1], *columns, model.p)[0]


def _first_joint(model, values: np.ndarray) -> np.ndarray:
    """Columns of the model's joints (n_links × N): ``values`` at joint 1, zero elsewhere."""
    out = np.zeros((model.n_links, len(values)))
    out[0] = values
    return out


def _first_joint_torque(model, torsions: np.ndarray) -> np.ndarray:
    """k(q, q_m)(q_m − q) of joint 1 at q = 0, q_m = (torsion, 0, …), each torsion."""
    zeros = np.zeros((model.n_links, len(torsions)))
    return _on_columns(model, "stiffness_torque", zeros, _first_joint(model, torsions))[0]


def stiffness_figure(path: Path, params: ArmParameters | None = None) -> Path:
    """Fig. 4: joint torque against torsion; and, near zero torsion, its departure from
    Spong's linear spring (the soft-windup saddle of eq. 13 plus the cubic term)."""
    plt = _pyplot()
    params = params or paper_parameters()
    nonlinear = build_model("nonlinear", params)
    linear = build_model("linear", params)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    k = params.joints[0].stiffness
    delta = np.linspace(-1.0, 1.0, 801)
    tk = _first_joint_torque(nonlinear, delta)
    tl = _first_joint_torque(linear, delta)
    axes[0].plot(delta, tk, label="nonlinear, eq. (18)")
    axes[0].plot(delta, tl, "--", label=f"linear, k = {k:g} N·m/rad")
    axes[0].set_ylabel("joint torque [N·m]")
    small = np.linspace(-0.08, 0.08, 801)
    diff = _first_joint_torque(nonlinear, small) - _first_joint_torque(linear, small)
    axes[1].plot(small, diff, label="nonlinear − linear")
    axes[1].set_ylabel("torque difference [N·m]")
    for ax in axes:
        ax.set_xlabel("joint torsion $q_m - q$ [rad]")
        ax.grid(True, alpha=0.3)
        ax.legend()
    axes[0].set_title("Nonlinear joint stiffness (Fig. 4)")
    axes[1].set_title("Soft-windup region (cubic and saddle terms)")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def friction_figure(path: Path, params: ArmParameters | None = None) -> Path:
    """Fig. 5: Makkar friction torque against link velocity."""
    plt = _pyplot()
    params = params or paper_parameters()
    model = build_model("nonlinear", params)
    v = np.linspace(-0.1, 0.1, 1601)
    f = _on_columns(model, "friction", _first_joint(model, v))[0]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(v, f)
    ax.set_xlabel(r"link velocity $\dot{q}$ [rad/s]")
    ax.set_ylabel("friction torque [N·m]")
    ax.set_title("Makkar friction, eq. (14) (Fig. 5)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


_DRAW = {ModelFigure.STIFFNESS: ("fig04_stiffness.png", stiffness_figure),
         ModelFigure.FRICTION: ("fig05_friction.png", friction_figure)}


def draw_model_figures(out_dir: Path, which: list[ModelFigure] | None = None,
                       params: ArmParameters | None = None) -> list[Path]:
    """Draw the requested figures into ``out_dir``; returns the paths written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [draw(out_dir / name, params)
            for fig, (name, draw) in _DRAW.items() if which is None or fig in which]


def long_run_figure(runs, out: Path) -> Path:
    """Per plant: the integral gains over the long run (paper law; bounded law dashed)
    and the frozen-gain spectral abscissa, with the divergence time marked."""
    plt = _pyplot()
    names = list(dict.fromkeys(r.scenario.name for r in runs))
    fig, axes = plt.subplots(2, len(names), figsize=(5.2 * len(names), 7), squeeze=False)
    for j, name in enumerate(names):
        top, bottom = axes[0][j], axes[1][j]
        for r in (r for r in runs if r.scenario.name == name):
            style = "-" if r.bounds is None else "--"
            tag = "paper" if r.bounds is None else "bounded"
            k = r.result.law_state
            top.plot(r.result.t, k[:, 0], style, lw=0.8, color="C0", label=f"$K_{{Ie11}}$ {tag}")
            top.plot(r.result.t, k[:, 2], style, lw=0.8, color="C2", label=f"$K_{{Ie13}}$ {tag}")
            bottom.plot(r.abscissa_t, r.abscissa, style, lw=0.8,
                        color="C3" if r.bounds is None else "C7", label=tag)
            if r.diverged_at is not None:
                for ax in (top, bottom):
                    ax.axvline(r.diverged_at, color="r", lw=0.8, ls=":")
        top.set_title(f"{name}: integral gains")
        top.set_ylabel("$K_{Ie}$ [N/m, N·s/m]")
        top.legend(fontsize=7)
        bottom.axhline(0.0, color="k", lw=0.6)
        bottom.set_ylim(-1.5, 1.0)
        bottom.set_xlabel("t [s]")
        bottom.set_ylabel("frozen-gain max Re λ [1/s]")
        bottom.legend(fontsize=7)
        for ax in (top, bottom):
            ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save_figure(fig, out, dpi=100)
    plt.close(fig)
    return out
