"""Spatial robots from URDF, derived from their energies, checked against Pinocchio: M, G,
C(q, q̇) q̇, the rigid ABA, the frames, the Spong forward dynamics and the armature, for
the Panda (fingers locked), the UR5, a Kinova arm and random chains; and the invariants."""

from importlib.util import find_spec
from pathlib import Path

import numpy as np
import pytest

from fjmodel.core.chain import Drive
from fjmodel.core.spatial import build_spatial_model
from fjmodel.core.urdf import example_urdf, load_robot

pin = pytest.importorskip("pinocchio")
#: yourdfpy parses the URDFs: looked up, not imported, at collection (its import, trimesh's,
#: cost each test worker about 2 s there; fjmodel.core.urdf imports it when it parses)
pytestmark = pytest.mark.skipif(find_spec("yourdfpy") is None, reason="yourdfpy not installed")

FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
ROBOTS = {"panda": FINGERS, "ur5": (), "kinova": ()}
TOL = 1e-10


def _pinocchio(path, locked=(), gravity=(0, 0, -9.81)):
    full = pin.buildModelFromUrdf(str(path))
    ids = [full.getJointId(j) for j in locked]
    model = pin.buildReducedModel(full, ids, pin.neutral(full)) if ids else full
    model.gravity.linear = np.array(gravity, dtype=float)
    return model, model.createData()


def _random_urdf(tmp: Path, seed: int, n: int = 5) -> Path:
    """A random chain: random axes and rpy origins, full inertia tensors, a fixed body
    between two moving ones, a continuous joint, a fixed tool at the tip."""
    rng = np.random.default_rng(seed)

    def inertial():
        sx, sy, sz = rng.uniform(0.01, 0.3, 3)               # second moments of the mass
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        I = Q @ np.diag([sy + sz, sx + sz, sx + sy]) @ Q.T    # a body's: triangle holds
        c = rng.uniform(-0.2, 0.2, 3)
        return (f'<inertial><origin xyz="{c[0]} {c[1]} {c[2]}" rpy="{rng.uniform(-1, 1)} '
                f'{rng.uniform(-1, 1)} {rng.uniform(-1, 1)}"/><mass value="{rng.uniform(0.5, 3)}"/>'
                f'<inertia ixx="{I[0, 0]}" ixy="{I[0, 1]}" ixz="{I[0, 2]}" iyy="{I[1, 1]}" '
                f'iyz="{I[1, 2]}" izz="{I[2, 2]}"/></inertial>')

    def origin():
        x = rng.uniform(-0.4, 0.4, 3)
        r = rng.uniform(-np.pi, np.pi, 3)
        return f'<origin xyz="{x[0]} {x[1]} {x[2]}" rpy="{r[0]} {r[1]} {r[2]}"/>'
    links = ['<link name="base"/>']
    joints = []
    parent = "base"
    for i in range(n):
        kind = "continuous" if i == 1 else "revolute"
        a = rng.normal(size=3)
        joints.append(f'<joint name="j{i}" type="{kind}"><parent link="{parent}"/>'
                      f'<child link="l{i}"/>{origin()}<axis xyz="{a[0]} {a[1]} {a[2]}"/>'
                      + ('<limit lower="-3" upper="3" effort="10" velocity="1"/>'
                         if kind == "revolute" else "") + '</joint>')
        links.append(f'<link name="l{i}">{inertial()}</link>')
        parent = f"l{i}"
        if i == 2:                                         # a fixed body in the middle
            joints.append(f'<joint name="fix{i}" type="fixed"><parent link="{parent}"/>'
                          f'<child link="f{i}"/>{origin()}</joint>')
            links.append(f'<link name="f{i}">{inertial()}</link>')
            parent = f"f{i}"
    joints.append(f'<joint name="tool_joint" type="fixed"><parent link="{parent}"/>'
                  f'<child link="tool"/>{origin()}</joint>')
    links.append(f'<link name="tool">{inertial()}</link>')
    path = tmp / f"random_{seed}.urdf"
    path.write_text(f'<robot name="random{seed}">' + "".join(links + joints) + "</robot>")
    return path


def _cases(tmp_path):
    out = [(example_urdf(name), locked) for name, locked in ROBOTS.items()]
    out += [(_random_urdf(tmp_path, s), ()) for s in (1, 2)]
    return out


def _config(pm, q) -> np.ndarray:
    """Pinocchio's configuration of angles q: a continuous joint is (cos q, sin q)."""
    out = []
    for joint, qi in zip(list(pm.joints)[1:], q):
        out += [np.cos(qi), np.sin(qi)] if joint.nq == 2 else [qi]
    return np.array(out)


def _relative(a, b) -> float:
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


@pytest.mark.parametrize("case", list(ROBOTS) + ["random1", "random2"])
def test_rigid_model_equals_pinocchio(case, tmp_path):
    path, locked = ({n: (example_urdf(n), lk) for n, lk in ROBOTS.items()} | {
        "random1": (None, ()), "random2": (None, ())})[case]
    if path is None:
        path = _random_urdf(tmp_path, int(case[-1]))
    robot = load_robot(path, locked=locked)
    m = build_spatial_model("rigid", robot)
    pm, d = _pinocchio(path, locked)
    assert pm.nv == robot.n_joints
    assert tuple(pm.names[1:]) == robot.joint_names
    rng = np.random.default_rng(7)
    worst = dict.fromkeys(("M", "G", "Cv", "aba", "frames"), 0.0)
    for _ in range(50):
        q, v, tau = rng.uniform(-np.pi, np.pi, (3, robot.n_joints))
        qp = _config(pm, q)
        M = pin.crba(pm, d, qp)
        M = np.triu(M) + np.triu(M, 1).T
        G = pin.computeGeneralizedGravity(pm, d, qp)
        worst["M"] = max(worst["M"], _relative(m.mass_matrix(q), M))
        worst["G"] = max(worst["G"], _relative(m.gravity(q), G))
        worst["Cv"] = max(worst["Cv"], _relative(m.coriolis_vector(q, v),
                                                 pin.nonLinearEffects(pm, d, qp, v) - G))
        worst["aba"] = max(worst["aba"], _relative(
            m.forward_dynamics(np.r_[q, v], tau)[robot.n_joints:], pin.aba(pm, d, qp, v, tau)))
        pin.framesForwardKinematics(pm, d, qp)
        for f in robot.frames:
            if pm.existFrame(f.name):
                ours = m.frame_position(q, f.name)
                worst["frames"] = max(worst["frames"], _relative(
                    ours, d.oMf[pm.getFrameId(f.name)].translation))
    assert max(worst.values()) <= TOL, worst


def _drives(robot, rng):
    return tuple(Drive(rng.uniform(500, 5000), rng.uniform(1e-5, 1e-3), rng.uniform(1, 120),
                       0.0) for _ in robot.joints)


@pytest.mark.slow
def test_spong_forward_dynamics_equals_pinocchio():
    """Spong: the links under ABA with τ_link = K (q_m − q), the rotors N² J_m q̈_m =
    τ − K (q_m − q)."""
    path = example_urdf("panda")
    rng = np.random.default_rng(3)
    robot = load_robot(path, locked=FINGERS)
    robot = robot.with_drives(_drives(robot, rng))
    m = build_spatial_model("linear", robot)
    pm, d = _pinocchio(path, FINGERS)
    n = robot.n_joints
    K = np.array([dr.stiffness for dr in robot.drives])
    B = np.array([dr.rotor_inertia * dr.gear_ratio ** 2 for dr in robot.drives])
    for _ in range(50):
        q, v, qm, vm, tau = rng.uniform(-1, 1, (5, n))
        qm = q + 0.01 * qm
        xdot = m.forward_dynamics(np.r_[q, v, qm, vm], tau)
        spring = K * (qm - q)
        assert _relative(xdot[n:2 * n], pin.aba(pm, d, q, v, spring)) <= TOL
        assert _relative(xdot[3 * n:], (tau - spring) / B) <= TOL


def test_the_rigid_model_carries_the_armature():
    path = example_urdf("ur5")
    rng = np.random.default_rng(4)
    robot = load_robot(path)
    robot = robot.with_drives(_drives(robot, rng))
    m = build_spatial_model("rigid", robot)
    pm, d = _pinocchio(path)
    pm.armature = np.array([dr.rotor_inertia * dr.gear_ratio ** 2 for dr in robot.drives])
    for _ in range(20):
        q, v, tau = rng.uniform(-np.pi, np.pi, (3, 6))
        assert _relative(m.forward_dynamics(np.r_[q, v], tau)[6:],
                         pin.aba(pm, d, q, v, tau)) <= TOL


def test_mass_matrix_spd_and_the_power_identity(tmp_path):
    """M symmetric positive definite; q̇ᵀ Ṁ q̇ = 2 q̇ᵀ C(q, q̇) q̇ (Ṁ − 2C skew along q̇)."""
    robot = load_robot(_random_urdf(tmp_path, 5))
    m = build_spatial_model("rigid", robot)
    rng = np.random.default_rng(5)
    for _ in range(20):
        q, v = rng.uniform(-np.pi, np.pi, (2, robot.n_joints))
        M = m.mass_matrix(q)
        assert np.allclose(M, M.T, atol=1e-13) and np.linalg.eigvalsh(M).min() > 0
        h = 1e-6
        Mdot = (m.mass_matrix(q + h * v) - m.mass_matrix(q - h * v)) / (2 * h)
        assert abs(v @ Mdot @ v - 2 * v @ m.coriolis_vector(q, v)) <= 1e-6 * max(
            1.0, abs(v @ Mdot @ v))


@pytest.mark.slow
def test_energy_is_conserved_without_dissipation():
    from scipy.integrate import solve_ivp
    path = example_urdf("ur5")
    robot = load_robot(path)
    robot = robot.with_drives(tuple(Drive(2000.0, 1e-4, 50.0) for _ in robot.joints))
    m = build_spatial_model("linear", robot)
    x0 = m.rest_state([0.3, -1.0, 1.2, 0.2, -0.5, 0.1])
    x0[6:12] = [0.5, -0.3, 0.2, 0.4, -0.6, 1.0]
    f = m.functions["forward_dynamics"]
    sol = solve_ivp(lambda t, x: np.asarray(f(x, np.zeros(6), m.p)).ravel(), (0, 0.5), x0,
                    method="DOP853", rtol=1e-11, atol=1e-12)
    E = [m.energy(x) for x in sol.y.T]
    assert np.ptp(E) <= 1e-7 * max(1.0, abs(E[0]))


@pytest.mark.slow
def test_rest_state_holds_against_gravity():
    path = example_urdf("panda")
    robot = load_robot(path, locked=FINGERS)
    robot = robot.with_drives(tuple(Drive(3000.0, 5e-5, 100.0) for _ in robot.joints))
    m = build_spatial_model("linear", robot)
    q = np.array([0.1, -0.6, 0.2, -2.0, 0.1, 1.5, 0.7])
    x = m.rest_state(q)
    hold = np.array([d.stiffness for d in robot.drives]) * (x[14:21] - q)
    np.testing.assert_allclose(m.forward_dynamics(x, hold), 0.0, atol=1e-9)


@pytest.mark.slow
def test_every_drive_element_in_the_spatial_model():
    """Link friction on q̇, motor friction on N q̇_m, damping on the torsion rate, torque
    limits and the nonlinear joint (eq. 18), against Pinocchio's ABA and the motor
    equation written out."""
    import dataclasses

    from fjmodel.core.params import Friction
    path = example_urdf("panda")
    robot = load_robot(path, locked=FINGERS)
    rng = np.random.default_rng(11)
    drives = tuple(Drive(rng.uniform(500, 5000), rng.uniform(1e-5, 1e-4), 100.0,
                         rng.uniform(0.5, 3.0), Friction(0.2, 50.0, 10.0, 1.0, 20.0, 0.5),
                         Friction(0.0, 0.0, 0.0, 0.01, 30.0, 1e-4), 40.0, rng.uniform(0, 500),
                         rng.uniform(0, 50), 2000.0) for _ in robot.joints)
    pm, d = _pinocchio(path, FINGERS)

    def makkar(v, f):
        return (f.gamma1 * (np.tanh(f.gamma2 * v) - np.tanh(f.gamma3 * v))
                + f.gamma4 * np.tanh(f.gamma5 * v) + f.gamma6 * v)
    for kind in ("linear", "nonlinear"):
        r = robot.with_drives(drives if kind == "nonlinear" else tuple(
            dataclasses.replace(dr, a1=0.0, k_sw=0.0) for dr in drives))
        m = build_spatial_model(kind, r)
        n = r.n_joints
        for _ in range(20):
            q, v, qm, vm = rng.uniform(-1, 1, (4, n))
            qm = q + 0.02 * qm
            tau = rng.uniform(-80, 80, n)
            delta = qm - q
            spring = np.array([dr.a1 * e ** 3 + dr.stiffness * e -
                               dr.k_sw * np.exp(-dr.a_sw * e * e) * e
                               for dr, e in zip(r.drives, delta)])
            damp = np.array([dr.damping for dr in r.drives]) * (vm - v)
            link = np.array([makkar(v[i], dr.friction) for i, dr in enumerate(r.drives)])
            motor = np.array([100.0 * makkar(100.0 * vm[i], dr.motor_friction)
                              for i, dr in enumerate(r.drives)])
            xdot = m.forward_dynamics(np.r_[q, v, qm, vm], tau)
            assert _relative(xdot[n:2 * n], pin.aba(pm, d, q, v, spring + damp - link)) <= TOL
            sat = np.clip(tau, -40.0, 40.0)
            B = np.array([dr.rotor_inertia * 100.0 ** 2 for dr in r.drives])
            assert _relative(xdot[3 * n:], (sat - spring - damp - motor) / B) <= TOL


@pytest.mark.parametrize("arm", ["vertical_3link", "lab_2link"])
@pytest.mark.parametrize("kind", ["rigid", "linear", "nonlinear"])
def test_a_planar_arm_through_the_description_is_the_planar_model(arm, kind):
    """Today's planar arms are one way to fill the mechanism description: derived through
    it they are the planar models (to 1e-15)."""
    import fjmodel as fj
    from fjmodel.core.chain import robot_from_arm
    params = fj.load_parameters(Path(__file__).resolve().parents[1] / "examples" / "arms" /
                                f"{arm}.toml")
    planar = fj.build_model(kind, params, rotor_coupling="none" if kind != "rigid" else None,
                            **({"rotor_inertia": True} if kind == "rigid" else {}))
    spatial = build_spatial_model(kind, robot_from_arm(params))
    rng = np.random.default_rng(2)
    for _ in range(20):
        x = fj.testing.random_state(rng, params.n_links, kind != "rigid")
        tau = rng.uniform(-5, 5, params.n_links)
        assert _relative(spatial.forward_dynamics(x, tau), planar.forward_dynamics(x, tau)) \
            <= 1e-13
        q = x[:params.n_links]
        np.testing.assert_allclose(spatial.frame_position(q, "tip"),
                                   planar.frame_position(q, "tip"), atol=1e-14)


@pytest.mark.slow
def test_the_cli_for_a_urdf(tmp_path, capsys):
    """fjm equations --urdf (one entry in full; every term named), fjm codegen --urdf and
    fjm check-c --urdf: the robot's kernels under the strict flags, bit-identical."""
    from fjmodel.cli import main
    urdf = str(example_urdf("panda"))
    drives = str(Path(__file__).resolve().parents[1] / "examples" / "robots" /
                 "panda_drives.toml")
    lock = ",".join(FINGERS)
    assert main(["equations", "--model", "linear", "--urdf", urdf, "--drives", drives,
                 "--lock", lock, "--entry", "M(7,6)"]) == 0
    out = capsys.readouterr().out
    assert "M(6,7), " in out and "M67 = " in out and "Iyz_7" in out
    assert main(["equations", "--model", "linear", "--urdf", urdf, "--drives", drives,
                 "--lock", lock]) == 0
    out = capsys.readouterr().out
    for term in ("Gravity G(q)", "Joint damping d (dq - dqm)", "Torque limits: sat(tau_i)",
                 "  tau_k1 = ", "Jm1 ddqm1 + tau_k1 - D1 = sat(tau1)"):
        assert term in out, term
    assert "operations (--entry M(1,1))" in out          # too long to read: its count
    assert main(["equations", "--model", "rigid", "--urdf", urdf, "--lock", lock,
                 "--entry", "M(9,1)"]) == 2
    assert "allowed" in capsys.readouterr().err
    gen = tmp_path / "gen"
    assert main(["codegen", "--urdf", urdf, "--drives", drives, "--lock", lock, "--out",
                 str(gen)]) == 0
    assert (gen / "fj_panda_linear_forward_dynamics.c").exists()
    capsys.readouterr()
    assert main(["check-c", "--urdf", urdf, "--drives", drives, "--lock", lock,
                 "--generated", str(gen), "--samples", "50"]) == 0
    out = capsys.readouterr().out
    assert "all met" in out and "fj_panda_linear_rk4_step" in out
    assert main(["check-c", "--urdf", urdf, "--lock", lock, "--generated", str(gen)]) == 2
    assert "holds the C of panda (linear)" in capsys.readouterr().err


@pytest.mark.slow
def test_rest_serves_a_urdf_and_fmu_asks_for_its_moves(capsys):
    import json

    from fjmodel.cli import main
    urdf = str(example_urdf("panda"))
    drives = str(Path(__file__).resolve().parents[1] / "examples" / "robots" /
                 "panda_drives.toml")
    lock = ",".join(FINGERS)
    assert main(["rest", "--model", "linear", "--urdf", urdf, "--drives", drives, "--lock",
                 lock, "--q=0,-0.785,0,-2.356,0,1.571,0.785", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    k = np.array([7000.0] * 4 + [3000.0] * 3)
    np.testing.assert_allclose(np.array(r["torsion"]) * k, r["torque_Nm"], rtol=1e-9,
                               atol=1e-12)
    assert main(["fmu", "--out", "x", "--urdf", urdf, "--drives", drives, "--lock", lock]) == 2
    assert "--urdf: give --trajectory MOVES.toml" in capsys.readouterr().err


@pytest.mark.parametrize("arm", ["vertical_3link", "lab_2link"])
def test_the_energy_coupling_of_a_planar_arm_is_the_planar_models(arm):
    """Each rotor spinning on the body that carries it (rotor_coupling="energy"): through
    the description, a planar arm's model is the planar energy-coupled model (its rotors'
    T = ½ J_m (θ̇_{i−1} + N q̇_m)², hand-written in core.energies) to 1e-13."""
    import fjmodel as fj
    from fjmodel.core.chain import robot_from_arm
    params = fj.load_parameters(Path(__file__).resolve().parents[1] / "examples" / "arms" /
                                f"{arm}.toml")
    planar = fj.build_model("linear", params, rotor_coupling="energy")
    spatial = build_spatial_model("linear", robot_from_arm(params), rotor_coupling="energy")
    rng = np.random.default_rng(9)
    n = params.n_links
    for _ in range(20):
        x = fj.testing.random_state(rng, n, True)
        tau = rng.uniform(-5, 5, n)
        assert _relative(spatial.forward_dynamics(x, tau), planar.forward_dynamics(x, tau)) \
            <= 1e-13
        np.testing.assert_allclose(np.asarray(spatial.functions["full_mass_matrix"](
            x[:n], spatial.p)), planar.full_mass_matrix(x[:n]), atol=1e-13)


def test_the_energy_coupling_equals_pinocchio_with_each_rotor_a_body():
    """Rotor i as its own body in Pinocchio: a revolute joint about joint i's axis at its
    origin, on the body that carries joint i, inertia J_m about the axis and none across.
    The model is built from the description in depth-first order (rotor i just before
    joint i: Pinocchio's algorithms need each subtree's velocities contiguous). With
    θ_i = N_i q_mi, our full mass matrix is Pᵀ M_pin P."""
    path = example_urdf("ur5")
    rng = np.random.default_rng(8)
    robot = load_robot(path)
    robot = robot.with_drives(_drives(robot, rng))
    m = build_spatial_model("linear", robot, rotor_coupling="energy")
    n = robot.n_joints
    pm, parent = pin.Model(), 0
    for i, (joint, body, drive) in enumerate(zip(robot.joints, robot.bodies, robot.drives)):
        a = np.array(joint.axis)
        placement = pin.SE3(joint.origin[:3, :3], joint.origin[:3, 3])
        rotor = pm.addJoint(parent, pin.JointModelRevoluteUnaligned(a), placement, f"rotor{i}")
        pm.appendBodyToJoint(rotor, pin.Inertia(0.0, np.zeros(3),
                                                drive.rotor_inertia * np.outer(a, a)),
                             pin.SE3.Identity())
        link = pm.addJoint(parent, pin.JointModelRevoluteUnaligned(a), placement, joint.name)
        pm.appendBodyToJoint(link, pin.Inertia(body.mass, np.array(body.com), body.inertia),
                             pin.SE3.Identity())
        parent = link
    d = pm.createData()
    P = np.zeros((2 * n, 2 * n))                  # pin's v = [θ1, q1, θ2, q2, ...] = P z
    for i, drive in enumerate(robot.drives):
        P[2 * i, n + i] = drive.gear_ratio
        P[2 * i + 1, i] = 1.0
    for _ in range(20):
        q, theta = rng.uniform(-np.pi, np.pi, (2, n))
        qp = np.ravel(np.column_stack([theta, q]))
        M = pin.crba(pm, d, qp)
        M = np.triu(M) + np.triu(M, 1).T
        ours = np.asarray(m.functions["full_mass_matrix"](q, m.p))
        assert _relative(ours, P.T @ M @ P) <= TOL
        # the forward dynamics: the springs on the links, the torque less the springs on
        # the rotors (a generalized force on θ is 1/N of the one on q_m)
        dq, dqm, tau = rng.uniform(-1, 1, (3, n))
        qm = q + rng.uniform(-0.01, 0.01, n)
        N = np.array([dr.gear_ratio for dr in robot.drives])
        spring = np.array([dr.stiffness for dr in robot.drives]) * (qm - q)
        v = P @ np.r_[dq, dqm]
        f = np.ravel(np.column_stack([(tau - spring) / N, spring]))
        acc = np.linalg.solve(P, pin.aba(pm, d, np.ravel(np.column_stack([N * qm, q])), v, f))
        xdot = m.forward_dynamics(np.r_[q, dq, qm, dqm], tau)
        assert _relative(np.r_[xdot[n:2 * n], xdot[3 * n:]], acc) <= TOL


@pytest.mark.slow
def test_a_folded_export_checks_and_refuses_other_numbers(tmp_path, capsys):
    """fjm codegen --urdf --fold-parameters: kernels without p, fewer operations, equal to
    CasADi; check-c with other drives is one line, not a silent mismatch."""
    from fjmodel.cli import main
    urdf = str(example_urdf("ur5"))
    drives = Path(__file__).resolve().parents[1] / "examples" / "robots" / "panda_drives.toml"
    ur5 = tmp_path / "ur5_drives.toml"
    names = load_robot(urdf).joint_names
    body = drives.read_text().split("[drives.")[1].split("\n", 1)[1].split("\n\n")[0]
    ur5.write_text("schema = 1\n" + "".join(f"\n[drives.{j}]\n{body}\n" for j in names))
    gen = tmp_path / "gen"
    common = ["--urdf", urdf, "--drives", str(ur5), "--model", "linear"]
    assert main(["codegen", *common, "--out", str(gen), "--fold-parameters"]) == 0
    assert "its numbers folded in" in capsys.readouterr().out
    assert "_LINEAR_FOLDED 1\n" in (gen / "fj_robot.h").read_text()
    assert main(["check-c", *common, "--generated", str(gen), "--samples", "50"]) == 0
    assert "all met" in capsys.readouterr().out
    stiffer = tmp_path / "stiffer.toml"
    stiffer.write_text(ur5.read_text().replace("stiffness = 7000.0", "stiffness = 7100.0"))
    assert main(["check-c", "--urdf", urdf, "--drives", str(stiffer), "--model", "linear",
                 "--generated", str(gen)]) == 2
    err = capsys.readouterr().err
    assert "other numbers folded in" in err and len(err.strip().splitlines()) == 1


def test_the_default_task_frame_is_not_a_locked_finger():
    """The last frame of the last moving body, except those a locked joint carries: the
    Panda with its fingers locked works at its hand's TCP, not at a fingertip."""
    robot = load_robot(example_urdf("panda"), locked=FINGERS)
    assert robot.task_frame == "panda_hand_tcp"
    assert load_robot(example_urdf("ur5")).task_frame == "tool0"
    assert load_robot(example_urdf("panda"), locked=FINGERS,
                      task_frame="panda_link8").task_frame == "panda_link8"
