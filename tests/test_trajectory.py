import numpy as np
import pytest

from fjmodel.core.kinematics import Elbow, inverse_kinematics
from fjmodel.sim.trajectory import check_workspace, circle, line, square


def test_square_geometry_and_timing():
    p = square()
    assert p.duration == 60.0
    np.testing.assert_allclose(p.corner_times, [15, 30, 45])
    np.testing.assert_allclose(p.command(0.0), [6.3, -6.3, 0.0, 0.84])       # starts up
    np.testing.assert_allclose(p.command(15.0), [6.3, 6.3, -0.84, 0.0])     # right-continuous
    np.testing.assert_allclose(p.command(14.999999)[2:], [0.0, 0.84])
    np.testing.assert_allclose(p.command(22.5)[:2], [0.0, 6.3])
    np.testing.assert_allclose(p.command(61.0), [6.3, -6.3, 0.0, 0.0])      # holds at rest
    assert np.hypot(6.3, 6.3) == pytest.approx(8.91, abs=1e-3)


def test_repetitions_add_the_start_corner():
    p = square(repetitions=5)
    assert p.duration == 300.0
    assert len(p.corner_times) == 19                 # 4 per lap, less the very end
    np.testing.assert_allclose(p.corner_times[4 * 2 + 2], 165.0)


def test_workspace_rejects_a_square_too_large():
    with pytest.raises(ValueError) as err:
        check_workspace(square(side=13.0), (4.5, 4.5))
    msg = str(err.value)
    assert "leaves the workspace" in msg and "reach is 9 m" in msg and "(6.500, -6.500)" in msg
    check_workspace(square(), (4.5, 4.5))            # the paper's square fits, 0.09 m inside


def test_inner_singularity_rejected():
    with pytest.raises(ValueError, match="inner singular region"):
        check_workspace(line((0.5, 0.0), (3.0, 0.0), 5.0), (4.5, 3.0))


@pytest.mark.parametrize("elbow", list(Elbow))
def test_inverse_kinematics_round_trip(elbow):
    from fjmodel import Kinematics, paper_parameters
    kin = Kinematics(paper_parameters())
    for pt in [(6.3, -6.3), (-6.3, 6.3), (3.0, 1.0)]:
        q = inverse_kinematics(pt, (4.5, 4.5), elbow)
        np.testing.assert_allclose(kin.position(q), pt, atol=1e-12)
        assert np.sign(q[1]) == (1 if elbow is Elbow.UP else -1)


def test_circle_and_line():
    c = circle(5.0, 20.0)
    pts = c.sample(500)
    assert np.abs(np.hypot(*pts.T) - 5.0).max() < 5e-4
    assert c.duration == pytest.approx(20.0)
    ln = line((5.0, 0.0), (0.0, 5.0), 10.0)
    np.testing.assert_allclose(ln.command(5.0), [2.5, 2.5, -0.5, 0.5])
    assert len(ln.corner_times) == 0


@pytest.mark.parametrize("make", [lambda: square(side=-1), lambda: square(repetitions=0),
                                  lambda: line((0, 0), (1, 1), 0.0), lambda: circle(0, 1)])
def test_bad_paths(make):
    with pytest.raises(ValueError):
        make()


def test_path_is_now_trajectory_and_the_old_name_warns():
    """``Path`` clashed with ``pathlib.Path``: it is ``Trajectory``; the old name works for
    one release, with a DeprecationWarning."""
    import fjmodel as fj
    from fjmodel.sim import trajectory
    with pytest.warns(DeprecationWarning, match="Trajectory"):
        assert fj.Path is fj.Trajectory
    with pytest.warns(DeprecationWarning, match="Trajectory"):
        assert trajectory.Path is trajectory.Trajectory
    assert isinstance(fj.square(), fj.Trajectory)


def test_the_paths_own_polynomials_and_union_are_numpys_bit_for_bit():
    """Horner's rule and the sorted union (kept off numpy.polynomial and numpy.ma, which
    cost 40 ms of every process start) give numpy's numbers exactly."""
    import numpy as np

    from fjmodel.sim.trajectory import _polyval, _union
    rng = np.random.default_rng(3)
    for k in (1, 2, 4, 6):
        c = rng.normal(size=(k, 2))
        for x in (rng.normal(size=40), np.float64(0.7)):
            assert np.array_equal(_polyval(x, c), np.polynomial.polynomial.polyval(x, c))
    a = rng.normal(size=200)
    b = np.r_[a[:7], 2.5, 2.5]
    assert np.array_equal(_union(a, b), np.union1d(a, b))
    assert _union(np.zeros(0), []).size == 0


@pytest.mark.parametrize("segments, message", [
    ([((0.0, 1.0), ((0.0, 0.0), (1.0, 0.0))), ((1.5, 2.0), ((1.0, 0.0), (0.0, 1.0)))],
     "path 'p': segment 1 starts at 1.5 s, segment 0 ends at 1 s; segments must be "
     "contiguous"),
    ([((0.0, 1.0), ((0.0, 0.0), (1.0, 0.0))), ((1.0, 2.0), ((1.0, 0.25), (0.0, 1.0)))],
     "path 'p': the position jumps by 0.25 m at t = 1 s (segment 1); a path must be "
     "continuous"),
    ([((0.0, 1.0), ((0.0, 0.0), (0.0, 0.0), (2.0, 0.0))), ((1.0, 2.0), ((2.0, 0.0),)),
      ((2.0, 3.0), ((2.0, 1.0),))],
     "path 'p': the position jumps by 1 m at t = 2 s (segment 2)"),
    ([((0.0, 1.0), ((0.0, 0.0), (2000.0, 0.0))), ((1.0, 2.0), ((2000.0, 0.0),))],
     "path 'p'.position = 2000 is out of range; allowed range [-1000, 1000] m"),
    ([((0.5, 1.0), ((0.0, 0.0),))], "path 'p' must start at t = 0; starts at 0.5 s"),
])
def test_a_path_is_contiguous_continuous_and_in_range(segments, message):
    """Checked over all segments at once (a square of 10,000 laps is 40,000 of them), each
    error naming the first offending segment."""
    from fjmodel.sim.trajectory import Segment, Trajectory
    with pytest.raises(ValueError) as err:
        Trajectory(tuple(Segment(t0, t1, c) for (t0, t1), c in segments), name="p")
    assert str(err.value).startswith(message), str(err.value)


def test_a_long_square_is_its_laps():
    """square(repetitions=n) is n laps of the same four sides, at the accumulated times."""
    p = square(repetitions=3)
    assert len(p.segments) == 12 and p.duration == 180.0
    for k, s in enumerate(p.segments):
        assert s.coefficients == p.segments[k % 4].coefficients
        assert s.t0 == p.segments[k - 1].t1 if k else s.t0 == 0.0
    np.testing.assert_allclose(p.command(150.0), square().command(30.0))
