"""Overshoot and torque metrics on synthetic runs with known answers."""

import numpy as np
import pytest

from fjmodel.sim.metrics import corner_overshoots
from fjmodel.sim.trajectory import square


def _bumped(path, t, sizes):
    """The desired path plus, after each corner, an excursion of known size along the
    old direction: a·s·e^(1−s) peaks at exactly a for s = (t − t_c)/1 s = 1."""
    pos = path.command(t)[:, :2].copy()
    for tc, a in zip(path.corner_times, sizes):
        s = np.clip(t - tc, 0, None)
        pos += np.outer(a * s * np.exp(1 - s), path.direction_before(tc))
    return pos


def test_known_overshoot_per_corner():
    path = square()
    t = np.linspace(0, 60, 60001)
    sizes = [0.5, 0.1, 0.03]
    np.testing.assert_allclose(corner_overshoots(t, _bumped(path, t, sizes), path), sizes,
                               rtol=1e-6)


def test_lagging_path_has_no_overshoot():
    path = square()
    t = np.linspace(0, 60, 6001)
    late = path.command(np.clip(t - 0.5, 0, None))[:, :2]      # half a second behind
    assert corner_overshoots(t, late, path) == [0.0, 0.0, 0.0]


def test_overshoot_is_measured_beyond_the_new_side_only():
    """A sideways error (along the new direction) is not an overshoot."""
    path = square()
    t = np.linspace(0, 60, 6001)
    pos = path.command(t)[:, :2].copy()
    w = (t > 15) & (t < 16)
    pos[w] += [0.0, 0.0]
    pos[w, 0] -= 0.3                   # at the first corner the new direction is -x
    assert corner_overshoots(t, pos, path)[0] == pytest.approx(0.0, abs=1e-12)


def test_peak_torque_after_the_transient_is_judged_from_a_quarter_side_on():
    """The transient is the first quarter of the first side (3.75 s of the square): a
    spike just before it is left out, one at exactly 3.75 s counts, and the times are
    those of the peaks."""
    import dataclasses

    from fjmodel import NonadaptiveSettings, build_model, simulate
    from fjmodel.sim.metrics import evaluate
    r = simulate(build_model("linear"), square(), NonadaptiveSettings(), t_end=20.0)
    tau = np.zeros_like(r.tau)
    at = {t: int(np.argmin(np.abs(r.t - t))) for t in (0.0, 3.74, 3.75, 12.0)}
    tau[at[0.0], 0] = 50.0          # the initial step
    tau[at[3.74], 0] = 30.0         # still the transient
    tau[at[3.75], 1] = -20.0        # the first sample after it (|τ| counts)
    tau[at[12.0], 0] = 8.0
    m = evaluate(dataclasses.replace(r, tau=tau))
    assert m.peak_torque_Nm == [50.0, 20.0] and m.peak_torque_time_s == [0.0, 3.75]
    assert m.peak_torque_after_transient_Nm == [8.0, 20.0]
    assert m.peak_torque_after_transient_time_s == [12.0, 3.75]
