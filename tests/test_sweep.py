"""Monte-Carlo sweeps on Dask: seeded runs, streamed Parquet parts, resumption, divergence
rows, and a worker killed mid-sweep losing and duplicating nothing."""

import os
import signal
import threading
import time
from pathlib import Path

from importlib.util import find_spec

import numpy as np
import pytest

from fjmodel.cli import main
from fjmodel.sim.sweep import (Distribution, SweepSpec, load_sweep, read_results, run_one,
                               sweep)

#: the C builds, the wheel, the FMUs and the long runs: make test, not make test-fast.
#: Dask and pyarrow are looked up, not imported, at collection (distributed's import cost
#: each test worker about a second there)
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(find_spec("distributed") is None or find_spec("pyarrow") is None,
                                 reason="the sweep extra (dask.distributed, pyarrow) is not "
                                        "installed")]


def _local_cluster():
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    return cluster, Client(cluster)


SPEC = SweepSpec(runs=40, seed=7, model="linear", controller="nonadaptive", t_end=20.0,
                 vary={"joints.stiffness": Distribution("uniform", (300.0, 700.0)),
                       "links.mass": Distribution("normal", (1.5075, 0.05))})


@pytest.fixture(scope="module")
def client():
    cluster, c = _local_cluster()
    yield c
    c.close()
    cluster.close()


def test_a_run_is_its_seed(client):
    a, b = run_one(SPEC, 3), run_one(SPEC, 3)
    assert a == b and a["status"] == "ok" and 300 <= a["vary:joints.stiffness"] <= 700
    assert run_one(SPEC, 4)["vary:joints.stiffness"] != a["vary:joints.stiffness"]


def test_sweep_writes_every_run_once_and_resumes(client, tmp_path):
    r = sweep(SPEC, tmp_path, client=client, batch_size=5, progress=False)
    t = read_results(tmp_path)
    assert r.written == 40 and t.column("run").to_pylist() == list(range(40))
    assert (tmp_path / "summary.json").exists() and (tmp_path / "histogram.png").exists()
    first = t.to_pylist()
    for part in sorted(tmp_path.glob("part-*.parquet"))[::3]:      # an interrupted sweep
        part.unlink()
    r2 = sweep(SPEC, tmp_path, client=client, batch_size=5, progress=False)
    assert r2.skipped_batches == 5 and repr(read_results(tmp_path).to_pylist()) == repr(first)
    other = SweepSpec(runs=41, seed=7, model="linear", controller="nonadaptive")
    with pytest.raises(ValueError, match="holds another sweep"):
        sweep(other, tmp_path, client=client, progress=False)


def test_a_diverging_run_is_a_row(client, tmp_path):
    spec = SweepSpec(runs=4, seed=1, model="linear", controller="msac", laps=2,
                     vary={"joints.stiffness": Distribution("uniform", (180.0, 200.0))})
    sweep(spec, tmp_path, client=client, batch_size=2, progress=False)
    rows = read_results(tmp_path).to_pylist()
    assert [r["status"] for r in rows] == ["diverged"] * 4
    assert all(60 < r["diverged_at_s"] < 120 and r["cause"] for r in rows)
    assert all(np.isnan(r["overshoot_max_m"]) for r in rows)


def test_killing_a_worker_loses_and_duplicates_no_run(tmp_path):
    cluster, c = _local_cluster()
    try:
        spec = SweepSpec(runs=120, seed=2, model="linear", controller="nonadaptive",
                         t_end=30.0, vary={"joints.stiffness": Distribution("uniform",
                                                                            (300.0, 700.0))})
        pids = list(c.run(os.getpid).values())
        killed = []

        def kill_one():
            while len(list(tmp_path.glob("part-*.parquet"))) < 2:
                time.sleep(0.01)
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])
        threading.Thread(target=kill_one, daemon=True).start()
        r = sweep(spec, tmp_path, client=c, batch_size=4, progress=False)
        runs = read_results(tmp_path).column("run").to_pylist()
        assert killed and r.written == 120 and runs == list(range(120))
        assert len(set(runs)) == len(runs)
    finally:
        c.close()
        cluster.close()


def test_the_spec_file_and_the_cli(tmp_path, capsys):
    spec = load_sweep(Path(__file__).resolve().parents[1] / "examples" / "sweeps" /
                      "stiffness_uncertainty.toml")
    assert spec.runs == 1000 and spec.vary["joints.stiffness"].args == (200.0, 800.0)
    f = tmp_path / "s.toml"
    f.write_text('runs = 6\nseed = 1\nmodel = "linear"\ncontroller = "nonadaptive"\n'
                 't_end = 10.0\n[vary]\n"joints.stiffness" = {uniform = [400.0, 600.0]}\n')
    assert main(["sweep", str(f), "--out", str(tmp_path / "o"), "--workers", "1",
                 "--batch-size", "3", "--no-progress"]) == 0
    assert "6/6 runs" in capsys.readouterr().out
    for text, msg in (('runs = 0', "runs = 0"), ('runs = 5\nspeed = 1', "unknown key 'speed'"),
                      ('runs = 5\n[vary]\n"joints.k" = {gauss = [1, 2]}', "distribution 'gauss'"),
                      ('runs = 5\n[vary]\n"arms.k" = {uniform = [1, 2]}', "allowed groups"),
                      ('runs = 5\n[vary]\n"joints.k" = {uniform = [2, 1]}', "low end")):
        f.write_text(text)
        with pytest.raises(ValueError, match=msg):
            load_sweep(f)


EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_a_sweep_of_your_arm_with_its_gains(client, tmp_path):
    """Before: the sweep ran the paper's 12.6 m square on any arm (every run invalid)."""
    spec = SweepSpec(runs=4, seed=3, model="linear", controller="nonadaptive", t_end=2.0,
                     params=str(EXAMPLES / "arms" / "vertical_3link.toml"),
                     settings=str(EXAMPLES / "settings" / "vertical_3link_nonadaptive.toml"),
                     vary={"joints[2].stiffness": Distribution("uniform", (1500.0, 2500.0)),
                           "settings.kd": Distribution("uniform", (40.0, 60.0))})
    sweep(spec, tmp_path, client=client, batch_size=2, progress=False)
    rows = read_results(tmp_path).to_pylist()
    assert [r["status"] for r in rows] == ["ok"] * 4, rows[0]["cause"]
    assert all(40 <= r["vary:settings.kd"] <= 60 for r in rows)


def test_an_all_invalid_sweep_fails_naming_why(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text('runs = 3\nmodel = "linear"\ncontroller = "nonadaptive"\nt_end = 1.0\n'
                 '[vary]\n"joints.stiffness" = {uniform = [-20.0, -10.0]}\n')
    assert main(["sweep", str(f), "--out", str(tmp_path / "o"), "--workers", "1",
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "every run of the sweep is invalid: Joint.stiffness = -" in err and \
        "allowed range (0, 1e+09]" in err


@pytest.mark.parametrize("vary, says", [
    ('"joints.stifness" = {uniform = [1.0, 2.0]}', "Joint has no field 'stifness'; allowed: "
                                                    "stiffness, a1"),
    ('"settings.gamma" = {uniform = [1.0, 2.0]}', "MsacSettings has no field 'gamma'"),
    ('"joints[5].a2" = {uniform = [1.0, 2.0]}', r"the arm has 2 joints \(indices 0 to 1\)"),
    ('"reference.omega" = {uniform = [1.0, 2.0]}', "ReferenceSettings has no field 'omega'"),
    # fields the runs' model never reads: refused, not swept silently to no effect
    ('model = "nonlinear"\n[vary]\n"joints.stiffness" = {uniform = [300.0, 700.0]}',
     "the nonlinear model does not read Joint.stiffness on this arm: its draws would "
     "change no run"),
    ('model = "linear"\n[vary]\n"friction.gamma1" = {uniform = [0.1, 0.5]}',
     r"the linear model does not read Friction.gamma1 on this arm .friction_scope = "
     "'nonlinear'.: its draws"),
    ('model = "linear"\n[vary]\n"joints[1].a1" = {uniform = [1.0, 2.0]}',
     "the linear model does not read Joint.a1")])
def test_a_bad_vary_key_is_refused_when_the_file_is_read(tmp_path, vary, says):
    """Before: a 36-line traceback after the cluster had started."""
    f = tmp_path / "s.toml"
    f.write_text(f'runs = 3\n{"" if vary.startswith("model") else "[vary]"}\n{vary}\n')
    with pytest.raises(ValueError, match=says):
        load_sweep(f)


def test_resume_checks_the_contents_of_its_files(client, tmp_path):
    """Before: a resumed sweep of an edited parameter file mixed two arms silently."""
    arm = tmp_path / "arm.toml"
    arm.write_text((EXAMPLES / "arms" / "paper_2link.toml").read_text())
    spec = SweepSpec(runs=2, model="linear", controller="nonadaptive", t_end=1.0,
                     params=str(arm))
    sweep(spec, tmp_path / "o", client=client, batch_size=1, progress=False)
    (tmp_path / "o" / "part-000001.parquet").unlink()
    arm.write_text(arm.read_text().replace("mass = 1.5075", "mass = 1.6", 1))
    with pytest.raises(ValueError, match=r"the contents of params = .*arm.toml changed"):
        sweep(spec, tmp_path / "o", client=client, batch_size=1, progress=False)


class _Stop(Exception):
    pass


def test_ten_million_runs_stream_with_few_tasks_in_flight(client, tmp_path):
    """Before: the client submitted every batch up front (400,000 futures for 1e7 runs) and
    grew 14 MB/s before the first result."""
    seen = []

    class Stream:
        def write(self, text):
            seen.append(len(client.futures))
            raise _Stop

        def flush(self):
            pass
    spec = SweepSpec(runs=10_000_000, model="linear", controller="nonadaptive", t_end=0.05)
    t0 = time.time()
    with pytest.raises(_Stop):
        sweep(spec, tmp_path, client=client, batch_size=1, progress=Stream(), figure=False)
    assert time.time() - t0 < 30 and seen and seen[0] <= 16


ROBOT_SWEEP = Path(__file__).resolve().parents[1] / "examples" / "sweeps" / \
    "panda_drives_uncertainty.toml"


def test_a_robots_sweep_draws_the_plant_and_keeps_the_law(client, tmp_path):
    """A URDF robot's sweep: each run's plant is the drawn robot (stiffness, a body's mass
    with its inertia scaled), the law the nominal design; a run is its seed, a nominal
    draw is simulate_robot's own run, and the sweep writes every run once."""
    import dataclasses

    from fjmodel.sim.robot_run import simulate_robot
    from fjmodel.sim.sweep import _robot_base, _robot_plant
    spec = dataclasses.replace(load_sweep(ROBOT_SWEEP), runs=6, t_end=3.0)
    a, b = run_one(spec, 2), run_one(spec, 2)
    assert a == b and a["status"] == "ok" and 3500 <= a["vary:drives[0].stiffness"] <= 10500
    model, gains, moves = _robot_base(spec)
    P = _robot_plant(spec, {k.removeprefix("vary:"): v for k, v in a.items()
                            if k.startswith("vary:")})
    names = __import__("fjmodel.core.spatial", fromlist=["x"]).parameter_names(model.robot)
    assert P[names.index("k_1")] == a["vary:drives[0].stiffness"]
    m7 = names.index("m_7")
    ratio = a["vary:bodies[6].mass"] / model.p[m7]
    np.testing.assert_allclose(P[m7:m7 + 10], model.p[m7:m7 + 10] * ratio, rtol=1e-14)
    assert P[names.index("k_5")] == model.p[names.index("k_5")]        # not drawn
    run = simulate_robot(model, moves, gains, t_end=3.0, rtol=spec.rtol, atol=spec.atol,
                         plant=P)
    assert run.metrics()["max_tip_error_m"] == pytest.approx(a["max_tip_error_m"], rel=1e-12)
    nominal = dataclasses.replace(spec, vary={"drives[0].stiffness": Distribution(
        "fixed", (7000.0,))})                          # the nominal value drawn
    assert run_one(nominal, 0)["max_tip_error_m"] == simulate_robot(
        model, moves, gains, t_end=3.0, rtol=spec.rtol, atol=spec.atol).metrics()[
        "max_tip_error_m"]
    r = sweep(spec, tmp_path, client=client, batch_size=2, progress=False)
    table = read_results(tmp_path)
    assert r.written == 6 and sorted(table.column("run").to_pylist()) == list(range(6))
    assert (tmp_path / "histogram.png").exists()
    import json
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary["metrics"]) >= {"max_tip_error_m", "peak_torque_Nm", "reached"}


def test_a_robots_impossible_draw_is_an_invalid_row():
    """A drawn drive or body that ``Drive`` or ``Body`` would refuse in a file: the row
    says so in one line; the sweep goes on."""
    import dataclasses
    base = dataclasses.replace(load_sweep(ROBOT_SWEEP), runs=2, t_end=0.5)
    for vary, says in (({"drives[1].stiffness": Distribution("fixed", (-5.0,))}, "stiffness"),
                       ({"bodies[6].mass": Distribution("fixed", (0.0,))}, "mass")):
        row = run_one(dataclasses.replace(base, vary=vary), 0)
        assert row["status"] == "invalid" and says in row["cause"], row
        assert "\n" not in row["cause"] and np.isnan(row["max_tip_error_m"])


@pytest.mark.parametrize("change, says", [
    ({"vary": {"joints.stiffness": Distribution("fixed", (1.0,))}},
     "allowed groups drives, bodies (a robot's sweep)"),
    ({"vary": {"drives.spring": Distribution("fixed", (1.0,))}}, "a drive has no field"),
    ({"vary": {"drives[7].damping": Distribution("fixed", (1.0,))}}, "the robot has 7 drives"),
    ({"vary": {"bodies[7].mass": Distribution("fixed", (1.0,))}}, "the robot has 7 bodies"),
    ({"vary": {"bodies.com": Distribution("fixed", (1.0,))}}, "a body's field is mass"),
    ({"controller": "sli", "space": "task"}, "the task-space laws are nonadaptive, msac"),
    ({"settings": "g.toml"}, "takes its gains by the rule"),
    ({"trajectory": None}, "give trajectory = MOVES.toml"),
    ({"model": "stiff"}, "allowed rigid, linear, nonlinear")])
def test_a_robots_sweep_refuses_bad_keys_in_one_line(change, says):
    import dataclasses
    base = load_sweep(ROBOT_SWEEP)
    with pytest.raises(ValueError) as err:
        dataclasses.replace(base, **change)
    assert says in str(err.value) and "\n" not in str(err.value), err.value


@pytest.mark.parametrize("controller, setting", [("nonadaptive", "kd"), ("msac", "kv")])
def test_a_batch_is_each_draw_alone_bit_for_bit(controller, setting):
    """The batched path (one RunBatch per worker: the loop and the path prepared once, each
    run's bounds and figures taken in C) gives each draw the row it gets alone, bit for bit, and the
    row of simulate + evaluate (run_one) to 1e-12; a draw that diverges or is refused in
    the batch gets run_one's row, which names why."""
    from fjmodel.sim.sweep import run_batch
    spec = SweepSpec(runs=8, seed=3, model="linear", controller=controller, t_end=20.0,
                     rtol=1e-6, atol=1e-8,
                     vary={"joints.stiffness": Distribution("uniform", (300.0, 700.0)),
                           f"settings.{setting}": Distribution("choice", (10.0, 30.0)),
                           "links.mass": Distribution("normal", (1.5, 0.8))})
    batch = run_batch(spec, 0, 8)
    alone = [run_batch(spec, k, 1)[0] for k in range(8)]
    assert batch == alone
    statuses = {r["status"] for r in batch}
    assert "ok" in statuses and statuses - {"ok"}, statuses    # both paths exercised
    for row in batch:
        ref = run_one(spec, row["run"])
        assert row.keys() == ref.keys() and row["status"] == ref["status"]
        for key, v in row.items():
            if isinstance(v, float) and not np.isnan(v):
                assert v == pytest.approx(ref[key], rel=1e-12, abs=0.0), key
            else:
                assert v == ref[key] or (v != v and ref[key] != ref[key]), key


def test_a_nonlinear_sweep_of_the_paper_arm_is_the_papers_model_batched(monkeypatch):
    """Every draw keeps the base arm's rotor coupling (the paper's as_printed on the
    paper's arm): a draw of the paper's own stiffness is fjm simulate's nonlinear run, and
    every run batches in the base's compiled loop (with the coupling chosen per draw, each
    drawn arm was 'another arm', energy-coupled, and every run fell back to simulate)."""
    import fjmodel.sim.sweep as sweeps
    from fjmodel import build_model
    from fjmodel.sim.metrics import evaluate
    from fjmodel.sim.simulate import simulate
    spec = SweepSpec(runs=3, seed=5, model="nonlinear", controller="msac", t_end=5.0,
                     rtol=1e-6, atol=1e-8,
                     vary={"joints.a2": Distribution("choice", (500.0, 420.0))})
    alone = [run_one(spec, k) for k in range(3)]

    def refused(*args):
        raise AssertionError("a run fell back to simulate")
    monkeypatch.setattr(sweeps, "run_one", refused)
    rows = sweeps.run_batch(spec, 0, 3)
    assert {r["vary:joints.a2"] for r in rows} == {500.0, 420.0}, rows
    for row, ref in zip(rows, alone):
        assert row["status"] == ref["status"] == "ok"
        assert row["rms_error_desired_m"] == pytest.approx(ref["rms_error_desired_m"],
                                                           rel=1e-12, abs=0.0)
    _, settings, reference, path = sweeps._base(spec)
    paper = evaluate(simulate(build_model("nonlinear"), path, settings, reference, t_end=5.0,
                              rtol=1e-6, atol=1e-8))
    row = next(r for r in rows if r["vary:joints.a2"] == 500.0)
    assert row["rms_error_desired_m"] == pytest.approx(paper.rms_error_desired_m, rel=1e-12)
    assert row["overshoot_max_m"] == pytest.approx(max(paper.overshoot_m, default=0.0),
                                                   rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("vary", [{"joints.damping": Distribution("choice", (0.0, 1.5))},
                                  {"rotors.torque_limit": Distribution("choice", (300.0, 400.0))}])
def test_an_effect_drawn_from_a_neutral_base_batches(monkeypatch, vary):
    """Every run's model carries the effects the [vary] keys can switch on (a damping drawn
    from the paper's undamped arm): a draw of 0 runs the same model as a draw of 1.5, all
    in one compiled loop (with the effects chosen per draw, each damped draw was another
    structure and fell back to simulate), each equal to its run alone."""
    import fjmodel.sim.sweep as sweeps
    spec = SweepSpec(runs=4, seed=2, model="linear", controller="msac", t_end=5.0,
                     rtol=1e-6, atol=1e-8, vary=vary)
    alone = [run_one(spec, k) for k in range(4)]

    def refused(*args):
        raise AssertionError("a run fell back to simulate")
    monkeypatch.setattr(sweeps, "run_one", refused)
    rows = sweeps.run_batch(spec, 0, 4)
    (key,) = vary
    assert len({r[f"vary:{key}"] for r in rows}) == 2, rows     # both values drawn
    for row, ref in zip(rows, alone):
        assert row["status"] == ref["status"] == "ok"
        for name in ("rms_error_desired_m", "peak_torque_Nm", "final_gain_max"):
            assert row[name] == pytest.approx(ref[name], rel=1e-12, abs=0.0), name


def test_the_nonlinear_sweep_example_batches_every_run(monkeypatch):
    """examples/sweeps/nonlinear_joint_uncertainty.toml (the paper's nonlinear arm, a2 and
    a damping drawn) loads, and its runs go through one compiled loop, none to simulate."""
    import dataclasses

    import fjmodel.sim.sweep as sweeps
    spec = load_sweep(EXAMPLES / "sweeps" / "nonlinear_joint_uncertainty.toml")
    assert spec.model == "nonlinear" and set(spec.vary) == {"joints.a2", "joints.damping"}

    def refused(*args):
        raise AssertionError("a run fell back to simulate")
    monkeypatch.setattr(sweeps, "run_one", refused)
    rows = sweeps.run_batch(dataclasses.replace(spec, t_end=5.0), 0, 3)
    assert [r["status"] for r in rows] == ["ok"] * 3


def test_the_defaults_table_travels_to_the_workers(client):
    """A spec made after set_defaults carries the table: its workers build its settings
    with it, whatever their own table; a sweep file's [defaults] changes it too."""
    import fjmodel as fj
    from fjmodel.sim.sweep import _base
    try:
        fj.set_defaults({"nonadaptive.kv": 20.0})
        spec = SweepSpec(runs=2, model="linear", controller="nonadaptive", t_end=1.0)
    finally:
        fj.reset_defaults()
    assert client.submit(lambda s: _base(s)[1].kv, spec).result() == 20.0
    assert _base(SweepSpec(runs=2, model="linear", controller="nonadaptive",
                           defaults={"nonadaptive.kp": 5.0}))[1].kp == 5.0
    with pytest.raises(ValueError, match="defaults: unknown key 'kv'"):
        SweepSpec(runs=2, model="linear", defaults={"kv": 1.0})


@pytest.mark.parametrize("bound", [{"max_error": 1e-3}, {"max_torsion": 1e-4},
                                   {"max_gain": 2.0}, {"max_rate": 0.05}])
def test_a_batch_hands_back_a_run_its_samples_leave(bound):
    """The batch's C checks the divergence bounds at every sample as simulate does: a run
    past one of them is handed back (None, for simulate to name) exactly where simulate
    stops it; within them it has its figures."""
    from fjmodel.core.models import build_model
    from fjmodel.sim.batch import Draw, RunBatch
    from fjmodel.sim.simulate import DivergenceBounds, SimulationDiverged, simulate
    from fjmodel.sim.sweep import _base
    spec = SweepSpec(runs=1, seed=0, model="linear", controller="msac", t_end=3.0)
    params, settings, reference, path = _base(spec)
    model = build_model("linear", params)
    draw = Draw(model, settings, reference)
    bounds = DivergenceBounds(**bound)
    batch = RunBatch(model, path, settings, reference, elbow="up", t_end=3.0, bounds=bounds)
    assert batch.run([draw]) == [None]
    with pytest.raises(SimulationDiverged):
        simulate(model, path, settings, reference, elbow="up", t_end=3.0, bounds=bounds)
    (row,) = RunBatch(model, path, settings, reference, elbow="up", t_end=3.0).run([draw])
    assert row is not None and all(np.isfinite(v) for v in row.values())


def test_prepared_runs_refuse_sizes_the_c_would_misread():
    """PreparedRuns checks every size once, before C reads it: X(0) and P at each run, the
    grid's arrays at construction; one line each."""
    from fjmodel.core.models import build_model
    from fjmodel.sim.batch import RunBatch
    from fjmodel.sim.sweep import _base
    spec = SweepSpec(runs=1, seed=0, model="linear", controller="msac", t_end=1.0)
    params, settings, reference, path = _base(spec)
    runs = RunBatch(build_model("linear", params), path, settings, reference, elbow="up",
                    t_end=1.0).runs
    nx, n_p = runs.loop.nx, runs.n_params
    for x0, P in ((np.zeros(nx - 1), np.zeros(n_p)), (np.zeros(nx), np.zeros(n_p + 1))):
        with pytest.raises(ValueError, match=rf"^x0 must have {nx} entries and P {n_p}$"):
            runs.run(x0, P)
    from fjmodel.sim.compiled import PreparedRuns
    t = np.linspace(0.01, 1.0, 100)
    n = len(t) + 1
    good = dict(rows=[[0.0, 1.0] + [0.0] * runs.loop.nc], t_samples=t, S=np.zeros(n),
                C=np.zeros((n, runs.loop.nc)), desired=np.zeros((n, 2)),
                y_bound=np.full(nx, np.inf), rates=[0], pairs=[[0, 1]],
                bounds=[1.0, 1.0, 1.0, 1.0], corners=[[0.0, 0.0, 1.0, 0.0]],
                windows=[[0, n]], late=(0, n), rtol=1e-6, atol=1e-8, n_params=n_p)
    PreparedRuns(runs.loop, **good)
    for key, bad, what in (("C", np.zeros((n - 1, runs.loop.nc)), "C"),
                           ("rates", [nx], "rates, pairs"), ("late", (0, n + 1), "late"),
                           ("windows", [[0, n + 1]], "corners")):
        with pytest.raises(ValueError, match=rf"^PreparedRuns: {what}") as err:
            PreparedRuns(runs.loop, **{**good, key: bad})
        assert "\n" not in str(err.value)
