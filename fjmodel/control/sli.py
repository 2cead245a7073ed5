"""The Slotine–Li adaptive composite law (SLI), the paper's comparison (Section VI, ref. [56]),
with its regressor derived from the energies (``core.regressor``).

Slow term: Slotine–Li in joint space on the quasi-steady-state model, eq. (37),
H(q) q̈ + C(q, q̇) q̇ (+ ∂U_g/∂q) = τ_s, which is Y(q, q̇, v, a) θ in the base parameters θ:

    q_d from the tracked signal [x_d, y_d] by the closed-form inverse kinematics (the
        branch ``elbow``), q̇_d = J(q_d)⁻¹ [ẋ_d, ẏ_d], q̈_d = −J(q_d)⁻¹ J̇(q_d, q̇_d) q̇_d,
    e = q − q_d (wrapped to (−π, π]), ė = q̇ − q̇_d,
    s = ė + Λ e,   q̇_r = q̇_d − Λ e,   q̈_r = q̈_d − Λ ė,
    τ_s = Y(q, q̇, q̇_r, q̈_r) θ̂ − K_D s,   θ̂̇ = −Γ Yᵀ s,

and the fast term of the other laws, τ_f = K_v (q̇ − q̇_m), eq. (38); τ = τ_s + τ_f.
Λ, K_D and Γ are scalars times the identity. The tracked signal carries no acceleration:
q̈_d takes ẍ_d = 0, exact on the paper's square and on any path of constant-velocity
pieces (the corners are velocity steps, as for every law), and a missing feed-forward
J⁻¹ẍ_d on a curved path (the feedback still acts on it).

The law is built for two links (the closed-form inverse kinematics): its state is the
five base parameters of the planar two-link arm under gravity, θ̂ = [θ_h1, θ_Izz1, θ_h2,
θ_Izz2, θ_Jr2] (``SLI_STATE``, the columns ``base_structure(2, gravity=True)`` keeps;
without gravity θ_h1 does not move the dynamics, its rate is zero and it stays at its
prior). θ̂(0) is a stated prior: a fraction of the arm's true base parameters
(``SliSettings.prior_fraction``, 0.5 by default) or the vector itself (``SliSettings.prior``).
The law reports s (``monitor``). Settings g = [Λ, K_D, Γ, K_v, elbow] (declared in
``SliSettings``; elbow +1: q2 > 0, the paper's "up").

Examples
--------
>>> SLI.state
('theta_h_1', 'theta_Izz_1', 'theta_h_2', 'theta_Izz_2', 'theta_Jr_2')
>>> SliSettings(gamma=0.0)
Traceback (most recent call last):
...
ValueError: SliSettings.gamma = 0 is out of range; allowed range (0, 1e+06]
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..core.choices import Range
from ..core.kinematics import Elbow, jacobian
from ..core.params import ParameterLayout
from ..core.regressor import base_parameters, base_structure, regressor_function, \
    standard_names
from ..deprecation import renamed
from .composite import fast_term
from .law import Law, LawExpressions, register
from .settings import DeclaredSettings, Tracks, declared_settings, preset, setting

__all__ = ["SliSettings", "SLI", "SLI_SETTINGS", "SLI_STATE", "SLI_BASE", "desired_joints",
           "singularity_margin"]

#: the names before 0.3 (one release): SliGains
__getattr__ = renamed(__name__, {"SliGains": "SliSettings"},
                      "a law has settings, not only gains")

#: the base parameters θ̂ adapts (``base_structure(2, gravity=True).names``; a test checks)
SLI_BASE = ("h_1", "Izz_1", "h_2", "Izz_2", "Jr_2")
SLI_STATE = tuple(f"theta_{name}" for name in SLI_BASE)
_STATE_UNITS = ("kg*m", "kg*m^2", "kg*m", "kg*m^2", "kg*m^2")
#: the smallest |sin q_2| the desired path may reach: J(q_d)⁻¹ is unbounded at 0
MIN_SIN_ELBOW = 0.05
_PRIOR = Range(0, 10, low_open=True)


@dataclass(frozen=True)
class SliSettings(DeclaredSettings):
    """Slotine–Li settings. The paper prints none (ref. [56] has them); the defaults are
    this toolkit's, by the rule of ``study.sli.gain_rule``: over Λ ∈ {3, 5, 7, 10} 1/s,
    K_D ∈ {20, 40, 80} N·m·s/rad, Γ ∈ {0.1, 1, 10}, the combination that completes one
    lap of the square on the k = 500, k = 200 and nonlinear plants with the smallest
    worst-case overshoot: Λ = 10, K_D = 20, Γ = 0.1. K_v = 35 N·m·s/rad as for the other
    laws; θ̂(0) = 0.5 θ; tracking the same signal as MSAC (the reference model's position
    with the command's velocity). ``fjm reproduce`` shows how the outcome moves with each.

    ``prior``: θ̂(0) itself (``SLI_STATE`` order, 5 numbers) instead of
    ``prior_fraction`` × the arm's true base parameters.

    Parameters
    ----------
    lam : float, optional
        Λ [1/s] (default 10).
    kd : float, optional
        K_D [N·m·s/rad] (default 20).
    gamma : float, optional
        Γ, the adaptation's rate (default 0.1).
    kv : float, optional
        K_v [N·m·s/rad], the fast term (default 35).
    elbow : float, optional
        +1 elbow up, −1 down (the inverse kinematics of the command).
    prior_fraction : float, optional
        θ̂(0) as this fraction of the true base parameters (default 0.5).
    prior : tuple of float, optional
        θ̂(0) itself.
    tracks : Tracks, optional
        The signal tracked.
    """

    lam: float = setting("sli.lam", "Λ", Range(0, 1e4, low_open=True, unit="1/s"),
                         "the sliding surface's slope: s = ė + Λe", aliases=("Lambda",))
    kd: float = setting("sli.kd", "K_D", Range(0, 1e6, low_open=True, unit="N·m·s/rad"),
                        "the gain on the sliding variable s", aliases=("KD",))
    gamma: float = setting("sli.gamma", "Γ", Range(0, 1e6, low_open=True),
                           "the adaptation's rate: θ̂' = −Γ Yᵀ s", aliases=("Gamma",))
    kv: float = setting("sli.kv", "K_v", Range(0, 1e6, unit="N·m·s/rad"),
                        "the fast term on q̇ − q̇_m", aliases=("Kv",))
    elbow: float = setting("sli.elbow", "elbow",
                           Range(-1, 1), "the branch of the inverse kinematics: +1 up, −1 "
                           "down")
    prior_fraction: float = preset("sli.prior_fraction")
    prior: tuple | None = None
    tracks: Tracks = preset("sli.tracks")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.elbow not in (-1.0, 1.0):
            raise ValueError(f"SliSettings.elbow = {self.elbow:g} is out of range; allowed: 1 "
                             "(up, q2 > 0) or -1 (down)")
        object.__setattr__(self, "prior_fraction", _PRIOR.check("SliSettings", "prior_fraction",
                                                                self.prior_fraction))
        if self.prior is not None:
            values = np.atleast_1d(np.asarray(self.prior, dtype=object))
            if values.ndim != 1 or values.size != len(SLI_STATE):
                raise ValueError(f"SliSettings.prior has {values.size} entries; expected "
                                 f"{len(SLI_STATE)} ({', '.join(SLI_STATE)})")
            rng = Range(-1e6, 1e6)
            object.__setattr__(self, "prior", tuple(
                rng.check("SliSettings", f"prior[{i}]", v) for i, v in enumerate(values)))

    @property
    def law(self) -> Law:
        return SLI

    @property
    def elbow_branch(self) -> Elbow:
        return Elbow.UP if self.elbow > 0 else Elbow.DOWN

def _two_links(n: int) -> None:
    if n != 2:  # (one link has no elbow to invert; more need an IK the law does not have)
        raise ValueError(f"the sli law is built for two links (its joint-space reference is "
                         f"the closed-form inverse kinematics); the arm has {n}")


def desired_joints(target, lengths, elbow) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q_d, q̇_d, q̈_d) [rad, rad/s, rad/s²] of the tracked signal [x_d, y_d, ẋ_d, ẏ_d]
    (ẍ_d = 0) for link lengths (l_1, l_2) and the branch ``elbow`` (±1), numerically."""
    out = _desired_function()(np.asarray(target, dtype=float), np.asarray(lengths, dtype=float),
                              float(elbow))
    return tuple(np.asarray(o, dtype=float).ravel() for o in out)


@lru_cache(maxsize=None)
def _desired_function() -> ca.Function:
    target, lengths, elbow = ca.SX.sym("target", 4), ca.SX.sym("l", 2), ca.SX.sym("elbow")
    return ca.Function("fj_sli_desired_joints", [target, lengths, elbow],
                       list(_desired(target, [lengths[0], lengths[1]], elbow)))


def _desired(target, lengths, elbow):
    """(q_d, q̇_d, q̈_d) of the tracked signal, symbolically: the closed-form inverse
    kinematics of the branch ``elbow``, q̇_d = J⁻¹ ẋ_d, q̈_d = −J⁻¹ J̇ q̇_d."""
    l1, l2 = lengths
    x, y = target[0], target[1]
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    # |sin q2| >= MIN_SIN_ELBOW always (the path check refuses paths that need less):
    # J(q_d) stays invertible even for a target out of reach (a kernel called with one)
    c_max = float(np.sqrt(1 - MIN_SIN_ELBOW ** 2))
    c2 = ca.fmin(ca.fmax(c2, -c_max), c_max)
    s2 = elbow * ca.sqrt(1 - c2 * c2)
    qd = ca.vertcat(ca.atan2(y, x) - ca.atan2(l2 * s2, l1 + l2 * c2), ca.atan2(s2, c2))
    q = ca.SX.sym("q", 2)
    w = ca.SX.sym("w", 2)
    Jq = jacobian(q, [l1, l2])
    Jdot_w = ca.mtimes(ca.jacobian(ca.mtimes(Jq, w), q), w)   # J̇(q, w) w
    J = ca.substitute(Jq, q, qd)
    dqd = ca.solve(J, ca.vertcat(target[2], target[3]))
    ddqd = ca.solve(J, -ca.substitute(Jdot_w, ca.vertcat(q, w), ca.vertcat(qd, dqd)))
    return qd, dqd, ddqd


def _wrap(angle):
    return ca.atan2(ca.sin(angle), ca.cos(angle))


def _expressions(s, theta, g) -> LawExpressions:
    _two_links(s.n_links)
    lam, kd, gamma, kv, elbow = (g[i] for i in range(len(SLI.settings)))
    lengths = ParameterLayout(2).split(s.p)["l"]
    qd, dqd, ddqd = _desired(s.target, lengths, elbow)
    e = _wrap(s.q - qd)
    de = s.dq - dqd
    sliding = de + lam * e
    v, a = dqd - lam * e, ddqd - lam * de
    names = standard_names(2)
    Y = regressor_function(2, s.gravity)(s.q, s.dq, v, a, s.p)
    Yb = Y[:, [names.index(n) for n in SLI_BASE]]
    tau = ca.mtimes(Yb, theta) - kd * sliding + fast_term(s, kv)
    return LawExpressions(tau, sliding, -gamma * ca.mtimes(Yb.T, sliding))


def _initial(settings: SliSettings, params) -> np.ndarray:
    """θ̂(0): the stated prior."""
    if settings.prior is not None:
        return np.asarray(settings.prior, dtype=float)
    _two_links(params.n_links)
    theta, _ = base_parameters(params, base_structure(2, True))
    return settings.prior_fraction * theta


def singularity_margin(path, lengths, samples_per_second: float = 20.0):
    """(min |sin q_2| along the path's command, the time it is reached) for two links."""
    t = np.linspace(0.0, path.duration, max(2, int(path.duration * samples_per_second)) + 1)
    t = np.unique(np.concatenate([t, path.breakpoints]))
    pts = path.command(t)[:, :2]
    l1, l2 = lengths
    c2 = (np.sum(pts ** 2, axis=1) - l1 ** 2 - l2 ** 2) / (2 * l1 * l2)
    sin2 = np.sqrt(np.clip(1 - c2 ** 2, 0.0, None))
    sin2[np.abs(c2) > 1] = 0.0
    i = int(np.argmin(sin2))
    return float(sin2[i]), float(t[i])


def _check(settings: SliSettings, model, path, x0) -> None:
    """The law can follow this path on this arm from this start: two links, the desired
    path away from the singular (stretched or folded) elbow, the arm starting on the
    elbow branch of the law."""
    _two_links(model.n_links)
    lengths = tuple(link.length for link in model.params.links)
    margin, t = singularity_margin(path, lengths)
    if margin < MIN_SIN_ELBOW:
        point = path.command(t)[:2]
        raise ValueError(f"the sli law cannot follow this path: at t = {t:.2f} s the point "
                         f"({point[0]:.3f}, {point[1]:.3f}) m has |sin q2| = {margin:.3f} "
                         f"< {MIN_SIN_ELBOW} (the elbow stretched or folded; allowed: the "
                         "path inside the annulus where J(q_d) is invertible)")
    if np.sign(np.sin(x0[1])) != settings.elbow:
        raise ValueError(f"SliSettings.elbow = {settings.elbow:g} ({settings.elbow_branch.value}) "
                         f"but the arm starts on the other branch (q2 = {x0[1]:.3f} rad); "
                         "allowed: the elbow the run starts with")


def _hint(gains: SliSettings, reason: str) -> str | None:
    if gains.kv == 0:
        return "no joint damping (K_v = 0): the elastic modes of the joints are undamped"
    return ("the slow loop too fast for the joint stiffness, or the adaptation too fast "
            "(lower Lambda, K_D or Gamma)")


#: packed settings g, with their ranges (read from the declarations)
SLI_SETTINGS = tuple((s.name, s.range) for s in declared_settings(SliSettings))

SLI = register(Law(
    name="sli", title="Slotine-Li adaptive composite law", state=SLI_STATE, monitor=("s1", "s2"),
    expressions=_expressions, settings_type=SliSettings, divergence_hint=_hint,
    monitor_units=("rad/s", "rad/s"), state_units=_STATE_UNITS,
    link_counts=(2,), initial=_initial, check=_check,
    double_only="its float kernels lose up to three digits where J(q_d) is ill-conditioned "
                "(1.2e-3 relative at random inputs; the other laws stay below 2e-4)"))
