"""The paper's comparison with the Slotine–Li law (Section VI, last paragraph, ref. [56]), rerun.

The paper quotes, for SLI on "the same linear joint stiffness model": "similar overshoots
(0.078, 0.100, and 0.110 m), but ... sustained oscillations that fail to properly converge
to a steady-state value along each side", and peak torques of 5.0·10⁶ / 1.6·10⁶ N·m.
Ref. [56]'s gains and reading are not in the paper, so the numbers can be compared in
kind, not digit for digit. Here SLI (``control.sli``) runs on the k = 500, k = 200 and
nonlinear plants beside MSAC and the nonadaptive law (each in the library's reading),
tracking the same signal as MSAC (the reference model's position, the command's
velocity), from θ̂(0) = 0.5 θ.

Gains by a stated rule (``gain_rule``): over the grid ``GAIN_GRID`` (Λ × K_D × Γ), the
combination that completes one lap on all three plants with the smallest worst-case
overshoot; it gives the ``SliSettings`` defaults (a test reruns the rule). The sensitivity
table moves each gain alone by the factors of ``SENSITIVITY``.

Measured beside the overshoots: peak torques and torque rates, and the sustained
oscillation ``sim.metrics.side_oscillations`` (RMS distance to each side over its second
half).
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np

from ..control.msac import MsacSettings
from ..control.nonadaptive import NonadaptiveSettings
from ..control.settings import Tracks
from ..control.sli import SliSettings
from ..sim.metrics import evaluate, lateral_error, side_oscillations
from ..sim.simulate import SimulationDiverged, simulate
from ..sim.trajectory import square
from .longrun import scenario_model
from .paper import scenario
from .scenarios import Interpretation

__all__ = ["sli_comparison_figure", "COMPARISON_PLANTS", "GAIN_GRID", "SENSITIVITY", "PAPER_SLI_OVERSHOOT_M",
           "PAPER_SLI_PEAK_TORQUE_NM", "sli_settings", "run_row", "gain_rule",
           "compare_laws", "sensitivity", "comparison"]

#: the plants of the comparison: (label, the Section VI scenario whose plant it is)
COMPARISON_PLANTS = (("k500", "linear_adaptive"), ("k200", "uncertain_adaptive"),
                     ("nonlinear", "nonlinear_adaptive"))
#: what the paper quotes for SLI (ref. [56]): the three corners' overshoots [m] (of the
#: linear k = 500 run, the format of its MSAC figures) and the peak torques [N·m]
PAPER_SLI_OVERSHOOT_M = (0.078, 0.100, 0.110)
PAPER_SLI_PEAK_TORQUE_NM = (5.0e6, 1.6e6)
#: the gain rule's grid
GAIN_GRID = {"lam": (3.0, 5.0, 7.0, 10.0), "kd": (20.0, 40.0, 80.0), "gamma": (0.1, 1.0, 10.0)}
#: one gain at a time, times these factors (the others at their defaults)
SENSITIVITY = {"lam": (0.5, 1.5), "kd": (0.5, 2.0), "gamma": (10.0, 100.0)}


def sli_settings(interpretation: Interpretation, **gains) -> SliSettings:
    """SLI on the interpretation's MSAC reading (same tracked signal), its elbow."""
    tracks = interpretation.for_law("msac").tracks
    elbow = 1.0 if interpretation.elbow.value == "up" else -1.0
    return SliSettings(tracks=tracks, elbow=elbow, **gains)


def _run(plant: str, settings, interpretation: Interpretation, **sim_options):
    """One lap of one law on one plant (a ``SimResult``; raises ``SimulationDiverged``)."""
    model = scenario_model(scenario(dict(COMPARISON_PLANTS)[plant]))
    law = settings.law.name
    reference = interpretation.for_law("msac" if law == "sli" else law).reference
    return simulate(model, square(), settings, reference, elbow=interpretation.elbow,
                    **sim_options)


def run_row(plant: str, settings, interpretation: Interpretation, runs: dict | None = None,
            **sim_options) -> dict:
    """One law on one plant, one lap: its figures, or its divergence. ``runs``: a dict that
    receives the run (or a diverged run's samples before it) under (plant, law)."""
    law = settings.law.name
    row = {"plant": plant, "law": law}
    try:
        run = _run(plant, settings, interpretation, **sim_options)
    except SimulationDiverged as err:
        if runs is not None:
            runs[plant, law] = err.partial
        return {**row, "diverged_at_s": round(err.t, 3), "cause": err.reason}
    if runs is not None:
        runs[plant, law] = run
    m = evaluate(run)
    osc = side_oscillations(run.t, run.end_effector[:, :2], run.path)
    row.update({"overshoot_m": [round(v, 4) for v in m.overshoot_m],
                "peak_torque_Nm": [round(v, 2) for v in m.peak_torque_Nm],
                "peak_torque_rate_Nm_s": [round(v, 1) for v in m.peak_torque_rate_Nm_s],
                "side_oscillation_m": [round(v, 4) for v in osc],
                "rms_error_desired_m": round(m.rms_error_desired_m, 4)})
    if law == "sli":
        theta = run.law_state
        row["theta_change"] = round(float(np.max(np.abs(theta[-1] - theta[0])
                                                 / np.maximum(np.abs(theta[0]), 1e-9))), 4)
    return row


def _worst_overshoot(rows: list[dict]) -> float:
    if any("diverged_at_s" in r for r in rows):
        return np.inf
    return max(max(r["overshoot_m"]) for r in rows)


def gain_rule(interpretation: Interpretation, progress=lambda msg: None,
              **sim_options) -> tuple[dict, list]:
    """(the rule's gains, every grid point's worst overshoot): the combination of
    ``GAIN_GRID`` that completes the lap on the three plants with the smallest worst-case
    overshoot."""
    table = []
    combos = list(itertools.product(*GAIN_GRID.values()))
    for k, values in enumerate(combos, 1):
        gains = dict(zip(GAIN_GRID, values))
        if k % 12 == 1:
            progress(f"reproduce: SLI gain grid [{k}/{len(combos)}]")
        rows = [run_row(p, sli_settings(interpretation, **gains), interpretation,
                        **sim_options) for p, _ in COMPARISON_PLANTS]
        table.append({**gains, "worst_overshoot_m": _worst_overshoot(rows)})
    best = min(table, key=lambda r: r["worst_overshoot_m"])
    return {k: best[k] for k in GAIN_GRID}, table


def compare_laws(interpretation: Interpretation, sli: SliSettings | None = None,
                 runs: dict | None = None, **sim_options) -> list[dict]:
    """Nonadaptive, MSAC and SLI on each plant (the library's readings and defaults);
    ``runs`` receives the runs (``run_row``)."""
    sli = sli or sli_settings(interpretation)
    laws = [NonadaptiveSettings(tracks=interpretation.for_law("nonadaptive").tracks),
            MsacSettings(tracks=interpretation.for_law("msac").tracks), sli]
    return [run_row(plant, settings, interpretation, runs, **sim_options)
            for plant, _ in COMPARISON_PLANTS for settings in laws]


def sensitivity(interpretation: Interpretation, sli: SliSettings | None = None,
                **sim_options) -> list[dict]:
    """SLI with one gain moved at a time (``SENSITIVITY``), on every plant."""
    base = sli or sli_settings(interpretation)
    rows = []
    for name, factors in SENSITIVITY.items():
        for f in factors:
            settings = replace(base, **{name: getattr(base, name) * f})
            for plant, _ in COMPARISON_PLANTS:
                rows.append({"gain": name, "value": getattr(settings, name),
                             **run_row(plant, settings, interpretation, **sim_options)})
    return rows


def comparison(interpretation: Interpretation, progress=lambda msg: None,
               runs: dict | None = None, **sim_options) -> dict:
    """The record ``fjm reproduce`` writes: the laws side by side, the sensitivity, the
    paper's quoted numbers; ``runs`` receives the side-by-side runs (for the figure)."""
    progress("reproduce: the Slotine-Li comparison")
    sli = sli_settings(interpretation)
    rows = compare_laws(interpretation, sli, runs, **sim_options)
    progress("reproduce: SLI sensitivity to Lambda, K_D, Gamma")
    return {"sli_gains": {"lam": sli.lam, "kd": sli.kd, "gamma": sli.gamma, "kv": sli.kv,
                          "prior_fraction": sli.prior_fraction,
                          "tracks": Tracks.parse(sli.tracks).value},
            "rows": rows, "sensitivity": sensitivity(interpretation, sli, **sim_options),
            "paper": {"overshoot_m": list(PAPER_SLI_OVERSHOOT_M),
                      "peak_torque_Nm": list(PAPER_SLI_PEAK_TORQUE_NM)}}


def sli_comparison_figure(runs: dict, out):
    """Per plant: the distance to the side and the joint-1 torque of each law, from the
    runs ``comparison`` collected ({(plant, law): SimResult or None})."""
    from ..sim.plots import save_figure
    from .figures import _pyplot
    plt = _pyplot()
    laws = list(dict.fromkeys(law for _, law in runs))
    fig, axes = plt.subplots(2, len(COMPARISON_PLANTS), figsize=(15, 7), squeeze=False)
    for j, (plant, _) in enumerate(COMPARISON_PLANTS):
        top, bottom = axes[0][j], axes[1][j]
        for k, law in enumerate(laws):
            run = runs.get((plant, law))
            if run is None:
                continue
            pos = run.end_effector[:, :2]
            top.plot(run.t, lateral_error(run.t, pos, run.path), lw=0.8, color=f"C{k}",
                     label=law)
            bottom.plot(run.t, run.tau[:, 0], lw=0.8, color=f"C{k}", label=law)
        top.set_title(f"{plant}: distance to the side")
        top.set_ylabel("[m] (jumps at corners: the side changes)")
        top.set_ylim(-0.3, 0.3)
        bottom.set_title(f"{plant}: joint 1 torque")
        bottom.set_ylabel("[N·m]")
        bottom.set_xlabel("t [s]")
        for ax in (top, bottom):
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, out, dpi=100)
    plt.close(fig)
    return out
