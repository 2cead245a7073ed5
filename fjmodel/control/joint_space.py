"""The composite laws in joint space, for any robot (a ``SpatialModel``): the paper's
structure with y_p = q, one reference model per joint and MSAC's gains per joint.

Nonadaptive (eq. 38 with the task error replaced by the joint error):

    τ = K_p (q_d − q) + K_d (q̇_d − q̇) + G_c G(q) + K_v (q̇ − q̇_m)

MSAC (eqs. 41–44 per joint): with e = q_r − q (the reference model's position, eq. 49
per joint: q̈_r = ω_n² (q_d − q_r) − 2 ξ ω_n q̇_r, or in the ``feedforward`` form
q̈_r = ω_n² (q_d − q_r) + 2 ξ ω_n (q̇_d − q̇_r)) and ė = q̇_d − q̇ (the command's rate,
the paper's ``reference_position`` tracking),

    K_pe = Γ_pp e²,  K_de = Γ_dp ė²,
    K̇_Ip = Γ_pi e² − σ_p K_Ip,  K̇_Id = Γ_di ė² − σ_d K_Id,
    τ = (K_pe + K_Ip) e + (K_de + K_Id) ė + G_c G(q) + K_v (q̇ − q̇_m),

elementwise, K_I(0) = 0; the integral gains are the law's state. Beyond the paper, the
ceilings K̄_p, K̄_d (``kp_max``, ``kd_max``): the total gains min(K_pe + K_Ip, K̄_p),
min(K_de + K_Id, K̄_d), and an integral gain at its ceiling stops rising (its rate
min(rate, 0), the projection of the planar law); ``joint_gains`` sets them. G(q) = ∂U/∂q is the
model's (derived from the energy); the fast term K_v (q̇ − q̇_m) damps the joints'
torsion (none on a rigid model).

Slotine–Li (the slow part adaptive in the robot's base parameters, on the spatial
regressor ``core.spatial_regressor``): with q̃ = q − q_d, v = q̇_d − Λ q̃, a = q̈_d − Λ
(q̇ − q̇_d) and s = q̇ − v,

    τ = Y(q, q̇, v, a) θ̂ − K_D s + K_v (q̇ − q̇_m),   dθ̂/dt = −Γ Yᵀ s,

θ̂ the law's state, from θ̂(0) = ``prior`` × the robot's base parameters.

Gains for a robot that is not the paper's arm come from ``joint_gains`` (a stated rule,
from the linearization at the start): the paper's gains are for the paper's arm only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..core.choices import Range, vector
from ..deprecation import renamed
from . import presets
from .settings import DeclaredSettings, ReferenceForm, given, setting

__all__ = ["JOINT_LAWS", "JointNonadaptiveSettings", "JointMsacSettings", "JointSliSettings",
           "joint_gains",
           "joint_law", "law_state_size", "law_initial_state", "check_form",
           "msac_adaptation", "reference_rate",
           "GainRule", "gain_range", "shared_setting", "fast_term", "reference_frequency",
           "BANDWIDTH_FRACTION", "ERROR_SCALE_RAD", "RATE_SCALE_RAD_S", "CEILING_BANDWIDTH"]

#: the names before 0.3 (one release): JointNonadaptiveGains, JointMsacGains, JointSliGains
__getattr__ = renamed(__name__, {"JointNonadaptiveGains": "JointNonadaptiveSettings",
                                 "JointMsacGains": "JointMsacSettings",
                                 "JointSliGains": "JointSliSettings"},
                      "a law has settings, not only gains")

#: the joint-space laws (``joint_gains`` names them so)
JOINT_LAWS = ("nonadaptive", "msac", "sli")
#: the rule's closed-loop bandwidth: this fraction of the lowest joint resonance
BANDWIDTH_FRACTION = 0.2
#: a rigid model has no resonance: this bandwidth [rad/s]
RIGID_BANDWIDTH = 10.0
#: MSAC's adaptation: at these errors the proportional gains equal K_p and K_d
ERROR_SCALE_RAD = 0.005
RATE_SCALE_RAD_S = 0.05
#: and in task space (``task_space.task_gains``) [m], [m/s]
ERROR_SCALE_M = 0.005
RATE_SCALE_M_S = 0.05
#: MSAC's total gains stop at those of this multiple of ω_c (critically damped: K̄_p =
#: 2.25 K_p, K̄_d = 1.5 K_d at 1.5): 0.3 of the lowest resonance. Without a ceiling the
#: gains Γ e² grow with the error's square, and the Panda's 10-s pick-and-place
#: (examples/robots/panda_pick_place.toml) behind the second-order reference model (0.07
#: rad of lag) drives them past the joints' resonance: torques of 10⁷ N·m; at 2 (4 K_p,
#: 2 K_d) still 490 N·m, beyond the drives' 87; at 1.5 within them
#: (``tests/test_robot_run.py``)
CEILING_BANDWIDTH = 1.5
#: the torsion's damping ratio the rule gives K_v (the rotor against its spring)
TORSION_DAMPING = 0.5

@dataclass(frozen=True)
class GainRule(DeclaredSettings):
    """The constants of the stated gain rule (``joint_gains``, ``task_gains``), each a key
    ``gain_rule.<name>`` of the defaults table, read when the rule runs
    (``set_defaults({"gain_rule.bandwidth_fraction": 0.1})``); the module's constants of
    the same names are their defaults.

    Parameters
    ----------
    bandwidth_fraction, rigid_bandwidth, error_scale_rad, rate_scale_rad_s, error_scale_m, rate_scale_m_s, ceiling_bandwidth, torsion_damping : float, optional
        As their declarations say.
    """

    bandwidth_fraction: float = setting(
        "gain_rule.bandwidth_fraction", "ω_c/ω_r", Range(0, 1, low_open=True),
        "the closed-loop bandwidth as a fraction of the lowest joint resonance",
        default=BANDWIDTH_FRACTION)
    rigid_bandwidth: float = setting(
        "gain_rule.rigid_bandwidth", "ω_c", Range(0, 1e4, low_open=True, unit="rad/s"),
        "the bandwidth on a rigid model (no resonance)", default=RIGID_BANDWIDTH)
    error_scale_rad: float = setting(
        "gain_rule.error_scale_rad", "e₀", Range(0, 10, low_open=True, unit="rad"),
        "MSAC in joint space: at this error K_pe = K_p", default=ERROR_SCALE_RAD)
    rate_scale_rad_s: float = setting(
        "gain_rule.rate_scale_rad_s", "ė₀", Range(0, 100, low_open=True, unit="rad/s"),
        "MSAC in joint space: at this rate error K_de = K_d", default=RATE_SCALE_RAD_S)
    error_scale_m: float = setting(
        "gain_rule.error_scale_m", "e₀", Range(0, 10, low_open=True, unit="m"),
        "MSAC in task space: at this error K_pe = K_p", default=ERROR_SCALE_M)
    rate_scale_m_s: float = setting(
        "gain_rule.rate_scale_m_s", "ė₀", Range(0, 100, low_open=True, unit="m/s"),
        "MSAC in task space: at this rate error K_de = K_d", default=RATE_SCALE_M_S)
    ceiling_bandwidth: float = setting(
        "gain_rule.ceiling_bandwidth", "ω̄/ω_c", Range(1, 100),
        "MSAC's total gains stop at those of this multiple of ω_c",
        default=CEILING_BANDWIDTH)
    torsion_damping: float = setting(
        "gain_rule.torsion_damping", "ζ", Range(0, 10, low_open=True),
        "the torsion's damping ratio K_v gives (the rotor against its spring)",
        default=TORSION_DAMPING)


def gain_range(unit: str) -> Range:
    """A gain's range, [0, 1e9] in ``unit`` (every per-joint and per-axis gain)."""
    return Range(0, 1e9, unit=unit)


_NM_RAD, _NMS_RAD = "N·m/rad", "N·m·s/rad"
#: the settings a robot's laws share, declared once: symbol, range, meaning, default
_SHARED = {
    "xi": ("ξ", Range(0, 10, low_open=True), "the reference model's damping",
           presets.PAPER_REFERENCE_XI),
    "sigma_p": ("σ_p", Range(0, 1, high_open=True), "K_Ip's leakage", presets.PAPER_SIGMA_P),
    "sigma_d": ("σ_d", Range(0, 1, high_open=True), "K_Id's leakage", presets.PAPER_SIGMA_D),
    "gc": ("G_c", Range(0, 1), "the fraction of G(q) compensated",
           presets.GRAVITY_COMPENSATION),
    "kn": ("K_n", gain_range(_NMS_RAD), "the null-space damping", 0.0),
}


def shared_setting(law: str, name: str):
    """The field of ``name`` (``_SHARED``: ξ, σ_p, σ_d, G_c, K_n) of a robot's ``law``
    (``"joint_msac"``, ``"task_nonadaptive"``, ...): its default the table's
    ``<law>.<name>``."""
    symbol, rng, doc, default = _SHARED[name]
    return setting(f"{law}.{name}", symbol, rng, doc, default=default)


def fast_term():
    """K_v per joint, the fast term on the rotors' rates (every robot law has it)."""
    return given("K_v", gain_range(_NMS_RAD), "the fast term (the rotors' rates)", per="joint")


def reference_frequency():
    """MSAC's ω_n, given (the rule sets it at the closed-loop bandwidth)."""
    return given("ω_n", Range(0, 1e4, low_open=True, unit="rad/s"),
                 "the reference model's natural frequency")


@dataclass(frozen=True)
class JointNonadaptiveSettings(DeclaredSettings):
    """The joint-space nonadaptive composite law's settings.

    Parameters
    ----------
    kp, kd, kv : sequence of float
        K_p [N·m/rad], K_d [N·m·s/rad], K_v [N·m·s/rad], one per joint, ≥ 0.
    gc : float, optional
        G_c ∈ [0, 1], the fraction of G(q) compensated (default 1).
    rule : str, optional
        How they were chosen (printed with a run).
    """

    kp: tuple = given("K_p", gain_range(_NM_RAD), "the joint stiffness", per="joint")
    kd: tuple = given("K_d", gain_range(_NMS_RAD), "the joint damping", per="joint")
    kv: tuple = fast_term()
    gc: float = shared_setting("joint_nonadaptive", "gc")
    #: how the gains were chosen (printed with a run)
    rule: str = field(default="given", compare=False)
    law = "nonadaptive"

    @property
    def n_joints(self) -> int:
        return len(self.kp)


@dataclass(frozen=True)
class JointMsacSettings(DeclaredSettings):
    """MSAC per joint: Γ_pp, Γ_pi [N·m/rad³], Γ_dp, Γ_di [N·m·s³/rad³], σ_p, σ_d, K_v,
    the reference model's ω_n [rad/s] and ξ, G_c; beyond the paper, the ceilings
    ``kp_max`` [N·m/rad] and ``kd_max`` [N·m·s/rad] per joint of the total gains
    K_pe + K_Ip and K_de + K_Id (empty: none, the paper's law).

    Parameters
    ----------
    gamma_pp, gamma_pi : sequence of float
        Γ_pp, Γ_pi [N·m/rad³] per joint.
    gamma_dp, gamma_di : sequence of float
        Γ_dp, Γ_di [N·m·s³/rad³] per joint.
    kv : sequence of float
        K_v [N·m·s/rad] per joint.
    wn : float
        The reference model's ω_n [rad/s].
    xi : float, optional
        Its ξ (default the paper's reading).
    sigma_p, sigma_d : float, optional
        The leakage of the integral gains.
    gc : float, optional
        G_c ∈ [0, 1].
    kp_max, kd_max : sequence of float, optional
        The ceilings per joint (empty: none).
    form : ReferenceForm or str, optional
        ``second_order`` (default) or ``feedforward``.
    rule : str, optional
        How they were chosen.
    """

    gamma_pp: tuple = given("Γ_pp", gain_range("N·m/rad³"), "K_pe = Γ_pp e²", per="joint")
    gamma_pi: tuple = given("Γ_pi", gain_range("N·m/rad³"), "K̇_Ip = Γ_pi e² − σ_p K_Ip",
                            per="joint")
    gamma_dp: tuple = given("Γ_dp", gain_range("N·m·s³/rad³"), "K_de = Γ_dp ė²", per="joint")
    gamma_di: tuple = given("Γ_di", gain_range("N·m·s³/rad³"), "K̇_Id = Γ_di ė² − σ_d K_Id",
                            per="joint")
    kv: tuple = fast_term()
    wn: float = reference_frequency()
    xi: float = shared_setting("joint_msac", "xi")
    sigma_p: float = shared_setting("joint_msac", "sigma_p")
    sigma_d: float = shared_setting("joint_msac", "sigma_d")
    gc: float = shared_setting("joint_msac", "gc")
    kp_max: tuple = given("K̄_p", gain_range(_NM_RAD), "the ceiling of K_pe + K_Ip (none: the "
                          "paper's law)", per="joint", optional=True)
    kd_max: tuple = given("K̄_d", gain_range(_NMS_RAD), "the ceiling of K_de + K_Id", per="joint",
                          optional=True)
    form: ReferenceForm = ReferenceForm.SECOND_ORDER
    rule: str = field(default="given", compare=False)
    law = "msac"

    def __post_init__(self) -> None:
        super().__post_init__()
        check_form(self)

    @property
    def n_joints(self) -> int:
        return len(self.gamma_pp)


@dataclass(frozen=True)
class JointSliSettings(DeclaredSettings):
    """Slotine–Li per joint: Λ [1/s], K_D [N·m·s/rad], K_v [N·m·s/rad]; the adaptation
    ``Γ = diag(γ (|θ_j| + θ_min)²)`` (each base parameter adapting at a rate relative to its
    size); θ̂(0) = ``prior`` × the robot's base parameters.

    Parameters
    ----------
    lam, kd, kv : sequence of float
        Λ [1/s], K_D [N·m·s/rad], K_v [N·m·s/rad] per joint.
    gamma : float, optional
        γ (default 1).
    prior : float, optional
        θ̂(0) as this fraction of the base parameters (default 1).
    theta_min : float, optional
        θ_min of the adaptation's scaling (default 1e-3).
    rule : str, optional
        How they were chosen.
    """

    lam: tuple = given("Λ", gain_range("1/s"), "the sliding surface's slope", per="joint")
    kd: tuple = given("K_D", gain_range(_NMS_RAD), "the sliding surface's damping", per="joint")
    kv: tuple = fast_term()
    gamma: float = setting("joint_sli.gamma", "γ", Range(0, 1e6), "the adaptation's rate",
                           default=1.0)
    prior: float = setting("joint_sli.prior", "θ̂(0)/θ", Range(0, 10), "θ̂(0) as a fraction "
                           "of the base parameters", default=1.0)
    theta_min: float = setting("joint_sli.theta_min", "θ_min", Range(0, 1e3, low_open=True),
                               "the adaptation's scaling floor", default=1e-3)
    rule: str = field(default="given", compare=False)
    law = "sli"

    @property
    def n_joints(self) -> int:
        return len(self.lam)


def law_state_size(model, gains) -> int:
    """The size of the law's state z (MSAC: 2n integral gains; SLI: the base parameters)."""
    if isinstance(gains, JointMsacSettings):
        return 2 * model.n_links
    if isinstance(gains, JointSliSettings):
        return _base(model).n_base
    return 0


def law_initial_state(model, gains) -> np.ndarray:
    """z(0): K_I(0) = 0 for MSAC, θ̂(0) = prior × θ for SLI."""
    if isinstance(gains, JointSliSettings):
        return gains.prior * _base(model).theta
    return np.zeros(law_state_size(model, gains))


def _base(model):
    from ..core.spatial_regressor import base_regressor
    return base_regressor(model.robot)


def _lowest_resonance(model, q0) -> float:
    """The lowest elastic mode [rad/s] of the plant linearized at rest in q0 (springs
    against the links and rotors, gravity's stiffness left out)."""
    from scipy.linalg import eigh
    n = model.n_links
    k = np.array([d.stiffness for d in model.robot.drives])
    M = np.asarray(model.functions["full_mass_matrix"](q0, model.p))
    K = np.block([[np.diag(k), -np.diag(k)], [-np.diag(k), np.diag(k)]])
    w2 = eigh(K, M, eigvals_only=True)
    elastic = np.sort(w2)[n:]                       # the first n are the rigid motions
    return float(np.sqrt(max(elastic[0], 0.0)))


def joint_gains(model, law: str, q0) -> JointNonadaptiveSettings | JointMsacSettings:
    """Gains for ``model`` (a ``SpatialModel``) starting at ``q0``, by a stated rule: a
    closed-loop bandwidth ω_c of ``GainRule.bandwidth_fraction`` (0.2) of the lowest joint
    resonance ω_r (the plant linearized at rest in q0; 10 rad/s for a rigid model), per joint
    K_p = J_i ω_c², K_d = 2 J_i ω_c, critically damped on the inertia the joint's motor
    moves below the resonance, J_i = M_ii(q0) + N² J_m (link and rotor together: on the
    Panda's wrist the rotor's is ten times the link's, and a rule on M_ii alone leaves
    joint 7 at a damping ratio of 0.25),
    K_v = 2 ζ √(k N² J_m) with ζ = ``GainRule.torsion_damping`` (0.5; the rotor against its
    spring);
    MSAC: Γ_pp = Γ_pi = K_p / e₀², Γ_dp = Γ_di = K_d / ė₀² (e₀ = 0.005 rad, ė₀ = 0.05 rad/s:
    at those errors its proportional gains are K_p and K_d), the reference model at
    ω_n = ω_c with the paper's ξ and σ in its ``feedforward`` form (the command's rate fed
    forward: the second-order filter's lag behind a 10-s pick-and-place is 0.07 rad, six
    times the error it leaves), the total gains at most those of
    ``GainRule.ceiling_bandwidth`` × ω_c (1.5: 2.25 K_p, 1.5 K_d); the rule's constants are
    keys of the defaults table (``GainRule``); Slotine–Li: Λ = ω_c, K_D = J_i ω_c.

    Parameters
    ----------
    model : SpatialModel
        The robot's model.
    law : {"nonadaptive", "msac", "sli"}
        The law.
    q0 : array_like
        The configuration the rule linearizes at [rad].

    Returns
    -------
    JointNonadaptiveSettings, JointMsacSettings or JointSliSettings
        With ``rule`` saying how.
    """
    if law not in JOINT_LAWS:
        raise ValueError(f"unknown joint-space law {law!r}; allowed: {', '.join(JOINT_LAWS)}")
    n, r = model.n_links, GainRule()
    q0 = vector(q0, n, "joint_gains: q0")
    M = np.asarray(model.mass_matrix(q0))
    m = np.diag(M)
    if model.flexible:
        wr = _lowest_resonance(model, q0)
        wc = r.bandwidth_fraction * wr
        d = model.robot.drives
        m = m + np.array([x.gear_ratio ** 2 * x.rotor_inertia for x in d])
        kv = tuple(2 * r.torsion_damping * math.sqrt(x.stiffness * x.gear_ratio ** 2 *
                                                  x.rotor_inertia) for x in d)
        where = (f"omega_c = {r.bandwidth_fraction:g} x the lowest joint resonance "
                 f"{wr:.4g} rad/s = {wc:.4g} rad/s")
    else:
        wc, kv = r.rigid_bandwidth, (0.0,) * n
        where = f"omega_c = {wc:g} rad/s (a rigid model has no joint resonance)"
    kp, kd = m * wc ** 2, 2 * m * wc
    inertia = "J_i = M_ii + N^2 Jm" if model.flexible else "J_i = M_ii"
    rule = (f"{where}; Kp = J_i omega_c^2, Kd = 2 J_i omega_c ({inertia} at q0), Kv = "
            f"2 x {r.torsion_damping:g} sqrt(k N^2 Jm)")
    if law == "nonadaptive":
        return JointNonadaptiveSettings(tuple(kp), tuple(kd), kv, rule=rule)
    if law == "sli":
        return JointSliSettings((wc,) * n, tuple(m * wc), kv, rule=(
            f"{where}; Lambda = omega_c, K_D = J_i omega_c ({inertia} at q0), Kv = 2 x "
            f"{r.torsion_damping:g} sqrt(k N^2 Jm); Gamma = diag((|theta_j| + 1e-3)^2), "
            "theta(0) = the model's base parameters"))
    gp, gd = kp / r.error_scale_rad ** 2, kd / r.rate_scale_rad_s ** 2
    cp, cd = r.ceiling_bandwidth ** 2, r.ceiling_bandwidth
    return JointMsacSettings(tuple(gp), tuple(gp), tuple(gd), tuple(gd), kv, wn=wc,
                          kp_max=tuple(cp * kp), kd_max=tuple(cd * kd),
                          form=ReferenceForm.FEEDFORWARD,
                          rule=rule + f"; MSAC Gamma_p = Kp/({r.error_scale_rad:g} rad)^2, "
                          f"Gamma_d = Kd/({r.rate_scale_rad_s:g} rad/s)^2, the reference model "
                          f"at omega_n = omega_c with the command's rate fed forward, "
                          f"ceilings {cp:g} Kp, {cd:g} Kd")


@dataclass(frozen=True)
class JointLaw:
    """The symbolic law: torque τ, the state rates of the reference model and of the
    integral gains, for state x, command (q_d, q̇_d), reference state x_r, law state z."""

    tau: ca.SX
    reference_rate: ca.SX
    state_rate: ca.SX
    n_state: int


def joint_law(model, gains, x, qd, dqd, ddqd, xr, z) -> JointLaw:
    """The law's expressions (module docstring) on ``model`` (a ``SpatialModel``), for the
    command (q_d, q̇_d, q̈_d)."""
    n = model.n_links
    if gains.n_joints != n:
        raise ValueError(f"the gains are for {gains.n_joints} joints; the robot has {n}")
    q, dq = x[:n], x[n:2 * n]
    G = model.functions["gravity"](q, model.p)
    fast = ca.DM(gains.kv) * (dq - x[3 * n:4 * n]) if model.flexible else 0
    qr = xr[:n]
    if isinstance(gains, JointNonadaptiveSettings):
        e, de = qd - q, dqd - dq
        tau = ca.DM(gains.kp) * e + ca.DM(gains.kd) * de + gains.gc * G + fast
        zdot = ca.SX.zeros(0)
    elif isinstance(gains, JointMsacSettings):
        e, de = qr - q, dqd - dq
        kp, kd, zdot = msac_adaptation(gains, e, de, z)
        tau = kp * e + kd * de + gains.gc * G + fast
    elif isinstance(gains, JointSliSettings):
        lam = ca.DM(gains.lam)
        v = dqd - lam * (q - qd)
        a = ddqd - lam * (dq - dqd)
        sv = dq - v
        base = _base(model)
        Y = base.function(q, dq, v, a, model.p)[:, list(base.kept)]
        tau = ca.mtimes(Y, z) - ca.DM(gains.kd) * sv + fast
        w = ca.DM((gains.gamma * (np.abs(base.theta) + gains.theta_min) ** 2).tolist())
        zdot = -w * ca.mtimes(Y.T, sv)
    else:
        raise ValueError(f"gains must be JointNonadaptiveSettings, JointMsacSettings or "
                         f"JointSliSettings; got {type(gains).__name__}")
    return JointLaw(tau, reference_rate(gains, qd, dqd, xr), zdot, zdot.shape[0])


def check_form(gains) -> None:
    """MSAC's reference-model form one of second_order, feedforward (the joint- and
    task-space settings' shared check)."""
    form = ReferenceForm.parse(gains.form)
    if form is ReferenceForm.PRINTED:
        raise ValueError(f"{type(gains).__name__}.form = 'printed': eq. 49's garbled "
                         "matrices are the planar study's; allowed: second_order, feedforward")
    object.__setattr__(gains, "form", form)


def msac_adaptation(gains, e, de, z):
    """MSAC's gains elementwise (eqs. 42–43, per joint or per axis) with the ceilings:
    (K_pe + K_Ip, K_de + K_Id, ż = [K̇_Ip, K̇_Id]) for the errors e, ė and z = [K_Ip, K_Id].
    At a ceiling the total gain is min(K, K̄) and the integral gain stops rising (its rate
    min(rate, 0), the projection of the planar law)."""
    k = e.shape[0]
    kip, kid = z[:k], z[k:2 * k]
    kp, rp = _ceiling(ca.DM(gains.gamma_pp) * e ** 2 + kip,
                      ca.DM(gains.gamma_pi) * e ** 2 - gains.sigma_p * kip, kip, gains.kp_max)
    kd, rd = _ceiling(ca.DM(gains.gamma_dp) * de ** 2 + kid,
                      ca.DM(gains.gamma_di) * de ** 2 - gains.sigma_d * kid, kid, gains.kd_max)
    return kp, kd, ca.vertcat(rp, rd)


def _ceiling(k, rate, integral, cap):
    """min(k, cap) and the integral gain's rate projected at its ceiling (no cap: as is)."""
    if not cap:
        return k, rate
    cap = ca.DM(cap)
    return ca.fmin(k, cap), rate - (integral >= cap) * ca.fmax(rate, 0)


def reference_rate(gains, target, rate, xr):
    """ẋ_r of the reference model eq. (49), one per joint or per axis, x_r = [y_r, ẏ_r]:
    ÿ_r = ω_n² (target − y_r) − 2 ξ ω_n ẏ_r, MSAC's ``feedforward`` form adding 2 ξ ω_n
    times the command's ``rate``. A law without a reference model (nonadaptive,
    Slotine–Li) carries one at ω_n = ξ = 1 that nothing reads."""
    k = xr.shape[0] // 2
    yr, vr = xr[:k], xr[k:]
    wn, xi = (gains.wn, gains.xi) if hasattr(gains, "wn") else (1.0, 1.0)
    feed = rate if getattr(gains, "form", None) is ReferenceForm.FEEDFORWARD else 0
    return ca.vertcat(vr, wn ** 2 * (target - yr) + 2 * xi * wn * (feed - vr))
