import json
import subprocess
import sys

import pytest

from fjmodel.cli import main


def test_equations_prints_the_model(capsys):
    assert main(["equations", "--model", "nonlinear"]) == 0
    out = capsys.readouterr().out
    for promised in ("Link inertia matrix M(q)", "Coriolis matrix", "Link-rotor coupling S",
                     "Joint torque", "Link friction f(dq)", "Equations of motion"):
        assert promised in out


@pytest.mark.slow
def test_equations_latex_and_n_links(capsys):
    assert main(["equations", "--model", "linear", "--n-links", "3", "--format", "latex"]) == 0
    out = capsys.readouterr().out
    assert "M_{33}" in out and out.count("$") % 2 == 0


def test_compare_prints_the_table(capsys):
    assert main(["compare", "--samples", "50"]) == 0
    out = capsys.readouterr().out
    assert "verdict" in out and "nonlinear/as_printed" in out and "differ as explained" in out
    assert "MISMATCH" not in out


def test_unknown_model_exits_non_zero_and_lists_allowed():
    r = subprocess.run([sys.executable, "-m", "fjmodel.cli", "equations", "--model", "elastic"],
                       capture_output=True, text=True)
    assert r.returncode != 0
    assert "rigid" in r.stderr and "linear" in r.stderr and "nonlinear" in r.stderr


@pytest.mark.slow
def test_figures_write_pngs(tmp_path, capsys):
    assert main(["figures", "--only", "stiffness,friction", "--out", str(tmp_path)]) == 0
    for name in ("fig04_stiffness.png", "fig05_friction.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_unknown_figure_is_an_error(tmp_path, capsys):
    assert main(["figures", "--only", "bode", "--out", str(tmp_path)]) == 2
    assert "allowed: stiffness, friction" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["equations", "--model", "linear", "--n-links", "0"]])
def test_bad_arguments(argv):
    with pytest.raises(SystemExit) as err:
        main(argv)
    assert err.value.code != 0


def test_simulate_json_and_csv(tmp_path, capsys):
    import json

    import numpy as np
    out = tmp_path / "run.csv"
    assert main(["simulate", "--model", "linear", "--controller", "nonadaptive", "--json",
                 "--out", str(out), "--plot", str(tmp_path / "run.png")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["settings"]["tracks"] == "command"
    assert np.allclose(data["metrics"]["overshoot_m"], 0.553, rtol=5e-3)
    lines = out.read_text().splitlines()
    header, units = lines[0].split(","), lines[1].removeprefix("# units: ").split(",")
    assert header[:9] == ["t", "x", "y", "xdot", "ydot", "x_d", "y_d", "xdot_d", "ydot_d"]
    for name in ("x_m", "ydot_target", "tau2", "Kp11", "q1", "dq2", "qm1", "dqm2"):
        assert name in header
    assert dict(zip(header, units))["Kd22"] == "N*s/m" and len(units) == len(header)
    assert (tmp_path / "run.png").stat().st_size > 10_000


def test_simulate_text_output(capsys):
    assert main(["simulate", "--model", "nonlinear", "--controller", "msac"]) == 0
    out = capsys.readouterr().out
    assert "overshoot_m" in out and "peak_torque_Nm" in out


@pytest.mark.parametrize("argv, message", [
    (["simulate", "--model", "linear", "--controller", "msac", "--stiffness", "-5"],
     "Joint.stiffness"),
    (["simulate", "--model", "linear", "--controller", "msac", "--wn", "0"],
     "ReferenceSettings.wn"),
    (["simulate", "--model", "linear", "--controller", "msac", "--side", "13"],
     "leaves the workspace"),
])
def test_simulate_bad_values(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_unknown_controller_exits_non_zero():
    r = subprocess.run([sys.executable, "-m", "fjmodel.cli", "simulate", "--model", "linear",
                        "--controller", "pid"], capture_output=True, text=True)
    assert r.returncode != 0 and "msac" in r.stderr and "nonadaptive" in r.stderr


def test_stability_prints_the_kd_limit(tmp_path, capsys):
    import json
    assert main(["stability", "--model", "linear", "--kp", "7", "--kd", "0:30:31",
                 "--points", "8", "--json", "--plot", str(tmp_path / "map.png")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert 10 < data["kd_limit_at_paper_kp"] < 30
    assert (tmp_path / "map.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("argv, message", [
    (["stability", "--model", "linear", "--kd", "5:1:3"], "--kd '5:1:3'"),
    (["stability", "--model", "linear", "--kd=-3,2"], "kd = "),
    (["stability", "--model", "linear", "--kp", "a:b"], "--kp 'a:b'"),
    (["stability", "--model", "nonlinear", "--stiffness", "300"], "--stiffness sets"),
    (["stability", "--model", "linear", "--plot", "map.pdf"], "allowed suffixes .png"),
    (["simulate", "--model", "nonlinear", "--controller", "msac", "--stiffness", "300"],
     "--stiffness sets Spong's k"),
    (["simulate", "--model", "linear", "--controller", "nonadaptive",
      "--kd-integral-max", "5"], "the nonadaptive law has none"),
    (["simulate", "--model", "linear", "--controller", "msac", "--kd-integral-max", "0"],
     "MsacSettings.kd_integral_max"),
])
def test_bad_values_are_one_line(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_diverging_run_is_one_line_with_its_own_exit_code(capsys):
    assert main(["simulate", "--model", "linear", "--controller", "msac",
                 "--stiffness", "200", "--repetitions", "2"]) == 3
    err = capsys.readouterr().err
    assert "diverged at t = 79" in err and "likely cause" in err
    assert len(err.strip().splitlines()) == 1


def test_simulate_reports_what_ran(capsys):
    import json
    assert main(["simulate", "--model", "nonlinear", "--controller", "msac", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)["settings"]
    assert s["joints"] == [{"a1": 500.0, "a2": 500.0, "k_sw": 10.0, "a_sw": 3000.0}] * 2
    assert s["rotor_coupling"] == "as_printed" and s["params"] == "paper"   # the preset
    assert s["tracks"] == "reference_position" and s["elbow"] == "up"
    assert s["law_settings"]["kd_integral_max"] is None and s["law_settings"]["gamma_dp"] == 25.0


def test_version(capsys):
    import fjmodel
    with pytest.raises(SystemExit) as err:
        main(["--version"])
    assert err.value.code == 0 and fjmodel.__version__ in capsys.readouterr().out


@pytest.mark.parametrize("wing", ["core", "control", "sim", "study", "codegen", "files",
                                  "schema", "deprecation", "testing"])
def test_a_wing_loads_no_higher_wing_at_run_time(wing):
    """Each wing with every module of it imported, in a fresh interpreter: sys.modules
    holds no higher wing (``import fjmodel`` is lazy, so nothing comes through it)."""
    import json
    import subprocess
    import sys
    base = {"files", "schema", "deprecation"}   # the lowest: every wing may load them
    allowed = {"core": base | {"core"}, "control": base | {"core", "control"},
               "sim": base | {"core", "control", "sim"},
               "study": base | {"core", "control", "sim", "study", "testing"},
               "codegen": base | {"core", "control", "sim", "codegen", "testing"},
               "files": {"files"}, "schema": {"schema"}, "deprecation": {"deprecation"},
               "testing": base | {"core", "testing"}}
    code = (f"import importlib, json, pkgutil, sys\nimport fjmodel.{wing} as W\n"
            "for m in pkgutil.iter_modules(getattr(W, '__path__', [])):\n"
            f"    importlib.import_module('fjmodel.{wing}.' + m.name)\n"
            "print(json.dumps(sorted({k.split('.')[1] for k in sys.modules\n"
            "                         if k.startswith('fjmodel.')})))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    loaded = set(json.loads(r.stdout))
    assert loaded <= allowed[wing], f"fjmodel.{wing} loads {sorted(loaded - allowed[wing])}"


def test_wings_never_import_upward():
    """core < control < sim < {study, codegen} < cli: no module imports a higher wing,
    and the export never imports the study."""
    import ast
    from pathlib import Path

    import fjmodel
    root = Path(fjmodel.__file__).parent
    rank = {"core": 0, "control": 1, "sim": 2, "study": 3, "codegen": 3, "cli": 4}
    wings = {p: p.relative_to(root).parts[0] for p in root.rglob("*.py")
             if p.relative_to(root).parts[0] in rank}
    from fjmodel.codegen import resources
    for p in Path(resources.codegen_dir()).glob("*.py"):
        wings[p] = "codegen"
    for path, wing in wings.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                mod = node.module
                if node.level:          # relative: resolve against the package
                    pkg = path.relative_to(root).parts[:-1] if wing != "codegen" \
                        else ("codegen",)
                    base = list(pkg)[:len(pkg) - node.level + 1]
                    target = (base + mod.split("."))[0] if base else mod.split(".")[0]
                else:
                    parts = mod.split(".")
                    target = parts[1] if parts[0] == "fjmodel" and len(parts) > 1 else None
                if target in rank:
                    assert rank[target] <= rank[wing] and not (
                        wing == "codegen" and target == "study"), \
                        f"{path.name} ({wing}) imports {mod} ({target})"


def test_laws_lists_every_declared_setting(capsys):
    """fjm laws prints each law's settings as declared; the JSON is the same table."""
    import json

    from fjmodel.control.law import registered_laws
    assert main(["laws", "--json"]) == 0
    table = json.loads(capsys.readouterr().out)
    for law in registered_laws():
        rows = table[law.name]["settings"]
        assert [r["name"] for r in rows] == list(law.settings)
        assert all(r["symbol"] and r["range"] for r in rows)
    kv = next(r for r in table["msac"]["settings"] if r["name"] == "kv")
    assert kv["symbol"] == "K_v" and kv["unit"] == "N·m·s/rad" and kv["default"] == "35"
    assert main(["laws", "msac"]) == 0 and "kp_integral_max" in capsys.readouterr().out
    assert main(["laws", "pid"]) == 2
    assert "unknown controller 'pid'; allowed: " in capsys.readouterr().err


def test_a_robots_laws_declare_their_settings_once(capsys):
    """The joint- and task-space laws' settings are declared as the planar laws' are: fjm
    laws lists them (per joint or axis, the rule's "given"), the checks come from the
    declaration (one line with the range and unit), their defaults are keys of the table."""
    import fjmodel as fj
    from fjmodel.control.robot_laws import ROBOT_SETTINGS
    assert main(["laws", "--json"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert set(ROBOT_SETTINGS) <= set(table)
    rows = {r["name"]: r for r in table["joint:msac"]["settings"]}
    assert rows["gamma_pp"]["range"] == "[0, 1e+09] N·m/rad³ per joint"
    assert rows["gamma_pp"]["default"] == "given" and rows["kp_max"]["default"] == "none"
    assert rows["sigma_p"]["default"] == "0.008"
    assert {r["name"] for r in table["task:msac"]["settings"]} >= {"gamma_pp", "kv", "kn"}
    three = (1.0,) * 3
    for make, message in [
            (lambda: fj.JointMsacSettings((-1.0, 1.0, 1.0), three, three, three, three, wn=1.0),
             "JointMsacSettings.gamma_pp[0] = -1 is out of range; allowed range [0, 1e+09] "
             "N·m/rad³"),
            (lambda: fj.JointMsacSettings(three, three, three, three, (1.0,) * 2, wn=1.0),
             "JointMsacSettings.kv: expected 3 finite numbers"),
            (lambda: fj.TaskMsacSettings(three, three, three, (1.0,) * 4, (1.0,) * 7, "hand",
                                         wn=1.0), "TaskMsacSettings.gamma_di: expected 3"),
            (lambda: fj.JointNonadaptiveSettings(three, three, three, gc=1.5),
             "JointNonadaptiveSettings.gc = 1.5 is out of range; allowed range [0, 1]")]:
        with pytest.raises(ValueError) as err:
            make()
        assert message in str(err.value) and "\n" not in str(err.value)
    try:
        fj.set_defaults({"joint_msac.sigma_p": 0.05})
        assert fj.JointMsacSettings(three, three, three, three, three, wn=1.0).sigma_p == 0.05
    finally:
        fj.reset_defaults()
    assert fj.JointMsacSettings(three, three, three, three, three, wn=1.0).sigma_p == 0.008
    assert main(["laws", "joint:pid"]) == 2
    assert "unknown robot law 'joint:pid'; allowed: joint:nonadaptive" in capsys.readouterr().err


def test_simulate_set_changes_a_declared_setting(capsys):
    assert main(["simulate", "--model", "linear", "--controller", "nonadaptive",
                 "--set", "kv=20", "--set", "kp=5", "--t-end", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    law_settings = out["settings"]["law_settings"]
    assert law_settings["kv"] == 20.0 and law_settings["kp"] == 5.0
    for bad, message in ((["--set", "Kv=20"], "has no setting 'Kv'; allowed: kp, kd, kv"),
                         (["--set", "kv=-1"], "NonadaptiveSettings.kv = -1 is out of range")):
        assert main(["simulate", "--model", "linear", "--controller", "nonadaptive",
                     "--t-end", "1", *bad]) == 2
        assert message in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:             # argparse's one-line usage error
        main(["simulate", "--model", "linear", "--controller", "nonadaptive", "--set", "kv"])
    assert exit_.value.code == 2 and "expected NAME=VALUE" in capsys.readouterr().err


def test_one_rotor_coupling_rule_at_every_entry_point(capsys, tmp_path):
    """The nonlinear model's rotor coupling is ModelKind.default_coupling_for at every
    entry point: the paper's printed one on the paper's arm (the API, the CLI, the export
    agree), the energy-consistent one on any other arm."""
    import fjmodel as fj
    from fjmodel.codegen.registry import ExportConfig
    from fjmodel.core.energies import PAPER_ROTOR_COUPLING, RotorCoupling
    assert fj.build_model("nonlinear").rotor_coupling is PAPER_ROTOR_COUPLING
    assert fj.build_model("nonlinear", fj.paper_parameters()).rotor_coupling is \
        PAPER_ROTOR_COUPLING
    other = fj.paper_parameters().with_joints(a1=50.0)
    assert fj.build_model("nonlinear", other).rotor_coupling is RotorCoupling.ENERGY
    assert fj.build_model("nonlinear", n_links=3).rotor_coupling is RotorCoupling.ENERGY
    assert ExportConfig.paper().nonlinear_coupling is PAPER_ROTOR_COUPLING
    assert ExportConfig.for_arm(other).nonlinear_coupling is RotorCoupling.ENERGY
    assert main(["simulate", "--model", "nonlinear", "--controller", "msac", "--t-end", "1",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["settings"]["rotor_coupling"] == \
        PAPER_ROTOR_COUPLING.value
