"""The paper reproduction: every scenario of Section VI, our numbers beside the paper's.

``reproduce(out_dir)`` runs the scenarios under the calibrated interpretation
(``scenarios.calibrated()``, found by ``fjm calibrate``), and writes

* ``report.md``: per scenario and corner the paper's overshoot, ours and the difference;
  peak torques against the paper; the settings used and why; the errata;
* ``results.json``: the same numbers (schema in the README);
* the figures as PNG: Figs. 4–5 (model curves) and 6–15 (closed loop).
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

import casadi as ca

from . import __version__
from .figures import draw_model_figures
from .paper import ERRATA, FIT_SCENARIOS, SCENARIOS
from .plots import path_figure, torque_comparison_figure
from .scenarios import CALIBRATION_FILE, Interpretation, Outcome, calibrated, run_scenario

__all__ = ["reproduce", "scenario_record"]

#: beyond the paper: the nonlinear scenarios again with the energy-consistent coupling
SENSITIVITY = tuple(dataclasses.replace(s, name=f"{s.name}_energy", rotor_coupling="energy",
                                        title=s.title + " (energy coupling)",
                                        figures="(beyond the paper)")
                    for s in SCENARIOS if s.model == "nonlinear")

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


def scenario_record(o: Outcome) -> dict:
    """One entry of results.json."""
    sc, ref, m = o.scenario, o.settings.reference, o.metrics
    return {
        "name": sc.name, "title": sc.title, "figures": sc.figures, "model": sc.model,
        "stiffness": sc.stiffness, "rotor_coupling": sc.rotor_coupling,
        "controller": sc.law, "repetitions": sc.repetitions,
        "tracks": o.settings.tracks.value,
        "reference": {"form": ref.form.value, "wn": ref.wn, "xi": ref.xi,
                      "initial": ref.initial.value},
        "corners": list(sc.corners),
        "overshoot_m": [round(v, 4) for v in o.quoted_overshoot],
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


def reproduce(out_dir: Path, interpretation: Interpretation | None = None, *,
              only: list[str] | None = None, figures: bool = True, progress=_stderr,
              **sim_options) -> dict:
    """Run the scenarios, write report.md, results.json and the figures into ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    interp = interpretation or calibrated()
    chosen = [s for s in SCENARIOS + SENSITIVITY if only is None or s.name in only]
    if only is not None:
        unknown = set(only) - {s.name for s in SCENARIOS + SENSITIVITY}
        if unknown:
            allowed = ", ".join(s.name for s in SCENARIOS + SENSITIVITY)
            raise ValueError(f"unknown scenario(s) {sorted(unknown)}; allowed: {allowed}")
    t0 = time.perf_counter()
    outcomes = []
    for k, sc in enumerate(chosen, 1):
        progress(f"reproduce: [{k}/{len(chosen)}] {sc.name} ({sc.title})")
        outcomes.append(run_scenario(sc, interp, **sim_options))
    written = []
    if figures:
        progress("reproduce: drawing figures")
        written += draw_model_figures(out_dir)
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
    results = {
        "generated_by": f"fjm reproduce (fjmodel {__version__}, casadi {ca.__version__})",
        "interpretation": _interpretation_record(interp),
        "simulation": {"integrator": sim_options.get("integrator", "cvodes"),
                       **{k: v for k, v in sim_options.items() if k != "integrator"}},
        "scenarios": [scenario_record(o) for o in outcomes],
        "figures": [p.name for p in written],
        "seconds": round(time.perf_counter() - t0, 2),
    }
    (out_dir / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    (out_dir / "report.md").write_text(_markdown(results, interp))
    progress(f"reproduce: wrote {out_dir / 'report.md'} ({results['seconds']} s)")
    return results


def _interpretation_record(interp: Interpretation) -> dict:
    return {"elbow": interp.elbow.value, "nonadaptive": interp.nonadaptive.as_dict(),
            "adaptive": interp.adaptive.as_dict(),
            "source": str(CALIBRATION_FILE.name)}


def _calibration_summary() -> dict | None:
    try:
        return json.loads(CALIBRATION_FILE.read_text())
    except FileNotFoundError:
        return None


def _fmt(v, digits=3) -> str:
    return "–" if v is None else f"{v:.{digits}f}"


def _markdown(results: dict, interp: Interpretation) -> str:
    lines = ["# Reproduction of Section VI", "",
             f"Generated by {results['generated_by']} in {results['seconds']} s. "
             "Every number below is computed by that command; the paper's numbers are quoted "
             "from its text.", "", "## Overshoot at each direction change", "",
             "| scenario | figure | corner | paper [m] | ours [m] | difference [m] | "
             "relative | closest approach to the corner [m] |",
             "|---|---|---|---|---|---|---|---|"]
    for s in results["scenarios"]:
        for i, (ours, paper) in enumerate(zip(s["overshoot_m"], s["paper"]["overshoot_m"])):
            corner = i + 1 if s["repetitions"] == 1 else f"3rd of rep. {i + 1}"
            fit = " (fitted)" if s["fitted"] else ""
            lines.append(f"| {s['name']}{fit} | {s['figures']} | {corner} | {paper:.3f} | "
                         f"{ours:.3f} | {ours - paper:+.3f} | {(ours - paper) / paper:+.1%} | "
                         f"{s['corner_distance_m'][i]:.3f} |")
    lines += ["", "## Peak motor torques", "",
              "| scenario | paper, initial [N·m] | ours, initial [N·m] | paper, later [N·m] | "
              "ours, later [N·m] (at t [s]) |", "|---|---|---|---|---|"]
    for s in results["scenarios"]:
        p0, p1 = s["paper"]["peak_torque_Nm"], s["paper"]["peak_torque_after_transient_Nm"]
        ours1 = ", ".join(f"{v:.1f} ({t:.2f})" for v, t in
                          zip(s["peak_torque_after_transient_Nm"],
                              s["peak_torque_after_transient_time_s"]))
        lines.append(f"| {s['name']} | {', '.join(f'{v:g}' for v in p0) or '–'} | "
                     f"{', '.join(f'{v:.2f}' for v in s['peak_torque_Nm'])} | "
                     f"{', '.join(f'{v:g}' for v in p1) or '–'} | {ours1} |")
    notes = [s for s in results["scenarios"] if s["note"]]
    lines += [""] + [f"Note ({s['name']}): {s['note']}" for s in notes]
    lines += ["", "'Later' is the peak after the first quarter of the first side (the initial "
              "step from rest); the paper says only 'thereafter'.", ""]
    lines += _settings_section(interp)
    lines += ["## Errata found while reproducing", ""] + [f"- {e}" for e in ERRATA] + [""]
    figs = results["figures"]
    if figs:
        lines += ["## Figures", ""] + [f"![{f}]({f})" for f in figs] + [""]
    return "\n".join(lines)


def _settings_section(interp: Interpretation) -> list[str]:
    cal = _calibration_summary()
    na, ad = interp.nonadaptive, interp.adaptive
    lines = ["## Settings and interpretations", "",
             f"- Elbow of the initial configuration: **{interp.elbow.value}**.",
             f"- Nonadaptive law tracks the **{na.tracks.value}**"
             + (f" (reference {na.as_dict()['reference']})" if na.tracks.value == "reference"
                else "") + ".",
             f"- Adaptive law tracks the **{ad.tracks.value}**; reference model "
             f"{ad.as_dict()['reference']}.",
             "- Nonlinear scenarios use rotor_coupling = as_printed (eq. 16 exactly); the "
             "`_energy` rows rerun them with the energy-consistent coupling.",
             "- Square centred on the base (corners 8.91 m out of a 9 m reach), "
             "counterclockwise from rest at the lower-right corner; q = q_m at rest.", ""]
    if cal:
        lines += [f"These settings come from `fjm calibrate` ({cal['search']['candidates']} "
                  f"candidates, fitted on {', '.join(cal['search']['fit_scenarios'])}): "
                  "best score (RMS relative difference over the fitted numbers) per law "
                  "and elbow:", ""]
        lines += [f"- {k}: {v} (grid)" for k, v in cal["per_elbow"].items()]
        lines += [f"- chosen, after refinement: {law} {cal['fit'][law]['score']:.4f}"
                  for law in ("nonadaptive", "adaptive")]
        lines += ["", "Each reading of the unknowns, with how many of its runs diverged and "
                  "its best score:", "", "| law / reading | runs | diverged | best score |",
                  "|---|---|---|---|"]
        for k, e in cal["evidence"].items():
            if "diverged" in e:
                lines.append(f"| {k} | {e['runs']} | {e['diverged']} | "
                             f"{_fmt(e['best_score'])} |")
        lines.append("")
        for law in ("nonadaptive", "adaptive"):
            e = cal["evidence"].get(f"{law}/overshoots_within_20pct")
            if e:
                lines.append(f"- {law}: {e['runs']} grid readings put all three overshoots "
                             f"within 20 % of the paper's; the largest later torque peak among "
                             f"them is {e['max_peak_torque_after_Nm']} N·m (paper: "
                             f"{e['paper_peak_torque_after_Nm']} N·m).")
        lines.append("")
    return lines
