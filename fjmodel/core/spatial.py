"""Models of a spatial serial chain (``chain.Robot``) from their energies.

Per body i, in its own frame, with its standard parameters π_i = [m, h = m c, J] (J the
inertia about the body's origin; linear in everything below):

    T_i = ½ m |v_i|² + v_i · (ω_i × h) + ½ ω_iᵀ J ω_i,      U_i = −gᵀ (m p_i + R_i h),

v_i and ω_i the velocity of the body's origin and its angular velocity, built recursively
from the parent's (ω_i = R_qᵀ R_oᵀ ω_p + a_i q̇_i, v_i = R_qᵀ R_oᵀ (v_p + ω_p × r_o), R_o
and r_o the joint's fixed origin, R_q its turn q_i about a_i), so that no rotated vector
is ever squared; p_i, R_i the body's pose in the base frame. The drives add Spong's model
(eqs. 8–11): each rotor's own rotation T_m = ½ J_m (N q̇_m)², the spring ½ k (q_m − q)²,
the damping d (q̇_m − q̇) as a dissipative element, τ on the motor coordinates (state
and torque on the link side of the gears, as for the planar arms). The rigid model carries
the rotors as reflected inertia N² J_m on its joints (Pinocchio's ``armature``) when the
robot has drives. Euler–Lagrange (``lagrange.derive``) gives M, C q̇, G and the forward
dynamics by a Schur complement and an LDLᵀ solve of the derived M; nothing is hand-typed.

Every Function takes the packed parameters ``p`` last: the bodies' standard parameters
(10 each, Pinocchio's order), then per joint [k, J_m, N, d], then the gravity vector.

Examples
--------
>>> from fjmodel.core.urdf import example_urdf, load_robot
>>> m = build_spatial_model("rigid", load_robot(example_urdf("ur5")))
>>> m.mass_matrix([0.0] * 6).shape, m.n_links
((6, 6), 6)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from . import energies
from .chain import Robot
from .choices import vector
from .derived_cache import disk_cached
from .folding import fold_powers_of_two
from .lagrange import coriolis_vector, derive
from .params import StateLayout

__all__ = ["SpatialModel", "parameter_vector", "build_spatial_model", "parameter_names", "pack_parameters",
           "DRIVE_FIELDS"]

#: per joint, after the bodies' standard parameters: Spong's k (a2 of the nonlinear
#: joint), the rotor, the damping, the torque limit, the nonlinear joint's a1, k_sw, a_sw,
#: link and motor friction (eq. 14)
DRIVE_FIELDS = ("k", "Jm", "N", "d", "taumax", "a1", "ksw", "asw",
                *(f"g{i}" for i in range(1, 7)), *(f"gm{i}" for i in range(1, 7)))
_STANDARD = ("m", "hx", "hy", "hz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")


def parameter_names(robot: Robot) -> list[str]:
    n = robot.n_joints
    return ([f"{s}_{i + 1}" for i in range(n) for s in _STANDARD] +
            [f"{s}_{i + 1}" for i in range(n) for s in DRIVE_FIELDS] + ["gx", "gy", "gz"])


def pack_parameters(robot: Robot) -> np.ndarray:
    """``p`` of the robot (``parameter_names`` order)."""
    from .chain import Drive
    drives = robot.drives or (Drive(1.0, 1.0),) * robot.n_joints      # placeholders
    out = [b.standard_parameters for b in robot.bodies]
    out += [np.array([d.stiffness, d.rotor_inertia, d.gear_ratio, d.damping,
                      d.torque_limit, d.a1, d.k_sw, d.a_sw, *d.friction.gammas,
                      *d.motor_friction.gammas]) for d in drives]
    return np.concatenate(out + [np.array(robot.gravity)])


@dataclass(frozen=True)
class _Effects:
    """The drive elements a robot's drives use (each out of the graph when neutral)."""

    damping: bool
    torque_limits: bool
    link_friction: bool
    motor_friction: bool

    @classmethod
    def of(cls, robot: Robot) -> "_Effects":
        d = robot.drives or ()
        return cls(any(x.damping for x in d), any(np.isfinite(x.torque_limit) for x in d),
                   any(any(x.friction.gammas) for x in d),
                   any(any(x.motor_friction.gammas) for x in d))


def identifier(name: str) -> str:
    """A robot's name as a C identifier part (letters, digits, single underscores)."""
    import re
    out = re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9]", "_", name)).strip("_") or "robot"
    return out if out[0].isalpha() else f"r{out}"


def _skew(a):
    return ca.vertcat(ca.horzcat(0, -a[2], a[1]), ca.horzcat(a[2], 0, -a[0]),
                      ca.horzcat(-a[1], a[0], 0))


def _turn(axis, q) -> ca.SX:
    """Rotation by q about the unit axis (Rodrigues); exact zeros where the axis has them."""
    a = [float(v) for v in axis]
    c, s = ca.cos(q), ca.sin(q)
    t = 1 - c
    x, y, z = a
    return ca.vertcat(
        ca.horzcat(c + x * x * t, x * y * t - z * s, x * z * t + y * s),
        ca.horzcat(y * x * t + z * s, c + y * y * t, y * z * t - x * s),
        ca.horzcat(z * x * t - y * s, z * y * t + x * s, c + z * z * t))


def _clean(M: np.ndarray) -> ca.SX:
    """A numeric matrix as SX, its round-off zeros exact (URDF rpy of 1.5708 rad)."""
    M = np.where(np.abs(M) < 1e-15, 0.0, M)
    return ca.SX(ca.DM(M))


def _standard(pi):
    m, h = pi[0], ca.vertcat(pi[1], pi[2], pi[3])
    J = ca.vertcat(ca.horzcat(pi[4], pi[5], pi[7]), ca.horzcat(pi[5], pi[6], pi[8]),
                   ca.horzcat(pi[7], pi[8], pi[9]))
    return m, h, J


@dataclass(frozen=True)
class _Kinematics:
    R: list        # body orientations in the base frame
    p: list        # body origins in the base frame
    T: ca.SX       # the bodies' kinetic energy
    U: ca.SX       # their potential energy
    #: the angular velocity of the body carrying joint i, along joint i's axis (what its
    #: rotor turns with besides its own rotation: the energy coupling)
    carrier_spin: list


def _chain(robot: Robot, q, dq, P) -> _Kinematics:
    """Poses, velocities and energies of the bodies, recursively (module docstring)."""
    R, p = ca.SX.eye(3), ca.SX.zeros(3)
    w, v = ca.SX.zeros(3), ca.SX.zeros(3)          # in the parent's frame
    g = P[-3:]
    Rs, ps, T, U, spins = [], [], 0, 0, []
    for i, joint in enumerate(robot.joints):
        Ro, ro = _clean(joint.origin[:3, :3]), _clean(joint.origin[:3, 3])
        Rq = _turn(joint.axis, q[i])
        Rj = ca.mtimes(Ro, Rq)                     # this body's frame in the parent's
        a = ca.SX(ca.DM(list(joint.axis)))
        spins.append(ca.dot(a, ca.mtimes(Ro.T, w)))  # the carrier's ω along the axis
        v = ca.mtimes(Rj.T, v + ca.cross(w, ro))
        w = ca.mtimes(Rj.T, w) + a * dq[i]
        p = p + ca.mtimes(R, ro)
        R = ca.mtimes(R, Rj)
        m, h, J = _standard(P[10 * i:10 * i + 10])
        T = T + 0.5 * m * ca.dot(v, v) + ca.dot(v, ca.cross(w, h)) + \
            0.5 * ca.dot(w, ca.mtimes(J, w))
        U = U - ca.dot(g, m * p + ca.mtimes(R, h))
        Rs.append(R)
        ps.append(p)
    return _Kinematics(Rs, ps, T, U, spins)


def parameter_vector(p, size: int, what: str) -> np.ndarray:
    """``p`` as a robot's parameter vector (``parameter_names`` orders it): ``size``
    numbers, none NaN (a torque limit may be infinite), or a one-line ``ValueError``."""
    try:
        arr = np.asarray(p, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError(f"{what}: expected {size} numbers (the robot's parameter vector)") \
            from None
    if arr.size != size or np.isnan(arr).any():
        raise ValueError(f"{what}: expected {size} numbers, none NaN (the robot's parameter "
                         f"vector, core.spatial.parameter_names); got {arr.size}")
    return arr

class SpatialModel:
    """A spatial chain's model bound to its robot, with numpy wrappers over its CasADi
    Functions (the planar ``Model``'s queries, and the frames')."""

    def __init__(self, kind: str, robot: Robot, functions: dict, p: np.ndarray) -> None:
        self.kind_name, self.robot, self.functions, self.p = kind, robot, functions, p

    @property
    def n_links(self) -> int:
        return self.robot.n_joints

    @property
    def flexible(self) -> bool:
        return self.kind_name != "rigid"

    @property
    def state(self) -> StateLayout:
        return StateLayout(self.n_links, self.flexible)

    def __repr__(self) -> str:
        return f"SpatialModel(kind={self.kind_name!r}, robot={self.robot.name!r}, " \
               f"n_joints={self.n_links})"

    def _call(self, name, *args):
        f = self.functions[name]
        checked = [vector(a, f.numel_in(i), f"{name}: {f.name_in(i)}")
                   for i, a in enumerate(args)]
        return f(*checked, self.p)

    def forward_dynamics(self, x, tau) -> np.ndarray:
        """ẋ for the state x and the motor torques τ [N·m]."""
        return np.asarray(self._call("forward_dynamics", x, tau)).ravel()

    def mass_matrix(self, q) -> np.ndarray:
        """M(q) [kg·m²] of the links (the rigid model: with the rotors' N² J_m)."""
        return np.asarray(self._call("mass_matrix", q))

    def coriolis_vector(self, q, dq) -> np.ndarray:
        return np.asarray(self._call("coriolis_vector", q, dq)).ravel()

    def gravity(self, q) -> np.ndarray:
        """G(q) = ∂U/∂q [N·m]."""
        return np.asarray(self._call("gravity", q)).ravel()

    def inverse_dynamics(self, q, dq, ddq) -> np.ndarray:
        """τ = M(q) q̈ + C(q, q̇) q̇ + G(q) of the links (the rigid part)."""
        return np.asarray(self._call("inverse_dynamics", q, dq, ddq)).ravel()

    def frame_position(self, q, frame: str) -> np.ndarray:
        """The named frame's origin in the base frame [m]."""
        return np.asarray(self.frame_functions(frame)["position"](vector(q, self.n_links, "q"),
                                                         self.p)).ravel()

    def frame_jacobian(self, q, frame: str) -> np.ndarray:
        """∂(frame origin)/∂q, 3 × n."""
        return np.asarray(self.frame_functions(frame)["jacobian"](vector(q, self.n_links, "q"),
                                                         self.p))

    def frame_functions(self, name: str) -> dict:
        """{"position", "jacobian"}: the named frame's CasADi Functions of (q, p), built
        once per frame (in the derivation's cache)."""
        frames = self.functions.setdefault("_frames", {})
        if name not in frames:
            frames[name] = _frame_functions(self.robot, name, self.functions["_q"],
                                            self.functions["_P"], self.functions["_kin"])
        return frames[name]

    def rest_state(self, q, p=None) -> np.ndarray:
        """At rest in q, the springs holding the links against gravity (q_m = q + K⁻¹ G);
        ``p``: of the robot with these parameters (default the model's own)."""
        q = vector(q, self.n_links, "rest_state: q")
        z = np.zeros(self.n_links)
        if not self.flexible:
            return np.concatenate([q, z])
        P = self.p if p is None else parameter_vector(p, self.p.size, "rest_state: p")
        G = np.asarray(self.functions["gravity"](q, P)).ravel()
        f, df = self.functions["spring_torque"], self.functions["spring_stiffness"]
        qm = q + G / np.asarray(df(q, q, P)).ravel()    # exact for Spong's spring;
        if self.kind_name == "nonlinear":               # Newton on the nonlinear one
            for _ in range(50):
                r = np.asarray(f(q, qm, P)).ravel() - G
                step = r / np.asarray(df(q, qm, P)).ravel()
                qm = qm - step
                if np.all(np.abs(step) <= 1e-15 * (1 + np.abs(qm))):
                    break
        return np.concatenate([q, z, qm, z])

    def energy(self, x) -> float:
        T, U = self._call("energy", x)
        return float(T) + float(U)


def _frame_functions(robot, name, q, P, kin) -> dict:
    f = robot.frame(name)
    if f.body < 0:
        pos = ca.SX(ca.DM(f.pose[:3, 3]))
    else:
        pos = kin.p[f.body] + ca.mtimes(kin.R[f.body], _clean(f.pose[:3, 3]))
    return {"position": ca.Function(f"fj_frame_{identifier(name)}", [q, P], [pos]),
            "jacobian": ca.Function(f"fj_frame_{identifier(name)}_jacobian", [q, P],
                                    [ca.jacobian(pos, q)])}


@lru_cache(maxsize=16)
def _derive(kind: str, robot: Robot, coupling: str = "none") -> dict:
    """The model's Functions and terms: derived once per process (by the robot object),
    and once per robot's contents on disk (``derived_cache``, keyed by the robot less its
    ``source``, which the derivation never reads: the same URDF in another folder, a test's
    robot in a fresh temporary folder, reads the same entry; the Panda's derivation time is
    BENCHMARKS-spatial.md's, by ``make bench``)."""
    import dataclasses
    import pickle
    key = pickle.dumps((kind, coupling, dataclasses.replace(robot, source="")), protocol=4)
    return disk_cached("spatial", key, lambda: _derive_now(kind, robot, coupling))


def _derive_now(kind: str, robot: Robot, coupling: str) -> dict:
    n = robot.n_joints
    names = parameter_names(robot)
    P = ca.vertcat(*[ca.SX.sym(s) for s in names])
    q = ca.vertcat(*[ca.SX.sym(f"q{i + 1}") for i in range(n)])
    dq = ca.vertcat(*[ca.SX.sym(f"dq{i + 1}") for i in range(n)])
    tau = ca.vertcat(*[ca.SX.sym(f"tau{i + 1}") for i in range(n)])
    nd = len(DRIVE_FIELDS)
    drive = {s: [P[10 * n + nd * i + k] for i in range(n)] for k, s in enumerate(DRIVE_FIELDS)}
    fx = _Effects.of(robot)
    kin = _chain(robot, q, dq, P)
    opts = {"cse": True}
    fold = fold_powers_of_two
    applied = ca.vertcat(*[ca.fmin(ca.fmax(tau[i], -drive["taumax"][i]), drive["taumax"][i])
                           for i in range(n)]) if fx.torque_limits else tau

    def makkar(rate, prefix):
        return energies.makkar_friction(rate, [drive[f"{prefix}{j}"] for j in range(1, 7)])

    def motor_elements(rate):       # friction on the rotor's own rate N q̇_m (or N q̇)
        if not fx.motor_friction:
            return []
        own = ca.vertcat(*[drive["N"][i] * rate[i] for i in range(n)])
        f = makkar(own, "gm")
        return [(own[i], f[i]) for i in range(n)]

    link = [(dq[i], makkar(dq, "g")[i]) for i in range(n)] if fx.link_friction else []
    if kind == "rigid":
        T = kin.T
        if robot.drives is not None:               # the rotors locked: armature N² J_m
            T = T + energies.rigid_rotor_kinetic_energy(dq, drive["Jm"], drive["N"])
        elements = link + motor_elements(dq)
        Q = (energies.dissipative_forces(dq, elements) if elements else 0) + applied
        eom = derive(q, dq, T, kin.U, Q, directional=True)
        x = ca.vertcat(q, dq)
        xdot = ca.vertcat(dq, eom.ddz)
        M, c = eom.M, eom.c
    else:
        if robot.drives is None:
            raise ValueError(f"the {kind} model of {robot.name!r} needs a drive per movable "
                             "joint: --drives FILE (load_robot(urdf, drives=FILE))")
        qm = ca.vertcat(*[ca.SX.sym(f"qm{i + 1}") for i in range(n)])
        dqm = ca.vertcat(*[ca.SX.sym(f"dqm{i + 1}") for i in range(n)])
        if coupling == "energy":     # each rotor spins on the body that carries it
            T = kin.T + sum(0.5 * drive["Jm"][i] * (kin.carrier_spin[i] +
                                                    drive["N"][i] * dqm[i]) ** 2
                            for i in range(n))
        else:                        # Spong: the rotors' own rotation only (eq. 8)
            T = kin.T + sum(0.5 * drive["Jm"][i] * (drive["N"][i] * dqm[i]) ** 2
                            for i in range(n))
        if kind == "linear":
            spring = energies.linear_spring_potential(q, qm, drive["k"])
        else:                                      # eq. (18): a2 = k
            spring = energies.nonlinear_spring_potential(q, qm, drive["a1"], drive["k"],
                                                         drive["ksw"], drive["asw"])
        U = kin.U + spring
        z, dz = ca.vertcat(q, qm), ca.vertcat(dq, dqm)
        elements = link + motor_elements(dqm)
        if fx.damping:
            elements += [(dqm[i] - dq[i], drive["d"][i] * (dqm[i] - dq[i])) for i in range(n)]
        Q = (energies.dissipative_forces(dz, elements) if elements else 0) + \
            ca.vertcat(ca.SX.zeros(n), applied)
        eom = derive(z, dz, T, U, Q, n_first=n if coupling == "none" else None,
                     directional=True)
        x = ca.vertcat(q, dq, qm, dqm)
        xdot = ca.vertcat(dq, eom.ddz[:n], dqm, eom.ddz[n:])
        # the links' own C(q, q̇) q̇ (their energy alone: with the energy coupling the full
        # one also carries q̇_m), and their block of M as the planar models give it
        M = eom.M[:n, :n]
        c = coriolis_vector(kin.T, q, dq, directional=True)
    G = ca.gradient(kin.U, q)
    ddq = ca.vertcat(*[ca.SX.sym(f"ddq{i + 1}") for i in range(n)])
    Mq = M if kind == "rigid" else eom.M[:n, :n]
    name = f"fj_{identifier(robot.name)}_{kind}"
    fns = {
        "forward_dynamics": ca.Function(f"{name}_forward_dynamics", [x, tau, P], [fold(xdot)],
                                        ["x", "tau", "p"], ["xdot"], opts),
        "mass_matrix": ca.Function(f"{name}_mass_matrix", [q, P], [fold(Mq)], ["q", "p"],
                                   ["M"], opts),
        "coriolis_vector": ca.Function(f"{name}_coriolis_vector", [q, dq, P], [fold(c)],
                                       ["q", "dq", "p"], ["c"], opts),
        "gravity": ca.Function(f"{name}_gravity", [q, P], [fold(G)], ["q", "p"], ["G"], opts),
        "inverse_dynamics": ca.Function(f"{name}_inverse_dynamics", [q, dq, ddq, P],
                                        [fold(ca.mtimes(Mq, ddq) + c + G)],
                                        ["q", "dq", "ddq", "p"], ["tau"], opts),
        "energy": ca.Function(f"{name}_energy", [x, P], [eom.T, eom.U], ["x", "p"],
                              ["T", "U"], opts),
        "_q": q, "_P": P, "_kin": kin,
        # the named terms of the equations of motion, for the printer (spatial_equations)
        "_terms": {"M": Mq, "c": c, "G": G, "dq": dq},
    }
    terms = fns["_terms"]
    forces = {}                          # each as it stands on the left-hand side
    if fx.link_friction:
        forces["f"] = makkar(dq, "g")
    if fx.damping and kind != "rigid":
        forces["D"] = ca.vertcat(*[drive["d"][i] * (dq[i] - dqm[i]) for i in range(n)])
    if fx.motor_friction:
        rate = dq if kind == "rigid" else dqm
        own = ca.vertcat(*[drive["N"][i] * rate[i] for i in range(n)])
        forces["F"] = ca.vertcat(*[drive["N"][i] * makkar(own, "gm")[i] for i in range(n)])
    terms["forces"] = forces
    terms["saturated"] = fx.torque_limits
    if kind != "rigid":
        fns["full_mass_matrix"] = ca.Function(f"{name}_full_mass_matrix", [q, P],
                                              [fold(eom.M)], ["q", "p"], ["M_full"], opts)
        tau_k = ca.gradient(spring, qm)                # k(q, q_m)(q_m − q)
        terms["tau_k"] = tau_k
        terms["Jm"] = ca.vertcat(*[eom.M[n + i, n + i] for i in range(n)])
        terms["qm"] = qm
        fns["spring_torque"] = ca.Function(f"{name}_spring_torque", [q, qm, P], [tau_k],
                                           ["q", "qm", "p"], ["tau_k"], opts)
        fns["spring_stiffness"] = ca.Function(
            f"{name}_spring_stiffness", [q, qm, P],
            [ca.vertcat(*[ca.jacobian(tau_k[i], qm[i]) for i in range(n)])],
            ["q", "qm", "p"], ["dtau_k"], opts)
    return fns


def build_spatial_model(kind: str, robot: Robot, rotor_coupling: str = "none"
                        ) -> SpatialModel:
    """The ``rigid``, ``linear`` (Spong) or ``nonlinear`` (the paper's joint, eq. 18) model
    of a ``Robot`` (module docstring). ``rotor_coupling``: ``"none"`` (Spong's reduced
    model, the rotors' own rotation only) or ``"energy"`` (rotor i spins about joint i's
    axis on the body that carries it: T_m = ½ J_m (ω_carrier · a + N q̇_m)², a rotor of
    inertia J_m about its axis and none across it; the mass matrix then couples links and
    rotors, solved by one LDLᵀ of the whole)."""
    if not isinstance(robot, Robot):
        raise ValueError(f"robot must be a Robot (load_robot(urdf)); got {type(robot).__name__}")
    if kind not in ("rigid", "linear", "nonlinear"):
        raise ValueError(f"unknown model {kind!r}; allowed: rigid, linear, nonlinear")
    coupling = getattr(rotor_coupling, "value", rotor_coupling) or "none"
    if coupling not in ("none", "energy"):
        raise ValueError(f"rotor_coupling {coupling!r} of a spatial robot: allowed none "
                         "(Spong: the rotors' own rotation), energy (each rotor spins on the "
                         "body that carries it)")
    if kind == "rigid" and coupling != "none":
        raise ValueError("rotor_coupling applies to the flexible models; the rigid model "
                         "carries the rotors as N² J_m")
    model = SpatialModel(kind, robot, _derive(kind, robot, coupling), pack_parameters(robot))
    model.rotor_coupling = coupling
    return model
