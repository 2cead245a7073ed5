"""The composite laws in task space for a spatial robot (a ``SpatialModel``): the paper's
transpose-Jacobian structure (eqs. 38–44) with y_p the position p(q) of a named frame in
3-D, its 3 × n Jacobian J(q), one reference model per axis and MSAC's gains per axis.

The command is a joint path (``JointTrajectory`` or the ``SampledJointTrajectory`` of
``task_line`` / ``task_circle``) and the frame's task command is its image: p_d = p(q_d),
ṗ_d = J(q_d) q̇_d. Nonadaptive (eq. 38):

    τ = Jᵀ [K_p (p_d − p) + K_d (ṗ_d − ṗ)] + τ_N + G_c G(q) + K_v (q̇ − q̇_m),

MSAC (eqs. 41–44 per axis; ``control.joint_space`` gives the joint-space form): with
e = p_r − p (the reference model's position, eq. 49 per axis, in its ``feedforward``
form by the rule) and ė = ṗ_d − ṗ,

    K_pe = Γ_pp e²,  K_de = Γ_dp ė²,  K̇_Ip = Γ_pi e² − σ_p K_Ip,  K̇_Id = Γ_di ė² − σ_d K_Id,
    τ = Jᵀ [min(K_pe + K_Ip, K̄_p) e + min(K_de + K_Id, K̄_d) ė] + τ_N + G_c G(q) + K_v (q̇ − q̇_m),

elementwise, an integral gain at its ceiling stopping there. A 7-joint arm positioning a
point is redundant by four: τ_N = −K_n (I − J⁺J) q̇_m (J⁺ = Jᵀ(JJᵀ)⁻¹, q̇ on a rigid
model) damps the self-motion that Jᵀ never acts on, as for the planar n > 2 arms
(``composite.null_space_term``); it dissipates only and holds no posture. The frame's
orientation is left free (position only).

``task_gains`` derives the gains by a stated rule: the joint rule's bandwidth ω_c (a fifth
of the lowest joint resonance), K_p = Λ_ii ω_c², K_d = 2 Λ_ii ω_c per axis on the
task-space inertia Λ = (J J_m⁻¹ Jᵀ)⁻¹ of the inertia the motors move (J_m = M + N²J_m),
K_n = 2 ω_c min_i(M_ii + N²J_m,i).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..core.choices import vector
from ..deprecation import renamed
from .joint_space import (ERROR_SCALE_M, RATE_SCALE_M_S, GainRule, JointLaw,
                          _lowest_resonance, check_form, fast_term, gain_range,
                          msac_adaptation, reference_frequency, reference_rate,
                          shared_setting)
from .settings import DeclaredSettings, ReferenceForm, given

__all__ = ["TASK_LAWS", "TaskNonadaptiveSettings", "TaskMsacSettings", "task_gains", "task_law",
           "task_law_at",
           "ERROR_SCALE_M", "RATE_SCALE_M_S"]

#: the names before 0.3 (one release): TaskNonadaptiveGains, TaskMsacGains
__getattr__ = renamed(__name__, {"TaskNonadaptiveGains": "TaskNonadaptiveSettings",
                                 "TaskMsacGains": "TaskMsacSettings"},
                      "a law has settings, not only gains")

#: the task-space laws (``task_gains`` names them so)
TASK_LAWS = ("nonadaptive", "msac")
def _check_frame(gains) -> None:
    if not isinstance(gains.frame, str) or not gains.frame:
        raise ValueError(f"{type(gains).__name__}.frame must name a frame of the robot; got "
                         f"{gains.frame!r}")


@dataclass(frozen=True)
class TaskNonadaptiveSettings(DeclaredSettings):
    """The task-space nonadaptive law's settings.

    Parameters
    ----------
    kp, kd : sequence of float
        K_p [N/m], K_d [N·s/m] per axis of the frame's position (3 each).
    kv : sequence of float
        K_v [N·m·s/rad] per joint.
    frame : str
        The frame steered.
    kn : float, optional
        K_n [N·m·s/rad], the null-space damping (default 0).
    gc : float, optional
        G_c ∈ [0, 1].
    rule : str, optional
        How they were chosen.
    """

    kp: tuple = given("K_p", gain_range("N/m"), "the task stiffness", per="axis")
    kd: tuple = given("K_d", gain_range("N·s/m"), "the task damping", per="axis")
    kv: tuple = fast_term()
    frame: str
    kn: float = shared_setting("task_nonadaptive", "kn")
    gc: float = shared_setting("task_nonadaptive", "gc")
    rule: str = field(default="given", compare=False)
    law = "nonadaptive"
    space = "task"

    def __post_init__(self) -> None:
        super().__post_init__()
        _check_frame(self)

    @property
    def n_joints(self) -> int:
        return len(self.kv)


@dataclass(frozen=True)
class TaskMsacSettings(DeclaredSettings):
    """MSAC per axis: Γ_pp, Γ_pi [N/m³], Γ_dp, Γ_di [N·s³/m³], the ceilings ``kp_max``
    [N/m] and ``kd_max`` [N·s/m] (empty: none, the paper's law), σ_p, σ_d, the reference
    model's ω_n [rad/s], ξ and form; per joint K_v; K_n, G_c as the nonadaptive law.

    Parameters
    ----------
    gamma_pp, gamma_pi, gamma_dp, gamma_di : sequence of float
        Γ per axis (3 each).
    kv : sequence of float
        K_v [N·m·s/rad] per joint.
    frame : str
        The frame steered.
    wn : float
        The reference model's ω_n [rad/s].
    xi, sigma_p, sigma_d : float, optional
        ξ and the integral gains' leakage.
    kp_max, kd_max : sequence of float, optional
        The ceilings per axis (empty: none).
    form : ReferenceForm or str, optional
        ``feedforward`` (default) or ``second_order``.
    kn, gc : float, optional
        Null-space damping, gravity compensation.
    rule : str, optional
        How they were chosen.
    """

    gamma_pp: tuple = given("Γ_pp", gain_range("N/m³"), "K_pe = Γ_pp e²", per="axis")
    gamma_pi: tuple = given("Γ_pi", gain_range("N/m³"), "K̇_Ip = Γ_pi e² − σ_p K_Ip", per="axis")
    gamma_dp: tuple = given("Γ_dp", gain_range("N·s³/m³"), "K_de = Γ_dp ė²", per="axis")
    gamma_di: tuple = given("Γ_di", gain_range("N·s³/m³"), "K̇_Id = Γ_di ė² − σ_d K_Id",
                            per="axis")
    kv: tuple = fast_term()
    frame: str
    wn: float = reference_frequency()
    xi: float = shared_setting("task_msac", "xi")
    sigma_p: float = shared_setting("task_msac", "sigma_p")
    sigma_d: float = shared_setting("task_msac", "sigma_d")
    kp_max: tuple = given("K̄_p", gain_range("N/m"), "the ceiling of K_pe + K_Ip (none: the "
                          "paper's law)", per="axis", optional=True)
    kd_max: tuple = given("K̄_d", gain_range("N·s/m"), "the ceiling of K_de + K_Id", per="axis",
                          optional=True)
    form: ReferenceForm = ReferenceForm.FEEDFORWARD
    kn: float = shared_setting("task_msac", "kn")
    gc: float = shared_setting("task_msac", "gc")
    rule: str = field(default="given", compare=False)
    law = "msac"
    space = "task"

    def __post_init__(self) -> None:
        super().__post_init__()
        _check_frame(self)
        check_form(self)

    @property
    def n_joints(self) -> int:
        return len(self.kv)


def _motor_inertia(model, q0) -> np.ndarray:
    """M(q0) plus each rotor's N² J_m on the diagonal (a flexible model's: what the
    motors move below the resonance; a rigid model's M carries its armature already)."""
    M = np.asarray(model.mass_matrix(q0))
    if model.flexible:
        M = M + np.diag([d.gear_ratio ** 2 * d.rotor_inertia for d in model.robot.drives])
    return M


def task_gains(model, law: str, q0, frame: str | None = None):
    """Gains for ``model`` (a ``SpatialModel``) steering ``frame`` (default the robot's
    task frame) from ``q0``, by the rule of the module docstring.

    Parameters
    ----------
    model : SpatialModel
        The robot's model.
    law : {"nonadaptive", "msac"}
        The law.
    q0 : array_like
        The configuration the rule works at [rad].
    frame : str, optional
        The frame steered.

    Returns
    -------
    TaskNonadaptiveSettings or TaskMsacSettings
    """
    r = GainRule()
    if law not in TASK_LAWS:
        raise ValueError(f"unknown task-space law {law!r}; allowed: {', '.join(TASK_LAWS)}")
    n = model.n_links
    q0 = vector(q0, n, "task_gains: q0")
    frame = frame or model.robot.task_frame
    model.robot.frame(frame)                               # names the frame or refuses
    Jm = _motor_inertia(model, q0)
    J = np.asarray(model.frame_jacobian(q0, frame))
    lam = np.linalg.inv(J @ np.linalg.solve(Jm, J.T))     # the task-space inertia
    m = np.diag(lam)
    if model.flexible:
        wr = _lowest_resonance(model, q0)
        wc = r.bandwidth_fraction * wr
        kv = tuple(2 * r.torsion_damping * math.sqrt(d.stiffness * d.gear_ratio ** 2 *
                                                  d.rotor_inertia) for d in model.robot.drives)
        where = (f"omega_c = {r.bandwidth_fraction:g} x the lowest joint resonance "
                 f"{wr:.4g} rad/s = {wc:.4g} rad/s")
    else:
        wc, kv = r.rigid_bandwidth, (0.0,) * n
        where = f"omega_c = {wc:g} rad/s (a rigid model has no joint resonance)"
    kp, kd = m * wc ** 2, 2 * m * wc
    kn = 2 * wc * float(np.diag(Jm).min())
    rule = (f"{where}; {frame}: Kp = Lambda_ii omega_c^2, Kd = 2 Lambda_ii omega_c per axis "
            f"(Lambda = (J Jm^-1 J^T)^-1 at q0, Jm = M + N^2 Jm), Kn = 2 omega_c min Jm_ii, "
            f"Kv = 2 x {r.torsion_damping:g} sqrt(k N^2 Jm)")
    if law == "nonadaptive":
        return TaskNonadaptiveSettings(tuple(kp), tuple(kd), kv, frame, kn=kn, rule=rule)
    gp, gd = kp / r.error_scale_m ** 2, kd / r.rate_scale_m_s ** 2
    cp, cd = r.ceiling_bandwidth ** 2, r.ceiling_bandwidth
    return TaskMsacSettings(tuple(gp), tuple(gp), tuple(gd), tuple(gd), kv, frame, wn=wc,
                         kp_max=tuple(cp * kp), kd_max=tuple(cd * kd), kn=kn,
                         rule=rule + f"; MSAC Gamma_p = Kp/({r.error_scale_m:g} m)^2, Gamma_d = "
                         f"Kd/({r.rate_scale_m_s:g} m/s)^2, the reference model at omega_n = "
                         f"omega_c with the command's rate fed forward, ceilings {cp:g} Kp, "
                         f"{cd:g} Kd")


def task_law(model, gains, x, qd, dqd, ddqd, xr, z) -> JointLaw:
    """The law's expressions (module docstring) for the joint command (q_d, q̇_d; q̈_d is
    not used): its image p_d = p(q_d), ṗ_d = J(q_d) q̇_d steered by ``task_law_at``."""
    f = model.frame_functions(gains.frame)
    pd = f["position"](qd, model.p)
    vd = ca.mtimes(f["jacobian"](qd, model.p), dqd)
    return task_law_at(model, gains, x, pd, vd, xr, z)


def task_law_at(model, gains, x, pd, vd, xr, z) -> JointLaw:
    """The law for the task command (p_d, ṗ_d) of the frame itself [m, m/s] (what the
    embedded task-space controller takes); x_r = [p_r, ṗ_r] the reference model per
    axis, z MSAC's [K_Ip, K_Id]."""
    n = model.n_links
    if gains.n_joints != n:
        raise ValueError(f"the gains are for {gains.n_joints} joints; the robot has {n}")
    f = model.frame_functions(gains.frame)
    q, dq = x[:n], x[n:2 * n]
    P = model.p
    p, J = f["position"](q, P), f["jacobian"](q, P)
    v = ca.mtimes(J, dq)
    G = model.functions["gravity"](q, P)
    rotor_rate = x[3 * n:4 * n] if model.flexible else dq
    fast = ca.DM(gains.kv) * (dq - x[3 * n:4 * n]) if model.flexible else 0
    projector = ca.DM.eye(n) - ca.mtimes(J.T, ca.solve(ca.mtimes(J, J.T), J))
    null = -gains.kn * ca.mtimes(projector, rotor_rate) if gains.kn else 0
    if isinstance(gains, TaskNonadaptiveSettings):
        force = ca.DM(gains.kp) * (pd - p) + ca.DM(gains.kd) * (vd - v)
        zdot = ca.SX.zeros(0)
    elif isinstance(gains, TaskMsacSettings):
        e, de = xr[:3] - p, vd - v
        kp, kd, zdot = msac_adaptation(gains, e, de, z)
        force = kp * e + kd * de
    else:
        raise ValueError(f"gains must be TaskNonadaptiveSettings or TaskMsacSettings; got "
                         f"{type(gains).__name__}")
    tau = ca.mtimes(J.T, force) + null + gains.gc * G + fast
    return JointLaw(tau, reference_rate(gains, pd, vd, xr), zdot, zdot.shape[0])
