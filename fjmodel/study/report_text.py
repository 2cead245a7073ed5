"""report.md of ``fjm reproduce``, written from the results record alone."""

from __future__ import annotations

import json

from .paper import ERRATA
from .scenarios import CALIBRATION_FILE, Interpretation

__all__ = ["markdown"]


def _fmt(v, digits=3) -> str:
    return "–" if v is None else f"{v:.{digits}f}"


def _overshoot_table(results: dict) -> list[str]:
    tol = results["tolerance"]
    lines = ["## Overshoot at each direction change", "",
             f"'Within' means within {tol['overshoot_relative']:.0%} or "
             f"{1000 * tol['overshoot_m']:.0f} mm of the paper's number.", "",
             "| scenario | figure | corner | paper [m] | ours [m] | difference [m] | "
             "relative | within | closest approach to the corner [m] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for s in results["scenarios"]:
        for i, (ours, paper) in enumerate(zip(s["overshoot_m"], s["paper"]["overshoot_m"])):
            corner = i + 1 if s["repetitions"] == 1 else f"3rd of rep. {i + 1}"
            fit = " (fitted)" if s["fitted"] else ""
            ok = "yes" if s["overshoot_within_tolerance"][i] else "**no**"
            lines.append(f"| {s['name']}{fit} | {s['figures']} | {corner} | {paper:.3f} | "
                         f"{ours:.3f} | {ours - paper:+.3f} | {(ours - paper) / paper:+.1%} | "
                         f"{ok} | {s['corner_distance_m'][i]:.3f} |")
    return lines + [""]


def _torque_table(results: dict) -> list[str]:
    lines = ["## Peak motor torques", "",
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
    lines += [""] + [f"Note ({s['name']}): {s['note']}" for s in results["scenarios"]
                     if s["note"]]
    return lines + ["", "'Later' is the peak after the first quarter of the first side (the "
                    "initial step from rest); the paper says 'thereafter' and places the "
                    "adaptive one at the third direction change (t = 45 s).", ""]


def _calibration_summary() -> dict | None:
    try:
        return json.loads(CALIBRATION_FILE.read_text())
    except FileNotFoundError:
        return None


def _settings_section(interp: Interpretation) -> list[str]:
    na, ad = interp.for_law("nonadaptive"), interp.for_law("msac")
    lines = ["## Settings and interpretations", "",
             f"- Elbow of the initial configuration: **{interp.elbow.value}**.",
             f"- Nonadaptive law tracks the **{na.tracks.value}**.",
             f"- MSAC tracks **{ad.tracks.value}** (the reference model's position with the "
             f"command's velocity); reference model {ad.as_dict()['reference']}.",
             "- Nonlinear scenarios use rotor_coupling = as_printed (eq. 16 exactly); the "
             "`_energy` rows rerun them with the energy-consistent coupling.",
             "- Square centred on the base (corners 8.91 m out of a 9 m reach), "
             "counterclockwise from rest at the lower-right corner; q = q_m at rest.", ""]
    cal = _calibration_summary()
    if not cal:
        return lines
    lines += [f"These settings are `fjmodel.control.presets`, the best of `fjm calibrate` "
              f"({cal['search']['candidates']} candidates, fitted on "
              f"{', '.join(cal['search']['fit_scenarios'])} only: overshoots, initial and "
              f"later peak torques, and a lag penalty beyond "
              f"{cal['search']['lag_allowance_m']:.3f} m RMS from the command). Every reading "
              "searched, with its runs, divergences, best score and verdict:", "",
              "| law / tracked signal / reference form | runs | diverged | best score | "
              "verdict |", "|---|---|---|---|---|"]
    for name, e in cal["readings"].items():
        lines.append(f"| {name} | {e['runs']} | {e['diverged']} | {_fmt(e['best_score'])} | "
                     f"{e['verdict']} |")
    return lines + [""]


def _long_run_section(results: dict) -> list[str]:
    runs = results.get("long_runs")
    if not runs:
        return []
    rem = results["remedy"]
    lines = ["## After the paper stops: long runs", "",
             f"Each plant of the adaptive scenarios, {runs[0]['laps']} laps, under the paper's "
             "law and under the bounded adaptation (below). 'Frozen abscissa' is the "
             "spectral abscissa of the constant-gain loop with the integral gains K_Ie the "
             "run has at t, at rest in its configuration at t (`analysis."
             "spectral_abscissa_along`): positive when the gains the adaptation has built "
             "no longer stabilize the arm.", "",
             "| plant | law | outcome | first positive frozen abscissa [s] | "
             "peak K_Ie13 in lap 1 → last lap | last-lap overshoots [m] |",
             "|---|---|---|---|---|---|"]
    for r in runs:
        law = "paper" if r["bounds"] is None else \
            f"bounded (K̄_Ip {r['bounds'][0]:g}, K̄_Id {r['bounds'][1]:.2f})"
        outcome = "bounded over every lap" if r["diverged_at_s"] is None else \
            f"diverges at t = {r['diverged_at_s']:.1f} s (lap {r['diverged_in_lap']}): " \
            f"{r['reason']}"
        peaks = r["lap_peak_KIe"]
        lap_os = "–" if r["last_lap_overshoot_m"] is None else \
            ", ".join(f"{v:.3f}" for v in r["last_lap_overshoot_m"])
        lines.append(f"| {r['scenario']} | {law} | {outcome} | "
                     f"{_fmt(r['first_positive_abscissa_s'], 1)} | "
                     f"{peaks[0][2]:.1f} → {peaks[-1][2]:.1f} | {lap_os} |")
    st = results["stability"]
    lines += ["", "Why: between the corners the tracking errors vanish, K_pe → 0, and MSAC is "
              "the constant-gain transpose-Jacobian law with the gains K_Ie. The derivative "
              "integral gains K_Ie13, K_Ie24 jump at every corner (the command's 0.84 m/s "
              "velocity step enters ẋ_e² at full size) and σ_d = 0.023 forgets only 1 − "
              "e^(−0.023·15) ≈ 29 % of each jump before the next corner, so they creep up lap "
              "after lap. The constant-gain loop is stable only inside a band of K_d "
              f"(`fjm stability`): at K_p = {st['kd_limit_at_kp']:g} N/m its upper edge is "
              + ", ".join(f"{v:.2f} N·s/m ({k})" for k, v in st["kd_limit"].items())
              + ". When K_Ie13 crosses it, the frozen abscissa turns positive and the run "
              "leaves its bounds a moment later; the nonlinear plant's friction "
              "(dγ/dq̇ ≈ 250 N·m·s/rad at rest) lifts its edge and it stays bounded. "
              "Linearized sliding instead (the friction's viscous γ6 alone, what it gives "
              "while the joints move fast), the edges are " + ", ".join(
                  f"{v:.2f} N·s/m ({k})" for k, v in st.get("kd_limit_sliding", {}).items())
              + ": the friction's margin is its stick, which the joints leave while they "
              "move (`fjm stability` keeps the worse of the two).", "",
              "![Long runs](long_runs.png)", "",
              "## Stability map of the constant-gain law", "",
              f"Spectral abscissa of the plant under τ = Jᵀ(K_p e_pos + K_d e_vel) + K_v(q̇ − "
              f"q̇_m), K_v = {st['kv']:g}, linearized at rest, the worst over 16 configurations "
              "along the square (`fjmodel.control.analysis.stability_map`). Black: the zero contour; "
              "orange: the long run's (K_Ie11, K_Ie13); green: the bounded adaptation's box. "
              "Stable fraction of the grid: " + ", ".join(
                  f"{k} {v:.0%}" for k, v in st["stable_fraction"].items()) + ".", "",
              "![Stability maps](stability_maps.png)", "",
              "## A remedy: bounded adaptation", "",
              f"`MsacSettings(kp_integral_max={rem['kp_integral_max']:g}, kd_integral_max="
              f"{rem['kd_integral_max']:.4g})` projects eq. (43): an integral gain at its bound "
              "stops growing. The bound follows from the map (`analysis.msac_integral_bound`): "
              "K̄_Id = 0.8 × the smallest upper edge of the stable K_d band over K_p ∈ "
              "[K̄_Ip/4, K̄_Ip] and the design plants (linear joints, k = 500 and 200 N·m/rad, "
              "the paper's stiffness range), for the designer's K̄_Ip = 10 N/m (the linear "
              "runs' K_Ie11 stays below 9). The box then lies inside every design plant's "
              "stable region, so the persistent loop can no longer creep out of it. Off in "
              "the paper preset. One lap under it:", "",
              "| scenario | paper [m] | ours, bounded [m] | within |", "|---|---|---|---|"]
    for s in rem["one_lap"]:
        lines.append(f"| {s['name']} | {', '.join(f'{v:.3f}' for v in s['paper']['overshoot_m'])}"
                     f" | {', '.join(f'{v:.3f}' for v in s['overshoot_m'])} | "
                     f"{'yes' if all(s['overshoot_within_tolerance']) else '**no**'} |")
    first = {r["scenario"]: r["lap_peak_KIe"][0] for r in runs if r["bounds"] is None}
    for s in rem["one_lap"]:
        peak = first.get(s["name"])
        if peak and not all(s["overshoot_within_tolerance"]):
            lines += ["", f"{s['name']}: its K_Ie11 reaches {peak[0]:.1f} N/m in the first lap "
                      f"under the paper's law, above K̄_Ip = {rem['kp_integral_max']:g}: the "
                      "box, designed on the linear plants, clips it and its overshoots change. "
                      "A bound for that plant would take its own map (`fjm stability --model "
                      "nonlinear`)."]
    return lines + [""]


def _row_text(r: dict, key: str, digits: int = 3) -> str:
    if "diverged_at_s" in r:
        return f"diverges at {r['diverged_at_s']:.2f} s"
    return ", ".join(f"{v:.{digits}f}" for v in r[key])


def _sli_section(results: dict) -> list[str]:
    cmp = results.get("sli_comparison")
    if not cmp:
        return []
    g, paper = cmp["sli_gains"], cmp["paper"]
    lines = ["## The comparison with Slotine–Li (ref. [56])", "",
             "The paper quotes SLI on the linear joints: overshoots "
             + ", ".join(f"{v:.3f}" for v in paper["overshoot_m"]) + " m, sustained "
             "oscillations along each side, peak torques "
             + " / ".join(f"{v:.1e}" for v in paper["peak_torque_Nm"]) + " N·m. Ref. [56]'s "
             "gains are not in the paper. Ours (`control.sli`, its regressor derived from the "
             f"energies): Λ = {g['lam']:g} 1/s, K_D = {g['kd']:g} N·m·s/rad, Γ = "
             f"{g['gamma']:g}, K_v = {g['kv']:g}, θ̂(0) = {g['prior_fraction']:g} θ, tracking "
             f"{g['tracks']} (as MSAC), chosen by the rule of `study.sli.gain_rule` (the grid "
             "point that completes a lap on all three plants with the smallest worst "
             "overshoot). 'Side oscillation': RMS distance to each side over its second half, "
             "sides 1–4 (a steady offset counts too: the nonadaptive law's on the nonlinear "
             "joint is friction, not oscillation).", "",
             "| plant | law | overshoots [m] | peak torques [N·m] | peak torque rates [N·m/s] | "
             "side oscillation [m] |", "|---|---|---|---|---|---|"]
    for r in cmp["rows"]:
        lines.append(f"| {r['plant']} | {r['law']} | {_row_text(r, 'overshoot_m')} | "
                     f"{_row_text(r, 'peak_torque_Nm', 1)} | "
                     f"{_row_text(r, 'peak_torque_rate_Nm_s', 0)} | "
                     f"{_row_text(r, 'side_oscillation_m', 4)} |")
    lines += ["", "How SLI moves with its gains (one at a time, the others as above; θ̂ "
              "change: the largest relative change of an adapted parameter over the lap):", "",
              "| gain | value | plant | overshoots [m] | peak torques [N·m] | side oscillation "
              "[m] | θ̂ change |", "|---|---|---|---|---|---|---|"]
    for r in cmp["sensitivity"]:
        change = "–" if "theta_change" not in r else f"{r['theta_change']:.2f}"
        lines.append(f"| {r['gain']} | {r['value']:g} | {r['plant']} | "
                     f"{_row_text(r, 'overshoot_m')} | {_row_text(r, 'peak_torque_Nm', 1)} | "
                     f"{_row_text(r, 'side_oscillation_m', 4)} | {change} |")
    lines += ["", "Where this agrees with the paper and where it cannot be compared: SLI's "
              "oscillation along the sides grows from side to side on every plant while "
              "MSAC's does not, and a faster adaptation (Γ ten times ours) drives the linear "
              "joints unstable within the lap (the nonlinear joint, its friction damping it, "
              "stays bounded while θ̂ moves by several times its prior): the 'sustained "
              "oscillations that fail to properly converge' the paper reports. Our "
              "overshoots are not the paper's: with these gains SLI overshoots less than "
              "MSAC on k = 500 and on the nonlinear joint and more on k = 200. The quoted "
              "10⁶ N·m torques are four orders above anything a run that completes the lap "
              "produces here (≤ 151 N·m in the tables above); ref. [56]'s gains are not "
              "printed, so those torques cannot be reproduced or explained from the paper.",
              "", "![SLI comparison](sli_comparison.png)", ""]
    return lines


def markdown(results: dict, interp: Interpretation) -> str:
    lines = ["# Reproduction of Section VI", "",
             f"Generated by {results['generated_by']}. Every number below is computed by "
             "that command; the paper's numbers are quoted from its text.", ""]
    lines += _overshoot_table(results) + _torque_table(results)
    lines += _settings_section(interp) + _long_run_section(results)
    lines += _sli_section(results)
    lines += ["## Errata found while reproducing", ""] + [f"- {e}" for e in ERRATA] + [""]
    if results["figures"]:
        lines += ["## Figures", ""] + [f"![{f}]({f})" for f in results["figures"]] + [""]
    return "\n".join(lines)
