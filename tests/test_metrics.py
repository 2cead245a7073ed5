"""Overshoot and torque metrics on synthetic runs with known answers."""

import numpy as np
import pytest

from fjmodel.metrics import corner_overshoots
from fjmodel.trajectory import square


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
