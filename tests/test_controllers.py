"""The control laws against their printed formulas."""

import re

import numpy as np
import pytest

from fjmodel import MSAC, NONADAPTIVE, Kinematics, paper_parameters
from fjmodel.control.reference import reference_functions, reference_initial_state
from fjmodel.control.msac import MsacSettings
from fjmodel.control.nonadaptive import NonadaptiveSettings
from fjmodel.control.settings import ReferenceForm, ReferenceSettings, ReferenceStart


def _v(a):
    return np.asarray(a, dtype=float).ravel()


def _state(rng):
    return np.concatenate([rng.uniform(-2, 2, 2), rng.uniform(-1, 1, 2), rng.uniform(-2, 2, 2),
                           rng.uniform(-1, 1, 2)])


def test_nonadaptive_torque_formula(rng):
    params = paper_parameters()
    kin, f = Kinematics(params), NONADAPTIVE.functions(2).torque
    g = NonadaptiveSettings()
    for _ in range(50):
        x, target = _state(rng), rng.uniform(-5, 5, 4)
        e = target - kin.task_output(x[:2], x[2:4])
        expected = kin.jacobian(x[:2]).T @ (g.kp * e[:2] + g.kd * e[2:]) + g.kv * (x[2:4] - x[6:8])
        np.testing.assert_allclose(_v(f(x, target, g.pack(), params.pack())[0]), expected,
                                   rtol=1e-13, atol=1e-12)


def test_msac_gains_and_torque_formula(rng):
    params = paper_parameters()
    kin, fns = Kinematics(params), MSAC.functions(2)
    g = MsacSettings()
    for _ in range(50):
        x, target, kI = _state(rng), rng.uniform(-5, 5, 4), rng.uniform(0, 30, 4)
        e = target - kin.task_output(x[:2], x[2:4])
        kpe = e**2 * np.array([g.gamma_pp, g.gamma_pp, g.gamma_dp, g.gamma_dp])   # eq. (42)
        ke = kpe + kI                                                            # eq. (41)
        force = np.array([ke[0] * e[0] + ke[2] * e[2], ke[1] * e[1] + ke[3] * e[3]])
        tau = kin.jacobian(x[:2]).T @ force + g.kv * (x[2:4] - x[6:8])           # eq. (44)
        rate = e**2 * np.array([g.gamma_pi, g.gamma_pi, g.gamma_di, g.gamma_di]) \
            - np.array([g.sigma_p, g.sigma_p, g.sigma_d, g.sigma_d]) * kI        # eq. (43)
        args = (x, target, kI, g.pack(), params.pack())
        t_out, ke_out = fns.torque(*args)
        np.testing.assert_allclose(_v(t_out), tau, rtol=1e-13, atol=1e-11)
        np.testing.assert_allclose(_v(ke_out), ke, rtol=1e-14)
        np.testing.assert_allclose(_v(fns.state_rate(*args)), rate, rtol=1e-13,
                                   atol=1e-12)


def test_second_order_reference_settles_on_a_constant_command():
    import casadi as ca
    f = reference_functions(ReferenceForm.SECOND_ORDER)["reference"]
    um = np.array([2.0, -1.0, 0.0, 0.0])
    xm = ca.SX.sym("xm", 4)
    euler = ca.Function("euler", [xm], [xm + 1e-3 * f(xm, um, [2.0, 1.0])])
    xm = _v(euler.fold(20000)(np.zeros(4)))        # 20 s, explicit Euler at 1 ms
    np.testing.assert_allclose(xm, [2.0, -1.0, 0.0, 0.0], atol=1e-6)


def test_printed_reference_is_garbled():
    """Eq. (49) as printed: positions integrate the commanded velocity, velocities decay."""
    f = reference_functions(ReferenceForm.PRINTED)["reference"]
    xm = np.array([1.0, 1.0, 0.84, 0.0])
    um = np.array([1.0, 1.0, 0.84, 0.0])
    d = _v(f(xm, um, [2.0, 0.7]))
    np.testing.assert_allclose(d[:2], um[2:])                   # ẋ_m = ẋ_d
    np.testing.assert_allclose(d[2:], [-2 * 0.7 * 2.0 * 0.84, 0])   # pure decay


def test_feedforward_reference_tracks_a_ramp_without_lag():
    f = reference_functions(ReferenceForm.FEEDFORWARD)["reference"]
    xm = np.array([0.0, 0.0, 1.0, 0.0])
    d = _v(f(xm, np.array([0.0, 0.0, 1.0, 0.0]), [2.0, 1.0]))
    np.testing.assert_allclose(d, [1.0, 0.0, 0.0, 0.0])


def test_reference_initial_state():
    um0 = np.array([6.3, -6.3, 0.0, 0.84])
    np.testing.assert_array_equal(reference_initial_state(ReferenceSettings(), um0),
                                  [6.3, -6.3, 0, 0])
    on = ReferenceSettings(initial=ReferenceStart.ON_COMMAND)
    np.testing.assert_array_equal(reference_initial_state(on, um0), um0)


@pytest.mark.parametrize("make, field", [
    (lambda: MsacSettings(gamma_pp=-1), "MsacSettings.gamma_pp"),
    (lambda: MsacSettings(gamma_di=-0.1), "MsacSettings.gamma_di"),
    (lambda: MsacSettings(sigma_p=1.0), "MsacSettings.sigma_p"),
    (lambda: MsacSettings(sigma_d=-0.01), "MsacSettings.sigma_d"),
    (lambda: NonadaptiveSettings(kd=-10), "NonadaptiveSettings.kd"),
    (lambda: ReferenceSettings(wn=0.0), "ReferenceSettings.wn"),
    (lambda: ReferenceSettings(wn=-1.0), "ReferenceSettings.wn"),
    (lambda: ReferenceSettings(form="third_order"), "unknown reference form"),
    (lambda: MsacSettings(tracks="nowhere"), "unknown tracked signal"),
])
def test_bad_controller_settings(make, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")) as err:
        make()
    assert "allowed" in str(err.value)


def test_numpy_wrappers_match_the_functions(rng):
    from fjmodel.control.law import Controller
    from fjmodel.control.reference import ReferenceModel
    params = paper_parameters()
    x, target, kI = _state(rng), rng.uniform(-5, 5, 4), rng.uniform(0, 30, 4)
    na = Controller(NonadaptiveSettings(), params)
    np.testing.assert_array_equal(na.torque(x, target)[0], _v(NONADAPTIVE.functions(2).torque(
        x, target, NonadaptiveSettings().pack(), params.pack())[0]))
    assert na.state_rate(x, target).shape == (0,)
    ms = Controller(MsacSettings(), params)
    tau, ke = ms.torque(x, target, kI)
    assert tau.shape == (2,) and ke.shape == (4,) and ms.state_rate(x, target, kI).shape == (4,)
    ref = ReferenceModel(ReferenceSettings(wn=2.0, xi=0.5))
    np.testing.assert_allclose(ref.derivative(np.zeros(4), [1, 0, 0, 0]), [0, 0, 4.0, 0])


def test_projection_cuts_the_rate_at_the_bound_only(rng):
    params = paper_parameters()
    f = MSAC.functions(2).state_rate
    free, bounded = MsacSettings(), MsacSettings(kp_integral_max=5.0, kd_integral_max=8.0)
    for _ in range(50):
        x, target = _state(rng), rng.uniform(-5, 5, 4)
        kI = rng.uniform(0, 12, 4)
        r_free = _v(f(x, target, kI, free.pack(), params.pack()))
        r_b = _v(f(x, target, kI, bounded.pack(), params.pack()))
        at_bound = kI >= np.array([5.0, 5.0, 8.0, 8.0])
        np.testing.assert_array_equal(r_b[~at_bound], r_free[~at_bound])
        np.testing.assert_array_equal(r_b[at_bound], np.minimum(r_free[at_bound], 0.0))


def test_tracked_signals():
    from fjmodel.control.composite import tracked_signal
    from fjmodel.control.settings import Tracks
    xm, um = np.array([1.0, 2.0, 3.0, 4.0]), np.array([5.0, 6.0, 7.0, 8.0])
    assert _v(tracked_signal(Tracks.COMMAND, xm, um)).tolist() == [5, 6, 7, 8]
    assert _v(tracked_signal(Tracks.REFERENCE, xm, um)).tolist() == [1, 2, 3, 4]
    assert _v(tracked_signal(Tracks.REFERENCE_POSITION, xm, um)).tolist() == [1, 2, 7, 8]


def test_bad_integral_bounds():
    for bad in (0.0, -3.0, float("nan")):
        with pytest.raises(ValueError, match="MsacSettings.kd_integral_max"):
            MsacSettings(kd_integral_max=bad)
    assert not MsacSettings().bounded and MsacSettings(kp_integral_max=3).bounded


def test_the_defaults_table_is_read_when_settings_are_built():
    """One defaults table (presets.defaults, the paper's preset until changed): every
    settings object built after set_defaults takes the change, a bad key or value is one
    line and changes nothing, reset_defaults restores the paper's."""
    import fjmodel as fj
    from fjmodel.control import presets
    try:
        fj.set_defaults({"msac.kv": 20.0, "reference.wn": 5.0, "nonadaptive.tracks": "reference"})
        assert fj.MsacSettings().kv == 20.0 and fj.NonadaptiveSettings().kv == 35.0
        assert fj.ReferenceSettings().wn == 5.0
        assert fj.NonadaptiveSettings().tracks is fj.Tracks.REFERENCE
        kv = next(d for d in fj.MSAC.declared if d.name == "kv")
        assert kv.default == 20.0                       # fjm laws shows the table's
        before = dict(presets.defaults)
        for bad, msg in (({"msac.kv": -1.0}, "defaults.msac.kv = -1 is out of range"),
                         ({"msac.Kv": 1.0}, "unknown key 'msac.Kv'"),
                         ({"msac.tracks": "x"}, "unknown tracked signal 'x'")):
            with pytest.raises(ValueError, match=msg):
                fj.set_defaults(bad)
            assert presets.defaults == before
    finally:
        fj.reset_defaults()
    assert fj.MsacSettings() == fj.MsacSettings(kv=35.0)
    assert {k: presets.defaults[k] for k in presets.PAPER} == presets.PAPER


def test_a_law_beyond_the_paper_declares_its_own_defaults():
    """setting(key, ..., default=) puts a new law's default in the table: its class reads
    it, set_defaults changes it, reset_defaults keeps it (the paper's preset lacks it); a
    key without a default, a default out of range and an unknown preset are one line."""
    from dataclasses import dataclass

    import fjmodel as fj
    from fjmodel.control.settings import DeclaredSettings, setting
    from fjmodel.core.choices import Range

    @dataclass(frozen=True)
    class OwnGains(DeclaredSettings):
        k: float = setting("own_law.k", "k", Range(0, 10, unit="N"), "a gain", default=2.0)

    try:
        assert OwnGains().k == 2.0 and OwnGains().pack().tolist() == [2.0]
        fj.set_defaults({"own_law.k": 3.0})
        assert OwnGains().k == 3.0
    finally:
        fj.reset_defaults()
    assert OwnGains().k == 2.0
    with pytest.raises(ValueError, match="OwnGains.k = 11 is out of range"):
        OwnGains(k=11.0)
    with pytest.raises(ValueError, match="not a key of presets.PAPER; give its default="):
        setting("own_law.m", "m", Range(0, 1), "no default")
    with pytest.raises(ValueError, match="setting.own_law.n = -1 is out of range"):
        setting("own_law.n", "n", Range(0, 1), "bad default", default=-1.0)
    with pytest.raises(ValueError, match="preset 'lab': allowed paper"):
        fj.use_preset("lab")


def test_a_setting_declared_within_a_temporary_table_keeps_its_default():
    """A module first imported inside defaults_as (a sweep's worker reading its files under
    the spec's table) declares its settings into the table in force; they stay after it.
    Before: the table before the block was restored without them, and the first
    DivergenceBounds() of a worker whose limits were first imported there raised
    KeyError('limits.max_rate'). A fresh process, so that the limits are not yet imported."""
    import subprocess
    import sys
    code = ("import sys\n"
            "from fjmodel.control.settings import defaults_as\n"
            "assert 'fjmodel.control.limits' not in sys.modules\n"
            "with defaults_as({'msac.kv': 20.0}):\n"
            "    from fjmodel.control.limits import DivergenceBounds\n"
            "from fjmodel.control import presets\n"
            "print(DivergenceBounds().max_rate, presets.defaults['msac.kv'])\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.split() == ["50.0", "35.0"], r.stderr


def test_the_tables_keys_beyond_the_laws_are_read_and_checked():
    """The limits, the divergence bounds and the tolerances read their keys of the
    defaults table when they are built; a bad value of each is one line naming the key."""
    import fjmodel as fj
    from fjmodel.control.limits import DivergenceBounds, OperatingLimits
    from fjmodel.control.settings import given, tolerances
    from fjmodel.core.choices import Range
    try:
        fj.set_defaults({"limits.max_rate": 20.0, "divergence.max_error": 2.0,
                         "simulate.rtol": 1e-6, "sweep.atol": 1e-8})
        assert OperatingLimits().max_rate == 20.0 and DivergenceBounds().max_rate == 20.0
        assert DivergenceBounds().max_error == 2.0
        assert tolerances("simulate") == (1e-6, 1e-10)
        assert fj.SweepSpec(runs=1).atol == 1e-8
    finally:
        fj.reset_defaults()
    assert DivergenceBounds().max_error == 5.0 and tolerances("simulate", 1e-7) == (1e-7, 1e-10)
    for bad, message in (({"limits.max_torque": -1.0}, "defaults.limits.max_torque = -1 is "
                          "out of range; allowed range (0, 1e+12] N*m"),
                         ({"divergence.max_error": 0.0}, "divergence.max_error = 0 is out"),
                         ({"sweep.rtol": 0.5}, "defaults.sweep.rtol = 0.5 is out of range")):
        with pytest.raises(ValueError, match=re.escape(message)):
            fj.set_defaults(bad)
    for make, message in ((lambda: fj.SweepSpec(runs=1, rtol=0.0), "sweep.rtol = 0 is out"),
                          (lambda: tolerances("simulate", atol=1.0), "simulate.atol = 1 is out"),
                          (lambda: DivergenceBounds(max_gain=float("inf")),
                           "DivergenceBounds.max_gain = inf is not finite"),
                          (lambda: given("K", Range(0, 1), "a gain", per="leg"),
                           "per must be None, 'joint' or 'axis'"),
                          (lambda: given("K", Range(0, 1), "a gain", optional=True),
                           "optional only with per")):
        with pytest.raises(ValueError, match=re.escape(message)):
            make()
