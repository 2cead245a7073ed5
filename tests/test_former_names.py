"""The names before 0.3 still work, each with a one-line notice naming the new one: the
settings classes (``MsacGains`` -> ``MsacSettings``), ``simulate(gains=)``, a settings
file's ``[gains]`` table, ``fjm --gains``, a sweep's ``gains =`` and ``gains.*`` draws."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

import fjmodel as fj
from fjmodel.cli import main

ROOT = Path(__file__).resolve().parents[1]
MSAC_FILE = ROOT / "examples" / "settings" / "vertical_3link_msac.toml"


@pytest.mark.parametrize("old, new", [("MsacGains", "MsacSettings"),
                                      ("NonadaptiveGains", "NonadaptiveSettings"),
                                      ("SliGains", "SliSettings"),
                                      ("JointMsacGains", "JointMsacSettings"),
                                      ("TaskNonadaptiveGains", "TaskNonadaptiveSettings")])
def test_a_settings_class_under_its_former_name(old, new):
    with pytest.warns(DeprecationWarning, match=f"fjmodel.{old} is now fjmodel.{new}"):
        assert getattr(fj, old) is getattr(fj, new)


def test_a_settings_class_from_its_module_under_its_former_name():
    from fjmodel.control import joint_space, msac
    with pytest.warns(DeprecationWarning, match="JointSliGains is now JointSliSettings"):
        assert joint_space.JointSliGains is joint_space.JointSliSettings
    with pytest.warns(DeprecationWarning, match="MsacGains is now MsacSettings"):
        assert msac.MsacGains is msac.MsacSettings
    with pytest.raises(AttributeError, match="has no attribute 'MsacGainz'"):
        msac.MsacGainz


def test_simulate_gains_keyword():
    model, path = fj.build_model("linear"), fj.square()
    with pytest.warns(DeprecationWarning, match=r"simulate\(settings=...\)"):
        run = fj.simulate(model, path, gains=fj.NonadaptiveSettings(), t_end=1.0)
    assert run.t[-1] == 1.0 and run.law is fj.NONADAPTIVE
    with warnings.catch_warnings(), pytest.raises(ValueError, match="give the law's settings once"):
        warnings.simplefilter("ignore", DeprecationWarning)
        fj.simulate(model, path, fj.NonadaptiveSettings(), gains=fj.NonadaptiveSettings())


def test_a_gains_table(tmp_path):
    text = MSAC_FILE.read_text()
    assert "\n[settings]\n" in text
    old = tmp_path / "old.toml"
    old.write_text(text.replace("\n[settings]\n", "\n[gains]\n"))
    with pytest.warns(FutureWarning, match=r"'\[gains\]' is now '\[settings\]'"):
        assert fj.load_settings(old) == fj.load_settings(MSAC_FILE)
    both = tmp_path / "both.toml"
    both.write_text(text + "\n[gains]\nkv = 1.0\n")
    with pytest.raises(ValueError, match=r"give \[settings\] once"):
        fj.load_settings(both)


def test_the_gains_option(capsys, tmp_path):
    arm = str(ROOT / "examples" / "arms" / "vertical_3link.toml")
    common = ["simulate", "--model", "linear", "--params", arm, "--t-end", "0.05", "--json",
              "--trajectory", str(ROOT / "examples" / "trajectories" / "pick_and_place.toml")]
    assert main([*common, "--settings", str(MSAC_FILE)]) == 0
    new = capsys.readouterr()
    assert main([*common, "--gains", str(MSAC_FILE)]) == 0
    old = capsys.readouterr()
    assert old.out == new.out and new.err == ""
    assert old.err == ("fjm: warning: fjm simulate: '--gains' is now '--settings' (read as "
                       "'--settings' until 0.3)\n")


def test_a_sweeps_gains_key(tmp_path):
    arm = ROOT / "examples" / "arms" / "vertical_3link.toml"
    from fjmodel.sim.sweep import Distribution
    draw = {"kv": Distribution("uniform", (4.0, 6.0))}
    new = fj.SweepSpec(runs=2, model="linear", controller="msac", params=str(arm),
                       settings=str(MSAC_FILE),
                       vary={f"settings.{k}": d for k, d in draw.items()})
    with pytest.warns(FutureWarning) as notes:
        old = fj.SweepSpec(runs=2, model="linear", controller="msac", params=str(arm),
                           gains=str(MSAC_FILE), vary={f"gains.{k}": d for k, d in draw.items()})
    assert old == new
    assert [str(n.message) for n in notes] == [
        "sweep: 'gains' is now 'settings' (read as 'settings' until 0.3)",
        "sweep: 'vary.gains.*' is now 'vary.settings.*' (read as 'vary.settings.*' until 0.3)"]
    f = tmp_path / "old.toml"
    f.write_text(f'runs = 2\nmodel = "linear"\ncontroller = "msac"\nparams = "{arm}"\n'
                 f'gains = "{MSAC_FILE}"\n[vary]\n"gains.kv" = {{uniform = [4.0, 6.0]}}\n')
    with pytest.warns(FutureWarning) as notes:
        assert fj.load_sweep(f) == new
    assert len(notes) == 2
