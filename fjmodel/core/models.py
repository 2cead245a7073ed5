"""The named models, built from their energies (paper Section II).

* ``rigid``, eq. (4):          M(q) q̈ + C(q, q̇) q̇ = τ, x = [q, q̇];
* ``linear`` (Spong), eqs. (10)–(11):
      M(q) q̈ + C(q, q̇) q̇ − k (q_m − q) = 0,   J_m q̈_m + k (q_m − q) = τ;
* ``nonlinear``, eqs. (16)–(18):
      M(q) q̈ + S q̈_m + C(q, q̇) q̇ + f(q̇) − k(q, q_m)(q_m − q) = 0,
      Sᵀ q̈ + J_m q̈_m + k(q, q_m)(q_m − q) = τ,
  with cubic stiffness and soft-windup (eq. 18), Makkar friction (eq. 14) and the rotor
  coupling S chosen by ``RotorCoupling``: by default the one rule of every entry point,
  ``ModelKind.default_coupling_for`` (``as_printed``, eq. 16 exactly, on the paper's arm;
  ``energy``, the physical one, on any other).

Flexible models have state x = [q, q̇, q_m, q̇_m] (``params.StateLayout``). Every
function takes the packed parameter vector ``p`` as its last input, so one compiled
Function serves every parameter set; the symbolic derivation is cached per
(kind, n_links, coupling).
"""

from __future__ import annotations

import dataclasses
import math
import sys
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from . import energies
from .energies import PAPER_ROTOR_COUPLING, RotorCoupling
from .folding import fold_powers_of_two
from .derived_cache import disk_cached
from .kinematics import forward_kinematics
from .lagrange import EquationsOfMotion, derive
from .mapping import mapped
from .choices import Choice, vector
from .params import (ArmParameters, FrictionScope, ParameterLayout, StateLayout,
                     paper_parameters)

__all__ = ["ModelKind", "RotorCoupling", "Model", "SymbolicModel", "build_model",
           "symbolic_model", "Features", "saturated_torque"]


class ModelKind(Choice):
    RIGID = "rigid"
    LINEAR = "linear"
    NONLINEAR = "nonlinear"
    label = classmethod(lambda cls: "model")


    @property
    def flexible(self) -> bool:
        return self is not ModelKind.RIGID

    @property
    def default_coupling(self) -> RotorCoupling:
        """``default_coupling_for(paper_arm=False)``: an arm other than the paper's."""
        return self.default_coupling_for(False)

    def default_coupling_for(self, paper_arm: bool) -> RotorCoupling:
        """The one rule every entry point (``build_model``, the CLI, the export) follows:
        Spong's NONE for the rigid and linear models; for the nonlinear model on the
        paper's arm the paper's coupling (``energies.PAPER_ROTOR_COUPLING``: eq. (16) as
        printed, what its numbers use), on any other arm ENERGY (physical: its kinetic
        energy is positive definite on every arm; the printed one is not)."""
        if self is not ModelKind.NONLINEAR:
            return RotorCoupling.NONE
        return PAPER_ROTOR_COUPLING if paper_arm else RotorCoupling.ENERGY


@dataclass(frozen=True, eq=False)
class SymbolicModel:
    """The derivation of one model: named symbols, equations and CasADi Functions."""

    kind: ModelKind
    n_links: int
    coupling: RotorCoupling
    rotor_inertia: bool                  #: rigid only: H = M + J_m (eq. 37)
    features: "Features"                 #: the effects beyond the paper in the graph
    q: ca.SX
    dq: ca.SX
    qm: ca.SX | None
    dqm: ca.SX | None
    tau: ca.SX
    p: ca.SX
    x: ca.SX
    eom: EquationsOfMotion
    stiffness_torque: ca.SX              #: k(q, q_m)(q_m − q), eqs. (12)/(18); 0 if rigid
    friction: ca.SX                      #: f(q̇), eq. (14); 0 where the model has none
    functions: dict
    #: the terms beyond M z̈ + C ż and the springs, named (gravity, frictions, damping)
    forces: tuple = ()

    @property
    def state(self) -> StateLayout:
        return StateLayout(self.n_links, self.kind.flexible)

    @property
    def name(self) -> str:
        return f"fj_{self.kind.value}"


def _symbols(prefix: str, n: int) -> ca.SX:
    return ca.vertcat(*[ca.SX.sym(f"{prefix}{i + 1}") for i in range(n)])


def _link_energy(q, dq, par) -> ca.SX:
    return energies.link_kinetic_energy(q, dq, par["l"], par["m"], par["lc"], par["I"])


#: the most links a model is derived for: the symbolic graph grows as n³ (10 links: 1.2 s
#: and 3758 instructions for the nonlinear forward dynamics), past this it is refused
MAX_LINKS = 12


def check_links(n_links) -> int:
    if isinstance(n_links, bool) or not isinstance(n_links, (int, np.integer)) or \
            not 1 <= n_links <= MAX_LINKS:
        raise ValueError(f"n_links = {n_links!r} is out of range; allowed range [1, "
                         f"{MAX_LINKS}] (an integer; the derivation grows as n^3)")
    return int(n_links)


@dataclass(frozen=True)
class Features:
    """The effects beyond the paper that a derivation includes. Off, an effect's terms are
    not in the graph at all (the paper's model, bit for bit, and none of their operations
    in its C); on, its parameters in ``p`` take effect (``params`` states the conventions)."""

    gravity: bool = False
    gears: bool = False
    joint_damping: bool = False
    motor_friction: bool = False
    torque_limits: bool = False
    #: link friction (eq. 14) in the rigid and linear models; the nonlinear model always
    #: carries it (eq. 16)
    link_friction: bool = False

    @classmethod
    def of(cls, params: ArmParameters) -> "Features":
        """The effects whose parameters in ``params`` differ from their neutral values
        (link friction: where its ``friction_scope`` takes it beyond the nonlinear model)."""
        return cls(gravity=params.gravity != 0,
                   gears=any(r.gear_ratio != 1 for r in params.rotors),
                   joint_damping=any(j.damping != 0 for j in params.joints),
                   motor_friction=any(f.gammas != (0,) * 6 for f in params.motor_friction),
                   torque_limits=any(math.isfinite(r.torque_limit) for r in params.rotors),
                   link_friction=params.has_link_friction and
                   params.friction_scope is FrictionScope.ALL)

    def needed_by(self, kind: "ModelKind") -> "Features":
        """These features less those ``kind`` carries whatever they are (the nonlinear
        model's link friction)."""
        if kind is ModelKind.NONLINEAR and self.link_friction:
            return dataclasses.replace(self, link_friction=False)
        return self

    def covers(self, other: "Features") -> bool:
        return all(getattr(self, f) or not getattr(other, f) for f in self.__dataclass_fields__)

    def names(self) -> list[str]:
        return [f for f in self.__dataclass_fields__ if getattr(self, f)]


def saturated_torque(tau, limits) -> ca.SX:
    """τ limited to ±τ_max per joint (``Rotor.torque_limit``): what the drive delivers
    (the plant) and what the laws command."""
    return ca.vertcat(*[ca.fmin(ca.fmax(tau[i], -limits[i]), limits[i])
                        for i in range(tau.shape[0])])


def _saturated(tau, par, features: Features):
    return saturated_torque(tau, par["taumax"]) if features.torque_limits else tau


def _gravity(q, par, features: Features):
    if not features.gravity:
        return 0
    return energies.gravity_potential(q, par["l"], par["m"], par["lc"], par["gravity"])


def _damping_elements(dq, dqm, par, features: Features) -> list:
    """Joint damping d (q̇_m − q̇): (velocity, force) pairs (none in the rigid model, whose
    joints have no torsion rate)."""
    if not features.joint_damping or dqm is None:
        return []
    return [(dqm[i] - dq[i], par["d"][i] * (dqm[i] - dq[i])) for i in range(dq.shape[0])]


def _motor_friction_elements(dq, dqm, par, features: Features) -> list:
    """Motor friction on the rotor's own rate N q̇_m: (velocity, force) pairs. The rigid
    model (``dqm`` None) has its rotors locked to the links, q̇_m = q̇."""
    if not features.motor_friction:
        return []
    dqm = dq if dqm is None else dqm
    n = dq.shape[0]
    rate = [(par["N"][i] * dqm[i] if features.gears else dqm[i]) for i in range(n)]
    f = energies.makkar_friction(ca.vertcat(*rate), [par[f"gm{j}"] for j in range(1, 7)])
    return [(rate[i], f[i]) for i in range(n)]


@dataclass(frozen=True)
class GeneralizedForce:
    """One named term of the equations of motion beyond M z̈ + C ż (+ the springs), as it
    stands on their left-hand side: ``value`` over every coordinate z."""

    key: str          #: the entry's name in the printed equations (G, f, D, F)
    name: str         #: what it is, in a few words
    title: str
    value: ca.SX


def _generalized_forces(dq, dqm, G, friction, damping, motor, n_coords) -> tuple:
    """The left-hand-side terms the model has (gravity G(q), link friction f(q̇), the
    joint damping and motor friction elements), each over z (zero rows for the rotors
    where they do not act)."""
    z_rate = dq if dqm is None else ca.vertcat(dq, dqm)
    pad = ca.SX.zeros(n_coords - dq.shape[0])
    out = []
    if not G.is_zero():
        out.append(GeneralizedForce("G", "gravity", "Gravity G(q) = dU_g/dq (g along -y)",
                                    ca.vertcat(G, pad)))
    if not friction.is_zero():
        out.append(GeneralizedForce("f", "link friction", "Link friction f(dq) (eq. 14)",
                                    ca.vertcat(friction, pad)))
    if damping:
        out.append(GeneralizedForce("D", "joint damping",
                                    "Joint damping d (dqm - dq) on the torsion rate",
                                    -energies.dissipative_forces(z_rate, damping)))
    if motor:
        rate = "N dq" if dqm is None else "N dqm"
        out.append(GeneralizedForce("F", "motor friction",
                                    f"Motor friction (eq. 14 on the rotor rate {rate})",
                                    -energies.dissipative_forces(z_rate, motor)))
    return tuple(out)


def symbolic_model(kind: ModelKind, n_links: int, coupling: RotorCoupling,
                   rotor_inertia: bool = False, features: Features = Features()
                   ) -> SymbolicModel:
    """Derive one model from its energies (cached; parameters are symbolic). The
    features are those the kind does not carry anyway (``Features.needed_by``)."""
    return _derive(kind, n_links, coupling, rotor_inertia, features.needed_by(kind))


symbolic_model.cache_clear = lambda: _derive.cache_clear()      # the derivations' cache


@lru_cache(maxsize=None)
def _derive(kind: ModelKind, n_links: int, coupling: RotorCoupling, rotor_inertia: bool,
            features: Features) -> SymbolicModel:
    """Derived once per process, and once per arguments on disk (``derived_cache``)."""
    key = repr((kind.value, n_links, coupling.value, rotor_inertia, features)).encode()
    return disk_cached("planar", key, lambda: _derive_now(kind, n_links, coupling,
                                                          rotor_inertia, features))


def _derive_now(kind: ModelKind, n_links: int, coupling: RotorCoupling, rotor_inertia: bool,
                features: Features) -> SymbolicModel:
    n = check_links(n_links)
    layout = ParameterLayout(n)
    p = ca.vertcat(*[ca.SX.sym(name) for name in layout.names])
    par = layout.split(p)
    q, dq, tau = _symbols("q", n), _symbols("dq", n), _symbols("tau", n)
    gears = par["N"] if features.gears else None
    applied = _saturated(tau, par, features)
    zero = ca.SX.zeros(n)
    carries_friction = kind is ModelKind.NONLINEAR or features.link_friction
    friction = (energies.makkar_friction(dq, [par[f"g{j}"] for j in range(1, 7)])
                if carries_friction else zero)
    if kind is ModelKind.RIGID:
        T = _link_energy(q, dq, par)
        if rotor_inertia:
            T = T + energies.rigid_rotor_kinetic_energy(dq, par["Jm"], gears)
        Q_nc = -friction                            # every non-conservative force but τ
        damping, motor = [], _motor_friction_elements(dq, None, par, features)
        if motor:
            Q_nc = Q_nc + energies.dissipative_forces(dq, motor)
        Q = Q_nc + applied if carries_friction or motor else applied
        eom = derive(q, dq, T, ca.SX(_gravity(q, par, features)), Q)
        qm = dqm = None
        x = ca.vertcat(q, dq)
        xdot = ca.vertcat(dq, eom.ddz)
        stiffness = zero
    else:
        qm, dqm = _symbols("qm", n), _symbols("dqm", n)
        T = _link_energy(q, dq, par) + energies.rotor_kinetic_energy(dq, dqm, par["Jm"],
                                                                      coupling, gears)
        if kind is ModelKind.LINEAR:
            U = energies.linear_spring_potential(q, qm, par["k"])
        else:
            U = energies.nonlinear_spring_potential(q, qm, par["a1"], par["a2"], par["ksw"],
                                                    par["asw"])
        U = U + _gravity(q, par, features)
        dz = ca.vertcat(dq, dqm)
        Q_nc = ca.vertcat(-friction, zero)          # every non-conservative force but τ
        damping = _damping_elements(dq, dqm, par, features)
        motor = _motor_friction_elements(dq, dqm, par, features)
        if damping or motor:
            Q_nc = Q_nc + energies.dissipative_forces(dz, damping + motor)
        Q = Q_nc + ca.vertcat(zero, applied)
        eom = derive(ca.vertcat(q, qm), dz, T, U, Q, n_first=n)
        stiffness = ca.gradient(U - _gravity(q, par, features), qm)   # k(q, q_m)(q_m − q)
        x = ca.vertcat(q, dq, qm, dqm)
        xdot = ca.vertcat(dq, eom.ddz[:n], dqm, eom.ddz[n:])
    G = ca.gradient(ca.SX(_gravity(q, par, features)), q)       # G(q) = ∂U_g/∂q
    forces = _generalized_forces(dq, dqm, G, friction, damping, motor,
                                 2 * n if kind.flexible else n)
    name = f"fj_{kind.value}"
    opts = {"cse": True}
    fold = fold_powers_of_two      # exact: the same bits, fewer operations
    Mq = eom.M[:n, :n]
    fns = {
        "forward_dynamics": ca.Function(f"{name}_forward_dynamics", [x, tau, p], [fold(xdot)],
                                        ["x", "tau", "p"], ["xdot"], opts),
        "mass_matrix": ca.Function(f"{name}_mass_matrix", [q, p], [fold(Mq)], ["q", "p"], ["M"], opts),
        "coriolis": ca.Function(f"{name}_coriolis", [q, dq, p], [fold(eom.C[:n, :n])],
                                ["q", "dq", "p"], ["C"], opts),
        "coriolis_vector": ca.Function(f"{name}_coriolis_vector", [q, dq, p], [fold(eom.c[:n])],
                                       ["q", "dq", "p"], ["c"], opts),
        "energy": ca.Function(f"{name}_energy", [x, p], [fold(eom.T), fold(eom.U)], ["x", "p"], ["T", "U"],
                              opts),
    }
    if kind.flexible:
        fns["full_mass_matrix"] = ca.Function(f"{name}_full_mass_matrix", [q, p], [fold(eom.M)],
                                              ["q", "p"], ["M_full"], opts)
        fns["coupling"] = ca.Function(f"{name}_coupling", [q, p], [fold(eom.M[:n, n:])], ["q", "p"],
                                      ["S"], opts)
        fns["stiffness_torque"] = ca.Function(f"{name}_stiffness_torque", [q, qm, p],
                                              [fold(stiffness)], ["q", "qm", "p"], ["tau_k"], opts)
        # at rest: the links' balance ∂U/∂q (springs against gravity) and its q_m-Jacobian
        balance = ca.gradient(eom.U, q)
        fns["link_balance"] = ca.Function(f"{name}_link_balance", [q, qm, p],
                                          [balance, ca.jacobian(balance, qm)],
                                          ["q", "qm", "p"], ["r", "dr_dqm"], opts)
    fns["friction"] = ca.Function(f"{name}_friction", [dq, p], [fold(friction)], ["dq", "p"],
                                  ["f"], opts)
    # every non-conservative force but the torque, and its power ż·Q (≤ 0)
    fns["dissipation"] = ca.Function(f"{name}_dissipation", [x, p],
                                     [Q_nc, ca.dot(eom.dz, Q_nc)], ["x", "p"],
                                     ["Q", "power"], opts)
    fns["gravity"] = ca.Function(f"{name}_gravity", [q, p], [fold(G)], ["q", "p"], ["G"], opts)
    return SymbolicModel(kind=kind, n_links=n, coupling=coupling, rotor_inertia=rotor_inertia,
                         features=features,
                         q=q, dq=dq, qm=qm, dqm=dqm, tau=tau, p=p, x=x, eom=eom,
                         stiffness_torque=stiffness, friction=friction, functions=fns,
                         forces=forces)


@lru_cache(maxsize=None)
def _planar_frame(n: int, index: int) -> tuple:
    """(position, jacobian) Functions of frame ``index`` of an n-link planar chain: the
    origin of link index+1 (its joint), or the tip for index n."""
    layout = ParameterLayout(n)
    p = ca.vertcat(*[ca.SX.sym(name) for name in layout.names])
    q = ca.vertcat(*[ca.SX.sym(f"q{i + 1}") for i in range(n)])
    lengths = layout.split(p)["l"]
    pos = ca.vertcat(forward_kinematics(q[:index], lengths[:index]) if index else
                     ca.SX.zeros(2), 0)
    return (ca.Function("fj_frame_position", [q, p], [pos]),
            ca.Function("fj_frame_jacobian", [q, p], [ca.jacobian(pos, q)]))


def _vec(value) -> np.ndarray:
    return np.asarray(value, dtype=float).ravel()


def _check_definite(model: "Model", samples: int = 256) -> None:
    """Refuse parameters whose kinetic energy is indefinite somewhere in the joint range:
    the full mass matrix [[M, S], [Sᵀ, N²J_m]] at a grid (two links) or seeded random set
    (more) of q_2 … q_n in [−π, π] (M does not depend on q_1). The ``none`` and ``energy``
    couplings write T as a sum of (positive) masses and inertias times squares of true
    velocities: definite by construction (a test samples them), so only the printed
    couplings are sampled."""
    n = model.n_links
    if n == 1 or model.rotor_coupling in (RotorCoupling.NONE, RotorCoupling.ENERGY):
        return      # a sum of squares of true velocities: positive definite by construction
    rng = np.random.default_rng(0)
    if n == 2:
        q2 = np.linspace(-np.pi, np.pi, 73)[None, :]
    else:
        q2 = rng.uniform(-np.pi, np.pi, (n - 1, samples))
        q2[:, 0], q2[:, 1] = 0.0, np.pi
    Q = np.vstack([np.zeros((1, q2.shape[1])), q2])
    f = mapped(model.functions["full_mass_matrix"], Q.shape[1])
    Ms = np.asarray(f(Q, np.tile(model.p[:, None], (1, Q.shape[1]))))
    Ms = Ms.reshape(2 * n, Q.shape[1], 2 * n).transpose(1, 0, 2)
    eig = np.linalg.eigvalsh(Ms)
    worst = int(np.argmin(eig[:, 0]))
    if eig[worst, 0] <= 1e-12 * max(1.0, float(np.abs(eig).max())):
        jm = ", ".join(f"Jm_{i + 1} = {r.inertia:g}" + (f" (N = {r.gear_ratio:g})"
                                                       if r.gear_ratio != 1 else "")
                       for i, r in enumerate(model.params.rotors) if i > 0)
        links = ", ".join(f"m_{i + 1} = {lk.mass:g} kg, l_{i + 1} = {lk.length:g} m"
                          for i, lk in enumerate(model.params.links))
        raise ValueError(
            f"the kinetic energy is indefinite with rotor_coupling "
            f"'{model.rotor_coupling.value}' (mass-matrix eigenvalue {eig[worst, 0]:.3g} at "
            f"q = {np.round(Q[:, worst], 3).tolist()}): the outer rotors ({jm}) are too heavy "
            f"for the links ({links}); use rotor_coupling 'energy', which is always definite")


class Model:
    """A model bound to one parameter set, with numpy wrappers over its CasADi Functions.

    A flexible model whose kinetic energy is indefinite somewhere in the joint range is
    refused (``check_definite=False`` only to compare formulas, as ``fjm compare`` does).

    Parameters
    ----------
    symbolic : SymbolicModel
        The derivation (``build_model`` makes it from the energies).
    params : ArmParameters
        The arm's numbers, as many links as the derivation.
    check_definite : bool, optional
        Refuse an indefinite kinetic energy now (default True).

    Raises
    ------
    ValueError
        Parameters of another size, effects the derivation lacks, an indefinite energy.

    Examples
    --------
    >>> m = build_model("linear")
    >>> m.n_links, m.state.size
    (2, 8)
    """

    def __init__(self, symbolic: SymbolicModel, params: ArmParameters, *,
                 check_definite: bool = True) -> None:
        if not isinstance(params, ArmParameters):
            raise ValueError(f"params must be ArmParameters; got {type(params).__name__}")
        if params.n_links != symbolic.n_links:
            raise ValueError(f"parameters have {params.n_links} links; the model has "
                             f"{symbolic.n_links}")
        needed = Features.of(params).needed_by(symbolic.kind)
        if not symbolic.features.covers(needed):
            missing = [f for f in needed.names() if f not in symbolic.features.names()]
            raise ValueError(f"the {symbolic.kind.value} model was derived without "
                             f"{', '.join(missing)}, which these parameters use: build it "
                             "for them (build_model(kind, params))")
        self.symbolic = symbolic
        self.params = params
        self.p = params.pack()
        self._definite = not symbolic.kind.flexible
        if symbolic.kind.flexible and check_definite:   # off only to compare formulas
            self.check_definite()

    def check_definite(self) -> None:
        """Refuse (``ValueError`` naming the parameters) a kinetic energy that is
        indefinite somewhere in the joint range; ``simulate`` calls it on a model built
        with ``check_definite=False``."""
        if not self._definite:
            _check_definite(self)
            self._definite = True

    kind = property(lambda self: self.symbolic.kind)
    n_links = property(lambda self: self.symbolic.n_links)
    rotor_coupling = property(lambda self: self.symbolic.coupling)
    state = property(lambda self: self.symbolic.state)
    functions = property(lambda self: self.symbolic.functions)

    def __repr__(self) -> str:
        return (f"Model(kind={self.kind.value!r}, n_links={self.n_links}, "
                f"rotor_coupling={self.rotor_coupling.value!r})")

    def _call(self, name: str, *args):
        """The Function ``name`` at checked arguments: each one of its input's size, finite
        (a scalar is never broadcast into a state); the parameters last."""
        if name not in self.functions:
            raise ValueError(f"the {self.kind.value} model has no {name}")
        f = self.functions[name]
        checked = [vector(a, f.numel_in(i), f"{name}: {f.name_in(i)}")
                   for i, a in enumerate(args)]
        out = f(*checked, self.p)
        for value in (out if isinstance(out, tuple) else (out,)):
            if not np.all(np.isfinite(np.asarray(value, dtype=float))):
                big = max(float(np.abs(a).max()) for a in checked) if checked else 0.0
                raise ValueError(f"{name}: the result is not finite at these inputs (the "
                                 f"largest is {big:.3g}): beyond what the model can "
                                 "evaluate in double precision")
        return out

    def forward_dynamics(self, x, tau) -> np.ndarray:
        """ẋ for state x and motor torque τ [N·m].

        Parameters
        ----------
        x : array_like
            The state ``model.state`` orders ([q, q̇, q_m, q̇_m]; [q, q̇] if rigid).
        tau : array_like
            The motor torques [N·m], one per link.

        Returns
        -------
        numpy.ndarray
            ẋ, the state's size.
        """
        return _vec(self._call("forward_dynamics", x, tau))

    def mass_matrix(self, q) -> np.ndarray:
        """Link inertia matrix M(q) [kg·m²], eq. (5).

        Parameters
        ----------
        q : array_like
            Link angles [rad].

        Returns
        -------
        numpy.ndarray
            n × n, symmetric positive definite.
        """
        return np.asarray(self._call("mass_matrix", q))

    def full_mass_matrix(self, q) -> np.ndarray:
        """[[M(q), S], [Sᵀ, J_m]] of the flexible models (eqs. 16–17).

        Parameters
        ----------
        q : array_like
            Link angles [rad].

        Returns
        -------
        numpy.ndarray
            2n × 2n.
        """
        return np.asarray(self._call("full_mass_matrix", q))

    def coupling_matrix(self, q) -> np.ndarray:
        """S, the link–rotor inertial coupling of eq. (16).

        Parameters
        ----------
        q : array_like
            Link angles [rad].

        Returns
        -------
        numpy.ndarray
            n × n (zero under Spong's assumption).
        """
        return np.asarray(self._call("coupling", q))

    def coriolis(self, q, dq) -> np.ndarray:
        """C(q, q̇) in Christoffel form, eq. (6).

        Parameters
        ----------
        q, dq : array_like
            Link angles [rad] and rates [rad/s].

        Returns
        -------
        numpy.ndarray
            n × n, with Ṁ − 2C skew-symmetric.
        """
        return np.asarray(self._call("coriolis", q, dq))

    def coriolis_vector(self, q, dq) -> np.ndarray:
        """C(q, q̇) q̇ [N·m].

        Parameters
        ----------
        q, dq : array_like
            Link angles [rad] and rates [rad/s].

        Returns
        -------
        numpy.ndarray
            One torque per link.
        """
        return _vec(self._call("coriolis_vector", q, dq))

    @property
    def frame_names(self) -> tuple[str, ...]:
        """The frames ``frame_position`` knows: ``link1`` … ``linkN`` (each link's frame,
        at its joint) and ``tip`` (the end effector)."""
        return tuple(f"link{i + 1}" for i in range(self.n_links)) + ("tip",)

    def frame_position(self, q, frame: str) -> np.ndarray:
        """The named frame's origin in the base frame [m], (x, y, 0) in the arm's plane.

        Parameters
        ----------
        q : array_like
            Link angles [rad].
        frame : str
            One of ``frame_names``.

        Returns
        -------
        numpy.ndarray
            (x, y, 0) [m].
        """
        return np.asarray(_planar_frame(self.n_links, self._frame_index(frame))[0](
            vector(q, self.n_links, "frame_position: q"), self.p)).ravel()

    def frame_jacobian(self, q, frame: str) -> np.ndarray:
        """∂(frame origin)/∂q, 3 × n.

        Parameters
        ----------
        q : array_like
            Link angles [rad].
        frame : str
            One of ``frame_names``.

        Returns
        -------
        numpy.ndarray
            3 × n [m/rad].
        """
        return np.asarray(_planar_frame(self.n_links, self._frame_index(frame))[1](
            vector(q, self.n_links, "frame_jacobian: q"), self.p))

    def _frame_index(self, frame: str) -> int:
        if frame not in self.frame_names:
            raise ValueError(f"frame {frame!r}: allowed {', '.join(self.frame_names)}")
        return self.frame_names.index(frame)

    def inverse_dynamics(self, q, dq, ddq) -> np.ndarray:
        """τ_links = M(q) q̈ + C(q, q̇) q̇ + G(q) [N·m]: the torque on the links that gives
        the accelerations q̈ (for a flexible model, what its springs must deliver).

        Parameters
        ----------
        q, dq, ddq : array_like
            Link angles [rad], rates [rad/s] and accelerations [rad/s²].

        Returns
        -------
        numpy.ndarray
            One torque per link [N·m].
        """
        q = vector(q, self.n_links, "inverse_dynamics: q")
        ddq = vector(ddq, self.n_links, "inverse_dynamics: ddq")
        return self.mass_matrix(q) @ ddq + self.coriolis_vector(q, dq) + self.gravity(q)

    def gravity(self, q) -> np.ndarray:
        """G(q) = ∂U_g/∂q [N·m], the links' weight at configuration q (zero without
        gravity).

        Parameters
        ----------
        q : array_like
            Link angles [rad].

        Returns
        -------
        numpy.ndarray
            One torque per link [N·m].
        """
        return _vec(self._call("gravity", q))

    def stiffness_torque(self, q, qm) -> np.ndarray:
        """k(q, q_m)(q_m − q) [N·m], eq. (12)/(18) (linear: k (q_m − q)).

        Parameters
        ----------
        q, qm : array_like
            Link and motor angles [rad].

        Returns
        -------
        numpy.ndarray
            The spring torque per joint [N·m].
        """
        return _vec(self._call("stiffness_torque", q, qm))

    def friction(self, dq) -> np.ndarray:
        """f(q̇) [N·m], eq. (14) (zero where the model has no link friction: the paper's
        linear and rigid models).

        Parameters
        ----------
        dq : array_like
            Link rates [rad/s].

        Returns
        -------
        numpy.ndarray
            The friction torque per joint [N·m].
        """
        return _vec(self._call("friction", dq))

    def rest_state(self, q) -> np.ndarray:
        """The state at rest in link configuration ``q`` with the joints' springs holding
        the links against gravity: q̇ = q̇_m = 0 and q_m solving ∂U/∂q (q, q_m) = 0
        (Newton; q_m = q without gravity). A rigid model: x = [q, 0].

        Parameters
        ----------
        q : array_like
            Link angles [rad].

        Returns
        -------
        numpy.ndarray
            The state (``model.state``'s order).

        Raises
        ------
        ValueError
            No torsion holds the links there (joints too soft for the arm's weight).

        Examples
        --------
        >>> m = build_model("linear")
        >>> m.rest_state([0.1, 0.2]).tolist()
        [0.1, 0.2, 0.0, 0.0, 0.1, 0.2, 0.0, 0.0]
        """
        q = vector(q, self.n_links, "rest_state: q")
        zeros = np.zeros(self.n_links)
        if not self.kind.flexible:
            return self.state.compose(q, zeros)
        if not self.symbolic.features.gravity:   # the springs hold nothing: zero torsion
            return self.state.compose(q, zeros, q.copy(), zeros)
        f = self.functions["link_balance"]
        qm = q.copy()
        for _ in range(50):
            r, dr = (np.asarray(v, dtype=float) for v in f(q, qm, self.p))
            step = np.linalg.solve(dr, r.ravel())
            qm = qm - step
            if np.all(np.abs(step) <= 1e-14 * (1 + np.abs(qm))):
                return self.state.compose(q, zeros, qm, zeros)
        raise ValueError(f"rest_state: no spring torsion holds the links at q = "
                         f"{np.round(q, 4).tolist()} against gravity (Newton did not converge;"
                         " the joints are too soft for the arm's weight)")

    def energy(self, x) -> float:
        """Total mechanical energy T + U [J].

        Parameters
        ----------
        x : array_like
            The state.

        Returns
        -------
        float
            T + U [J] (conserved when nothing dissipates).
        """
        T, U = self._call("energy", x)
        return float(T) + float(U)

    def kinetic_and_potential(self, x) -> tuple[float, float]:
        """The kinetic and potential energies apart.

        Parameters
        ----------
        x : array_like
            The state.

        Returns
        -------
        tuple of float
            (T, U) [J].
        """
        T, U = self._call("energy", x)
        return float(T), float(U)


def build_model(kind: ModelKind | str, params: ArmParameters | None = None, *,
                n_links: int | None = None, rotor_coupling: RotorCoupling | str | None = None,
                rotor_inertia: bool | None = None, features: Features | None = None) -> Model:
    """Build a model from its energies.

    Parameters
    ----------
    kind : ModelKind or str
        ``"rigid"`` (eq. 4), ``"linear"`` (Spong, eqs. 10–11) or ``"nonlinear"``
        (eqs. 16–18).
    params : ArmParameters or Robot, optional
        Defaults to ``paper_parameters(n_links)``. A ``Robot`` (``load_robot(urdf)``, a
        spatial chain) gives its ``core.spatial.SpatialModel``.
    n_links : int, optional
        Defaults to 2, or to the number of links of ``params``.
    rotor_coupling : RotorCoupling or str, optional
        ``"none"``, ``"as_printed"``, ``"energy"`` or ``"eq15_as_printed"`` (see
        ``RotorCoupling``); default ``ModelKind.default_coupling_for``: for the nonlinear
        model the paper's ``as_printed`` on the paper's arm (its numbers), ``energy`` on
        any other (physical), ``none`` for the others.
    rotor_inertia : bool, optional
        Rigid model only: add the locked rotors as reflected inertia N² J_m on each joint
        (H = M + N² J_m, eq. 37; Pinocchio's ``armature``). Default: on when the arm has
        gears (a geared drive's rotor is most of the inertia a joint feels: a 100:1 drive
        with J_m = 1.2e-5 kg·m² adds 0.12 kg·m²), off otherwise (the paper's eq. 5).
    features : Features, optional
        The effects beyond the paper to derive (gravity, gears, joint damping, motor
        friction, torque limits); default: those ``params`` uses.

    Returns
    -------
    Model
        Numpy wrappers over the model's named CasADi Functions (``model.functions``).

    Examples
    --------
    >>> m = build_model("nonlinear")
    >>> m.state.names[:4], m.coupling_matrix([0.0, 0.0]).tolist()
    (['q1', 'q2', 'dq1', 'dq2'], [[0.0, 1.0], [0.0, 0.0]])
    >>> float(m.forward_dynamics([0.0] * 8, [1.0, 0.0])[6])     # q̈_m1 = τ1 / J_m1 at rest
    1.0
    """
    kind = ModelKind.parse(kind)
    chain = sys.modules.get(f"{__package__}.chain")   # no Robot exists before it is imported
    if chain is not None and isinstance(params, chain.Robot):   # a spatial chain (core.spatial)
        if rotor_inertia is False:
            raise ValueError("a spatial robot's rigid model carries the rotors' N² J_m "
                             "whenever it has drives")
        from .spatial import build_spatial_model
        return build_spatial_model(kind.value, params, rotor_coupling or "none")
    if params is None:
        params = paper_parameters(2 if n_links is None else n_links)
    elif n_links is not None and n_links != params.n_links:
        raise ValueError(f"n_links = {n_links} but params has {params.n_links} links")
    coupling = kind.default_coupling_for(params == paper_parameters()) if rotor_coupling is None \
        else RotorCoupling.parse(rotor_coupling)
    if kind is ModelKind.RIGID and coupling is not RotorCoupling.NONE:
        raise ValueError(f"rotor_coupling = {coupling.value!r} needs a flexible model; the "
                         "rigid model allows only 'none'")
    if rotor_inertia and kind is not ModelKind.RIGID:
        raise ValueError("rotor_inertia applies to the rigid model only; flexible models "
                         "always carry their rotors")
    features = Features.of(params) if features is None else features
    if rotor_inertia is None:
        rotor_inertia = kind is ModelKind.RIGID and features.gears
    return Model(symbolic_model(kind, params.n_links, coupling, bool(rotor_inertia), features),
                 params)
