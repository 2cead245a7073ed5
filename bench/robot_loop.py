"""The Panda's closed loop in `make bench`: a warm compiled ``simulate_robot`` of a 10-s
pick-and-place (examples/robots/panda_pick_place.toml) under joint-space MSAC beside what
a user would otherwise write, scipy's LSODA with Pinocchio's ``aba`` as the plant and the
same law in numpy; each at the loosest tolerance whose tip path is within 1e-6 m of a
reference (cvodes at rtol 1e-11), measured side by side in one run; writes
BENCHMARKS-robot.md.

    python -m bench.robot_loop
"""

from __future__ import annotations

import platform
import time
from pathlib import Path

import numpy as np

import fjmodel as fj
from fjmodel.core.urdf import example_urdf
from fjmodel.sim.joint_moves import read_joint_trajectory
from fjmodel.sim.robot_run import simulate_robot

ROOT = Path(__file__).resolve().parents[1]
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
ACCURACY_M = 1e-6
TOLERANCES = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)


def _setup():
    path = example_urdf("panda")
    robot = fj.load_robot(path, drives=ROOT / "examples" / "robots" / "panda_drives.toml",
                          locked=FINGERS)
    model = fj.build_model("linear", robot)
    moves = read_joint_trajectory(ROOT / "examples" / "robots" / "panda_pick_place.toml", 7)
    return path, robot, model, moves, fj.joint_gains(model, "msac", moves.start)


def scipy_pinocchio_loop(path, robot, model, moves, gains):
    """The loop a user writes: numpy MSAC (the law of ``control.joint_space``, its
    ceilings and reference form included), the minimum-jerk command, Pinocchio's ABA for the links and the
    rotor equation, integrated by ``solve_ivp(method="LSODA")``. Returns
    run(rtol, atol, t_eval) -> (q at t_eval, number of right-hand sides)."""
    import pinocchio as pin
    from scipy.integrate import solve_ivp
    full = pin.buildModelFromUrdf(str(path))
    pm = pin.buildReducedModel(full, [full.getJointId(j) for j in FINGERS], pin.neutral(full))
    pm.gravity.linear = np.array(robot.gravity, dtype=float)
    data = pm.createData()
    n = robot.n_joints
    d = robot.drives
    K, D = np.array([x.stiffness for x in d]), np.array([x.damping for x in d])
    B = np.array([x.rotor_inertia * x.gear_ratio ** 2 for x in d])
    limit = np.array([x.torque_limit for x in d])
    g = gains
    gpp, gpi, gdp, gdi, kv, kp_max, kd_max = (np.array(v) for v in (
        g.gamma_pp, g.gamma_pi, g.gamma_dp, g.gamma_di, g.kv, g.kp_max, g.kd_max))
    segments = moves.segments()

    def command(t):
        for t0, t1, c in segments:
            if t <= t1:
                break
        T = t1 - t0
        s = min(max((t - t0) / T, 0.0), 1.0)
        a, b = c[:n], c[n:2 * n]
        h = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
        dh = (30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4) / T
        ddh = (60 * s - 180 * s ** 2 + 120 * s ** 3) / T ** 2
        return a + (b - a) * h, (b - a) * dh, (b - a) * ddh

    calls = [0]

    def rhs(t, X):
        calls[0] += 1
        q, v, qm, vm = X[:n], X[n:2 * n], X[2 * n:3 * n], X[3 * n:4 * n]
        qr, vr, kip, kid = X[4 * n:5 * n], X[5 * n:6 * n], X[6 * n:7 * n], X[7 * n:]
        qd, dqd, _ = command(t)
        G = pin.computeGeneralizedGravity(pm, data, q)
        e, de = qr - q, dqd - v
        kp = np.minimum(gpp * e * e + kip, kp_max)
        kd = np.minimum(gdp * de * de + kid, kd_max)
        rp, rd = gpi * e * e - g.sigma_p * kip, gdi * de * de - g.sigma_d * kid
        rp = np.where(kip >= kp_max, np.minimum(rp, 0.0), rp)
        rd = np.where(kid >= kd_max, np.minimum(rd, 0.0), rd)
        tau = np.clip(kp * e + kd * de + g.gc * G + kv * (v - vm), -limit, limit)
        spring = K * (qm - q) + D * (vm - v)
        a = pin.aba(pm, data, q, v, spring)
        feed = dqd if g.form.value == "feedforward" else 0.0
        return np.concatenate([v, a, vm, (tau - spring) / B, vr,
                               g.wn ** 2 * (qd - qr) + 2 * g.xi * g.wn * (feed - vr), rp, rd])

    x0 = model.rest_state(moves.start)
    X0 = np.concatenate([x0, moves.start, np.zeros(n), np.zeros(2 * n)])

    def run(rtol, atol, t_eval):
        calls[0] = 0
        sol = solve_ivp(rhs, (0.0, moves.duration), X0, method="LSODA", t_eval=t_eval,
                        rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(sol.message)
        return sol.y[:n].T, calls[0]
    return run


def measure() -> dict:
    path, robot, model, moves, gains = _setup()
    ref = simulate_robot(model, moves, gains, rtol=1e-11, atol=1e-13, integrator="cvodes")
    position = model.frame_functions(robot.task_frame)["position"].map(len(ref.t))
    P = np.tile(model.p[:, None], (1, len(ref.t)))

    def tip(q):
        return np.asarray(position(np.asarray(q).T, P))
    tip_ref = tip(ref.x[:, :7])

    def error(q):
        return float(np.linalg.norm(tip(q) - tip_ref, axis=0).max())
    rows = {}
    for tol in TOLERANCES:                       # ours: warm (built once), best of 5
        simulate_robot(model, moves, gains, rtol=tol, atol=tol * 1e-2)
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            run = simulate_robot(model, moves, gains, rtol=tol, atol=tol * 1e-2)
            times.append(time.perf_counter() - t0)
        err = error(run.x[:, :7])
        if err <= ACCURACY_M:
            rows["ours"] = dict(rtol=tol, error=err, seconds=min(times), calls=None)
            break
    loop = scipy_pinocchio_loop(path, robot, model, moves, gains)
    for tol in TOLERANCES:
        t0 = time.perf_counter()
        q, calls = loop(tol, tol * 1e-2, ref.t)
        seconds = time.perf_counter() - t0
        err = error(q)
        if err <= ACCURACY_M:
            rows["scipy"] = dict(rtol=tol, error=err, seconds=seconds, calls=calls)
            break
    return dict(rows=rows, metrics=ref.metrics(), duration=moves.duration)


def section(result: dict) -> list[str]:
    ours, scipy = result["rows"]["ours"], result["rows"]["scipy"]
    m = result["metrics"]
    return [
        "## The Panda's closed loop: compiled simulate_robot vs scipy LSODA + Pinocchio",
        "",
        f"A {result['duration']:g}-s pick-and-place (examples/robots/panda_pick_place.toml) "
        "of the elastic-joint Panda under joint-space MSAC (gains by the rule; the run's "
        f"largest joint error {m['max_error_rad']:.4f} rad, reached: {m['reached']}). "
        f"Each at the loosest rtol of {', '.join(f'{t:g}' for t in TOLERANCES)} (atol = "
        f"rtol/100) whose tip path is within {ACCURACY_M:g} m of cvodes at rtol 1e-11; "
        "ours warm (built once, best of 5), scipy's one run. Python "
        f"{platform.python_version()}, {platform.machine()}.",
        "",
        "| loop | rtol | tip error [m] | right-hand sides | seconds |",
        "|---|---|---|---|---|",
        f"| fjmodel `simulate_robot` (compiled, Dormand–Prince) | {ours['rtol']:g} | "
        f"{ours['error']:.1e} | (in C) | {ours['seconds']:.3f} |",
        f"| scipy `solve_ivp` LSODA, Pinocchio `aba` + numpy law | {scipy['rtol']:g} | "
        f"{scipy['error']:.1e} | {scipy['calls']} | {scipy['seconds']:.2f} |",
        "",
        f"Ratio: **{scipy['seconds'] / ours['seconds']:.0f}×** (target ≥ 20×).",
    ]


def main() -> int:
    lines = ["# Benchmarks: a spatial robot's closed loop", "",
             "Written by `python -m bench.robot_loop` (in `make bench`).", ""]
    lines += section(measure())
    text = "\n".join(lines) + "\n"
    from fjmodel.files import write_text
    write_text(ROOT / "BENCHMARKS-robot.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
