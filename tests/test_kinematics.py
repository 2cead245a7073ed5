import numpy as np

from fjmodel import Kinematics, paper_parameters
from fjmodel.testing import random_parameters


def test_two_link_matches_eq_48(rng):
    for _ in range(200):
        params = random_parameters(rng)
        kin = Kinematics(params)
        l1, l2 = (link.length for link in params.links)
        q, dq = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-2, 2, 2)
        s1, c1 = np.sin(q[0]), np.cos(q[0])
        s12, c12 = np.sin(q.sum()), np.cos(q.sum())
        expected = [l1 * c1 + l2 * c12, l1 * s1 + l2 * s12,
                    -l1 * s1 * dq[0] - l2 * s12 * dq.sum(), l1 * c1 * dq[0] + l2 * c12 * dq.sum()]
        np.testing.assert_allclose(kin.task_output(q, dq), expected, rtol=1e-13, atol=1e-13)


def test_jacobian_is_the_derivative_of_position(rng):
    for n in (1, 2, 4):
        kin = Kinematics(random_parameters(rng, n))
        q = rng.uniform(-np.pi, np.pi, n)
        h = 1e-6
        fd = np.column_stack([(kin.position(q + h * e) - kin.position(q - h * e)) / (2 * h)
                              for e in np.eye(n)])
        np.testing.assert_allclose(kin.jacobian(q), fd, atol=1e-8)


def test_reach_and_straight_arm():
    kin = Kinematics(paper_parameters(3))
    assert kin.reach == 13.5
    np.testing.assert_allclose(kin.position([0.0, 0.0, 0.0]), [13.5, 0.0], atol=1e-14)
    np.testing.assert_allclose(kin.position([np.pi / 2, 0.0, 0.0]), [0.0, 13.5], atol=1e-13)
