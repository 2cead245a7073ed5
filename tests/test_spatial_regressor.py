"""The spatial regressor against Pinocchio: Y equals computeJointTorqueRegressor, Y θ its
inverse dynamics (the rotors as Pinocchio's armature), the Slotine–Li form M a + C v + G
with Pinocchio's Coriolis matrix, and the base count the rank of Pinocchio's regressor
with the armature columns appended, for the Panda, the UR5, a Kinova arm with continuous
joints and random chains (centres of mass anywhere, full inertia tensors)."""

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio", reason="pin (the dev extra) checks the regressor")

import fjmodel as fj  # noqa: E402
from fjmodel.core.chain import Drive, robot_from_arm  # noqa: E402
from fjmodel.core.spatial_regressor import base_regressor, standard_names  # noqa: E402
from fjmodel.core.urdf import example_urdf, load_robot  # noqa: E402
from test_spatial import ROBOTS, _config, _pinocchio, _random_urdf, _relative  # noqa: E402

TOL = 1e-10
RANK_TOL = 1e-9


def _case(case, tmp_path):
    if case in ROBOTS:
        return example_urdf(case), ROBOTS[case]
    return _random_urdf(tmp_path, int(case[-1])), ()


def _states(rng, n):
    return (rng.uniform(-np.pi, np.pi, n), *(rng.uniform(-2, 2, n) for _ in range(3)))


@pytest.mark.parametrize("case", list(ROBOTS) + ["random1", "random2"])
def test_the_regressor_is_pinocchios(case, tmp_path):
    urdf, locked = _case(case, tmp_path)
    rng = np.random.default_rng(3)
    robot = load_robot(urdf, locked=locked)
    n = robot.n_joints
    drives = tuple(Drive(1000.0, rng.uniform(1e-5, 1e-4), rng.uniform(50, 120))
                   for _ in range(n))
    robot = robot.with_drives(drives)
    b = base_regressor(robot)
    pm, d = _pinocchio(urdf, locked)
    pm.armature = np.array([dr.rotor_inertia * dr.gear_ratio ** 2 for dr in drives])
    W, worst = [], 0.0
    for _ in range(50):
        q, dq, v, a = _states(rng, n)
        qp = _config(pm, q)
        Yp = pin.computeJointTorqueRegressor(pm, d, qp, dq, a)
        worst = max(worst, _relative(b.full(q, dq, dq, a)[:, :10 * n], Yp))
        assert worst <= TOL
        # Y θ: the inverse dynamics, the rotors as armature
        assert _relative(b.torque(q, dq, dq, a), pin.rnea(pm, d, qp, dq, a)) <= TOL
        # the Slotine–Li form: M a + C(q, q̇) v + G with v ≠ q̇
        C = pin.computeCoriolisMatrix(pm, d, qp, dq)
        M = pin.crba(pm, d, qp)
        M = np.triu(M) + np.triu(M, 1).T
        G = pin.computeGeneralizedGravity(pm, d, qp)
        assert _relative(b.torque(q, dq, v, a), M @ a + C @ v + G) <= TOL
        W.append(np.hstack([Yp, np.diag(a)]))
    W = np.vstack(W)          # its numerical rank (a URDF's rpy of 1.5708 leaves 1e-12s)
    assert b.n_base == np.linalg.matrix_rank(W, tol=RANK_TOL * np.linalg.norm(W, 2))
    print(f"{case}: Y within {worst:.1e} of computeJointTorqueRegressor, {b.n_base} base "
          "parameters (the rank of Pinocchio's, armature appended)")
    assert b.theta.shape == (b.n_base,) and len(b.names) == b.n_base


def test_base_parameters_regroup_exactly():
    """Y_base θ_base = Y θ at fresh states (not those the structure was found at), and
    base_values maps another parameter set consistently."""
    robot = load_robot(example_urdf("ur5"))
    b = base_regressor(robot)
    rng = np.random.default_rng(11)
    names = standard_names(robot)
    other = rng.uniform(0.1, 2.0, len(names))
    theta_b = b.base_values(other)
    for _ in range(20):
        q, dq, v, a = _states(rng, robot.n_joints)
        full = b.full(q, dq, v, a)
        np.testing.assert_allclose(b.regressor(q, dq, v, a) @ theta_b, full @ other,
                                   rtol=1e-9, atol=1e-9)


def test_a_planar_arm_through_the_description():
    """The paper's arm filled into the description: its base regressor gives the planar
    rigid model's inverse dynamics (the rotors locked), and it names the classic base
    parameters (Izz_1 regroups everything about the first axis)."""
    params = fj.paper_parameters()
    robot = robot_from_arm(params)
    b = base_regressor(robot)
    model = fj.build_model("rigid", params, rotor_inertia=True)
    rng = np.random.default_rng(5)
    for _ in range(20):
        q, dq, _, a = _states(rng, 2)
        np.testing.assert_allclose(b.torque(q, dq, dq, a), model.inverse_dynamics(q, dq, a),
                                   rtol=1e-10, atol=1e-9)
    assert b.names[0] == "Izz_1" and b.n_base >= 4


def test_bad_input_is_one_line():
    with pytest.raises(ValueError, match="robot must be a Robot"):
        base_regressor("panda.urdf")
    b = base_regressor(load_robot(example_urdf("ur5")))
    with pytest.raises(ValueError, match="q: expected 6 finite numbers"):
        b.regressor(np.zeros(5), np.zeros(6), np.zeros(6), np.zeros(6))
