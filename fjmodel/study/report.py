"""The paper reproduction: every scenario of Section VI, our numbers beside the paper's,
and what happens after the paper's 60 s.

``reproduce(out_dir)`` runs the scenarios under the paper's interpretation
(``scenarios.paper_interpretation()``, found by ``fjm calibrate``), the long runs and the
stability analysis (``longrun``, ``analysis``), and writes

* ``report.md`` (``report_text``): per scenario and corner the paper's overshoot, ours and
  the difference; peak torques; the settings used and the readings rejected, with why;
  the long runs, the stability maps and the bounded adaptation; the errata;
* ``results.json``: the same numbers (schema in the README); no wall time, so that two
  runs write the same bytes;
* the figures as PNG: Figs. 4–5 (model curves), 6–15 (closed loop), the long runs and the
  stability maps.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

from .. import __version__
from ..files import replacing_dir
from ..control.analysis import kd_limit, stability_map
from ..control.presets import PAPER_KP
from ..core.energies import RotorCoupling
from ..sim.plots import path_figure, stability_maps_figure, torque_comparison_figure
from .figures import draw_model_figures, long_run_figure
from .longrun import (LONG_RUN_LAPS, LONG_RUN_SCENARIOS, long_runs, scenario_model,
                      square_configurations, summary)
from .paper import FIT_SCENARIOS, SCENARIOS, scenario
from .report_text import markdown
from .scenarios import Interpretation, Outcome, paper_interpretation, run_scenario
from .sli import comparison, sli_comparison_figure

__all__ = ["reproduce", "scenario_record", "TOLERANCE_M", "TOLERANCE_REL"]

#: beyond the paper: the nonlinear scenarios again with the energy-consistent coupling
SENSITIVITY = tuple(dataclasses.replace(s, name=f"{s.name}_energy",
                                        rotor_coupling=RotorCoupling.ENERGY,
                                        title=s.title + " (energy coupling)",
                                        figures="(beyond the paper)")
                    for s in SCENARIOS if s.rotor_coupling is RotorCoupling.AS_PRINTED)
#: an overshoot reproduces the paper's when within 3 % or 3 mm of it
TOLERANCE_REL, TOLERANCE_M = 0.03, 0.003
#: the stability maps' grid [N/m] × [N·s/m]; the K_d limit is quoted at the paper's
#: nonadaptive K_p = 7, chosen "within the variation range of the adaptive gains"
MAP_KP = np.linspace(0.0, 40.0, 41)
MAP_KD = np.linspace(0.0, 40.0, 81)

_FIGURE_NAMES = {
    "linear_nonadaptive": "fig06_nonadaptive_linear.png",
    "linear_adaptive": "fig07_adaptive_linear.png",
    "linear_nonadaptive_5x": "fig10_nonadaptive_linear_5x.png",
    "linear_adaptive_5x": "fig11_adaptive_linear_5x.png",
    "uncertain_nonadaptive": "fig12_nonadaptive_k200.png",
    "uncertain_adaptive": "fig13_adaptive_k200.png",
    "nonlinear_nonadaptive": "fig14_nonadaptive_nonlinear.png",
    "nonlinear_adaptive": "fig15_adaptive_nonlinear.png",
}


def _stderr(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _within(ours: float, paper: float) -> bool:
    return abs(ours - paper) <= max(TOLERANCE_M, TOLERANCE_REL * paper)


def scenario_record(o: Outcome) -> dict:
    """One entry of results.json."""
    sc, ref, m = o.scenario, o.reading.reference, o.metrics
    return {
        "name": sc.name, "title": sc.title, "figures": sc.figures, "model": sc.model.value,
        "stiffness": sc.stiffness, "rotor_coupling": sc.rotor_coupling.value,
        "controller": sc.law.name, "repetitions": sc.repetitions,
        "tracks": o.reading.tracks.value,
        "reference": ref.as_dict(),
        "corners": list(sc.corners),
        "overshoot_m": [round(v, 4) for v in o.quoted_overshoot],
        "overshoot_within_tolerance": [_within(a, b) for a, b in
                                       zip(o.quoted_overshoot, sc.paper_overshoot_m)],
        "overshoot_all_corners_m": [round(v, 4) for v in m.overshoot_m],
        "corner_distance_m": [round(m.corner_distance_m[i], 4) for i in sc.corners],
        "peak_torque_Nm": [round(v, 3) for v in m.peak_torque_Nm],
        "peak_torque_time_s": m.peak_torque_time_s,
        "peak_torque_after_transient_Nm": [round(v, 3) for v in m.peak_torque_after_transient_Nm],
        "peak_torque_after_transient_time_s": m.peak_torque_after_transient_time_s,
        "rms_error_desired_m": round(m.rms_error_desired_m, 4),
        "rms_error_reference_m": round(m.rms_error_reference_m, 4),
        "peak_torque_rate_Nm_s": [round(v, 2) for v in m.peak_torque_rate_Nm_s],
        "peak_gains": [round(v, 3) for v in m.peak_gains],
        "paper": {"overshoot_m": list(sc.paper_overshoot_m),
                  "peak_torque_Nm": list(sc.paper_peak_torque_Nm or []),
                  "peak_torque_after_transient_Nm": list(sc.paper_peak_torque_after_Nm or [])},
        "fitted": sc.name in FIT_SCENARIOS,
        "note": sc.note,
    }


def _selected(only: list[str] | None) -> list:
    every = SCENARIOS + SENSITIVITY
    if only is None:
        return list(every)
    unknown = set(only) - {s.name for s in every}
    if unknown:
        raise ValueError(f"unknown scenario(s) {sorted(unknown)}; allowed: "
                         f"{', '.join(s.name for s in every)}")
    return [s for s in every if s.name in only]


def _scenario_figures(outcomes: list[Outcome], out_dir: Path) -> list[Path]:
    written = []
    for o in outcomes:
        name = _FIGURE_NAMES.get(o.scenario.name)
        if name:
            written.append(path_figure(o.result, f"{o.scenario.title} ({o.scenario.figures})",
                                       out_dir / name))
    pair = {o.scenario.name: o.result for o in outcomes
            if o.scenario.name in ("linear_nonadaptive", "linear_adaptive")}
    if len(pair) == 2:
        for j, fig in ((0, "fig08_joint1_torque.png"), (1, "fig09_joint2_torque.png")):
            written.append(torque_comparison_figure(
                {"nonadaptive": pair["linear_nonadaptive"],
                 "adaptive": pair["linear_adaptive"]}, j,
                f"Joint {j + 1} control torque (Fig. {8 + j})", out_dir / fig))
    return written


def _beyond_the_paper(interp: Interpretation, laps: int, progress, out_dir: Path | None,
                      **sim_options) -> tuple[dict, list[Path]]:
    """Long runs, stability maps and the bounded adaptation: records and figures."""
    runs, bounds = long_runs(interp, laps, progress=progress, **sim_options)
    progress("reproduce: stability maps")
    maps, limits, sliding = [], {}, {}
    for name in LONG_RUN_SCENARIOS:      # the friction at rest, as the narrative reads it;
        model = scenario_model(scenario(name))      # sliding beside it (the worse case)
        maps.append(stability_map(model, MAP_KP, MAP_KD,
                                  square_configurations(model, interp, 16), label=name,
                                  friction="at_rest"))
        q = square_configurations(model, interp)
        limits[name] = round(kd_limit(model, PAPER_KP, q, friction="at_rest"), 3)
        sliding[name] = round(kd_limit(model, PAPER_KP, q, friction="sliding"), 3)
    progress("reproduce: one lap of each plant under the bounded adaptation")
    gain_options = {"kp_integral_max": bounds[0], "kd_integral_max": bounds[1]}
    bounded = [scenario_record(run_scenario(scenario(name), interp, gain_options=gain_options,
                                            **sim_options)) for name in LONG_RUN_SCENARIOS]
    record = {"long_runs": [summary(r) for r in runs],
              "stability": {"kv": maps[0].kv, "kp_grid": MAP_KP.tolist(),
                            "kd_grid": MAP_KD.tolist(), "kd_limit_at_kp": PAPER_KP,
                            "kd_limit": limits, "kd_limit_sliding": sliding,
                            "stable_fraction": {m.label: round(float(m.stable.mean()), 4)
                                                for m in maps}},
              "remedy": {"kp_integral_max": round(bounds[0], 4),
                         "kd_integral_max": round(bounds[1], 4),
                         "one_lap": bounded}}
    figures = []
    if out_dir is not None:
        figures.append(long_run_figure(runs, out_dir / "long_runs.png"))
        trajectories = {r.scenario.name: r.result.law_state[:, [0, 2]]
                        for r in runs if r.bounds is None}
        figures.append(stability_maps_figure(maps, trajectories, bounds,
                                             out_dir / "stability_maps.png"))
    return record, figures


def _check_out_dir(out_dir: Path) -> None:
    """The output folder is replaced whole: it must be new, empty, or an earlier output."""
    if out_dir.exists() and (not out_dir.is_dir() or (
            any(out_dir.iterdir()) and not (out_dir / "results.json").exists())):
        raise ValueError(f"--out {out_dir}: exists and is not an earlier fjm reproduce output "
                         "(no results.json); give a new or empty folder")
    # the output is built beside it and renamed into place: that folder must take files
    # now, before any scenario runs (not after minutes of work)
    parent = out_dir.resolve().parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    import os
    import tempfile
    try:
        if not os.access(parent, os.W_OK):
            raise PermissionError("not writable")
        tempfile.TemporaryDirectory(dir=parent).cleanup()
    except OSError as err:
        raise ValueError(f"--out {out_dir}: its folder {parent} cannot take the output "
                         f"({getattr(err, 'strerror', None) or err})") from None


def reproduce(out_dir: Path, interpretation: Interpretation | None = None, *,
              only: list[str] | None = None, figures: bool = True, long: bool = True,
              laps: int = LONG_RUN_LAPS, progress=_stderr, compare: bool | None = None,
              **sim_options) -> dict:
    """Run the scenarios (and, with ``long``, the long runs and the stability analysis;
    with ``compare``, default ``long``, the comparison with Slotine–Li, ``study.sli``);
    write report.md, results.json and the figures into ``out_dir``.

    Everything is written into a temporary sibling folder that replaces ``out_dir`` only
    once complete: an interrupted run leaves the previous output whole, never a mix.
    """
    out_dir = Path(out_dir)
    chosen = _selected(only)
    _check_out_dir(out_dir)
    interp = interpretation or paper_interpretation()
    t0 = time.perf_counter()
    outcomes = []
    for k, sc in enumerate(chosen, 1):
        progress(f"reproduce: [{k}/{len(chosen)}] {sc.name} ({sc.title})")
        outcomes.append(run_scenario(sc, interp, **sim_options))
    with replacing_dir(out_dir) as tmp:
        written = []
        if figures:
            progress("reproduce: drawing figures")
            written += draw_model_figures(tmp) + _scenario_figures(outcomes, tmp)
        beyond = {}
        if compare if compare is not None else long:
            runs: dict = {}
            beyond["sli_comparison"] = comparison(interp, progress, runs, **sim_options)
            if figures:
                written.append(sli_comparison_figure(runs, tmp / "sli_comparison.png"))
        if long:
            record, figs = _beyond_the_paper(interp, laps, progress, tmp if figures else None,
                                             **sim_options)
            beyond.update(record)
            written += figs
        results = {
            "generated_by": f"fjm reproduce (fjmodel {__version__}, casadi {ca.__version__})",
            "interpretation": {**interp.as_dict(), "source": "fjmodel.control.presets"},
            "simulation": {"integrator": (outcomes[0].result.integrator.value if outcomes
                                          else sim_options.get("integrator", "auto")),
                           **{k: v for k, v in sim_options.items() if k != "integrator"}},
            "tolerance": {"overshoot_relative": TOLERANCE_REL, "overshoot_m": TOLERANCE_M},
            "scenarios": [scenario_record(o) for o in outcomes],
            **beyond,
            "figures": [p.name for p in written],
        }
        (tmp / "results.json").write_text(json.dumps(results, indent=1) + "\n")
        (tmp / "report.md").write_text(markdown(results, interp))
    progress(f"reproduce: wrote {out_dir / 'report.md'} "
             f"({time.perf_counter() - t0:.1f} s)")
    return results
