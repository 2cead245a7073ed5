"""Stability analysis of the composite laws (paper Section V, made numerical).

The paper's Lyapunov argument (eqs. 51–85) bounds the slow subsystem under assumptions
(ASP, a slow rigid model) that a flexible arm with adaptive gains need not satisfy. This
module checks stability directly, on the full flexible model, by linearization:

* ``linearize``: the plant under the transpose-Jacobian composite law with its gains
  frozen at K_e = [K_p11, K_p22, K_d11, K_d22] (eqs. 39, 44; constant for the
  nonadaptive law, the adapted K_pe + K_Ie for MSAC), at a plant state x and a tracked
  signal y_m. CasADi jacobians of the closed-loop right-hand side give

      δẋ = A δx + B δy_m,   δy_p = C δx + D δy_m      (x = [q, q̇, q_m, q̇_m]),

  with ``to_control()`` turning it into a python-control ``StateSpace`` (extra
  ``control``).
* ``stability_map``: the spectral abscissa max Re λ(A) of the constant-gain loop over a
  (K_p, K_d) grid, at rest in a set of configurations (the worst of them; e.g. along the
  square, ``sim.trajectory.path_configurations``): where the law is stable as a
  constant-gain law.
* ``spectral_abscissa_along``: the frozen-gain abscissa along a run (the gains of the run
  at t, at rest in its configuration at t): positive where the adapted gains have left
  the stable region.
* ``kd_limit``, ``msac_integral_bound``: the upper edge of the stable K_d interval, and
  from it the bounds of the MSAC projection (``MsacSettings.kd_integral_max``) for a set of
  design plants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..core.choices import Choice
from ..core.kinematics import kinematics_functions
from ..core.linearization import Linearization
from ..core.mapping import evaluate_columns, mapped
from ..core.models import Model, SymbolicModel
from .composite import (GAIN_NAMES, controller_symbols, saturated, tracking_error,
                        transpose_jacobian_torque)
from .nonadaptive import NONADAPTIVE_SETTINGS
from .presets import GRAVITY_COMPENSATION, NULL_SPACE_DAMPING, PAPER_KV

__all__ = ["Linearization", "linearize", "StabilityMap", "stability_map", "FrozenGains",
           "spectral_abscissa_along", "kd_limit", "msac_integral_bound",
           "frozen_gain_jacobians", "rest_states", "STABILITY_TOLERANCE", "sliding_friction",
           "friction_assumption", "MAX_GRID_POINTS", "MAX_GAIN", "FrictionLinearization"]

#: an eigenvalue with real part above this [1/s] counts as unstable (a rigid-body mode
#: without position feedback sits at 0 up to rounding)
STABILITY_TOLERANCE = 1e-7
#: the ranges of the gains the analysis holds fixed, K_v, K_n, G_c (the laws' own)
FIXED_GAIN_RANGES = {"kv": dict(NONADAPTIVE_SETTINGS)["kv"], "kn": dict(NONADAPTIVE_SETTINGS)["kn"],
                     "gc": dict(NONADAPTIVE_SETTINGS)["gravity_compensation"]}


@lru_cache(maxsize=None)
def frozen_gain_jacobians(model: SymbolicModel) -> ca.Function:
    """``fj_<kind>_frozen_gain_jacobians(x, target, ke, w, p) -> (A, B, C, xdot)``: the
    plant under τ = Jᵀ(K_p e_pos + K_d e_vel) + K_v(q̇ − q̇_m) (+ the null-space and gravity
    terms of ``composite``) with diagonal frozen gains ke = [K_p11, K_p22, K_d11, K_d22]
    and w = [K_v, K_n, G_c], linearized in x and in the tracked signal."""
    if not model.kind.flexible:
        raise ValueError("the composite laws need a flexible-joint model (linear or "
                         "nonlinear); the rigid model has no motor states")
    n = model.n_links
    s = controller_symbols(n, model.features.gravity, model.features.torque_limits)
    ke, w = ca.SX.sym("ke", 4), ca.SX.sym("w", 3)
    e, J = tracking_error(s)
    tau = saturated(s, transpose_jacobian_torque(s, e, J, ke, w[0], w[1], w[2]))
    xdot = model.functions["forward_dynamics"](s.x, tau, s.p)
    y_p = kinematics_functions(n)["fj_task_output"](s.q, s.dq, s.p)
    return ca.Function(f"fj_{model.kind.value}_frozen_gain_jacobians",
                       [s.x, s.target, ke, w, s.p],
                       [ca.jacobian(xdot, s.x), ca.jacobian(xdot, s.target),
                        ca.jacobian(y_p, s.x), xdot],
                       ["x", "target", "ke", "w", "p"], ["A", "B", "C", "xdot"],
                       {"cse": True})


def _gains_vector(ke) -> np.ndarray:
    ke = np.asarray(ke, dtype=float).ravel()
    if ke.shape != (4,) or not np.all(np.isfinite(ke)):
        raise ValueError(f"ke = {ke.tolist()}: expected 4 finite gains {list(GAIN_NAMES)}")
    return ke


def linearize(model: Model, x, target, ke, kv: float = PAPER_KV, *,
              kn: float = NULL_SPACE_DAMPING,
              gc: float = GRAVITY_COMPENSATION) -> Linearization:
    """The plant under the composite law with gains frozen at ``ke``, linearized at plant
    state ``x`` and tracked signal ``target`` = [x, y, ẋ, ẏ]; inputs: the tracked
    signal; outputs: y_p (eq. 48). ``kn``, ``gc``: the null-space damping (n > 2) and
    the compensated fraction of gravity (an arm under gravity) of ``composite``.

    Parameters
    ----------
    model : Model
        A flexible planar model.
    x : array_like
        The plant state of the operating point.
    target : array_like
        The tracked signal there, [x, y, ẋ, ẏ].
    ke : array_like
        The frozen gains [K_p11, K_p22, K_d11, K_d22] (eq. 41).
    kv : float, optional
        K_v [N·m·s/rad] (default 35).
    kn : float, optional
        Null-space damping (n > 2).
    gc : float, optional
        G_c ∈ [0, 1].

    Returns
    -------
    Linearization
        A, B, C, D, the poles and ``spectral_abscissa``; ``to_control()`` gives a
        python-control ``StateSpace``.

    Examples
    --------
    At rest on the square's first corner under the paper's nonadaptive gains:

    >>> from fjmodel import build_model
    >>> from fjmodel.core.kinematics import inverse_kinematics
    >>> m = build_model("linear")
    >>> q = inverse_kinematics((6.3, -6.3), (4.5, 4.5), "up")
    >>> X, T = rest_states(m, q[None, :])
    >>> lin = linearize(m, X[:, 0], T[:, 0], [7, 7, 10, 10])
    >>> lin.A.shape, lin.spectral_abscissa < 0
    ((8, 8), True)
    """
    lay = model.state
    x = np.asarray(x, dtype=float).ravel()
    target = np.asarray(target, dtype=float).ravel()
    if x.shape != (lay.size,) or not np.all(np.isfinite(x)):
        raise ValueError(f"x has shape {x.shape}; expected ({lay.size},) finite values "
                         f"{lay.names}")
    if target.shape != (4,) or not np.all(np.isfinite(target)):
        raise ValueError(f"target has shape {target.shape}; expected (4,) finite values "
                         "[x, y, xdot, ydot]")
    A, B, C, _ = frozen_gain_jacobians(model.symbolic)(x, target, _gains_vector(ke),
                                                        _fixed(kv, kn, gc), model.p)
    names = ("x", "y", "xdot", "ydot")
    return Linearization(np.asarray(A), np.asarray(B), np.asarray(C), np.zeros((4, 4)),
                         tuple(lay.names), tuple(f"{v}_target" for v in names),
                         tuple(f"{v}_p" for v in names))


def _batched_abscissa(model: Model, X: np.ndarray, T: np.ndarray, KE: np.ndarray,
                      w: np.ndarray) -> np.ndarray:
    """max Re λ(A) for each column of (X, T, KE), fixed gains w = [K_v, K_n, G_c]."""
    n = X.shape[1]
    f = frozen_gain_jacobians(model.symbolic)
    A = evaluate_columns(f, n, X, T, KE, w, model.p)[0]
    nx = X.shape[0]
    stack = A.reshape(nx, n, nx).transpose(1, 0, 2)        # (n, nx, nx): columns side by side
    return np.linalg.eigvals(stack).real.max(axis=1)


def rest_states(model: Model, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Plant states at rest in the configurations ``q`` (N × n): q̇ = q̇_m = 0 and the
    motor angles that hold the links against gravity (``Model.rest_state``; q_m = q
    without gravity), and the tracked signal that makes the error zero there (y_p, zero
    velocity): columns (4n, N) and (4, N)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    N, n = q.shape
    X = np.column_stack([model.rest_state(qi) for qi in q])
    kin = mapped(kinematics_functions(n)["fj_task_output"], N)
    T = np.asarray(kin(q.T, np.zeros((n, N)), np.tile(model.p[:, None], (1, N))))
    return X, T


def _configurations(model: Model, q) -> np.ndarray:
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.ndim != 2 or q.shape[1] != model.n_links or q.shape[0] == 0 or \
            not np.all(np.isfinite(q)):
        raise ValueError(f"configurations: expected a (N, {model.n_links}) array of finite "
                         f"link angles [rad], N >= 1; got shape {q.shape}")
    return q


def _worst_abscissa(model: Model, q: np.ndarray, KE: np.ndarray, w: np.ndarray) -> np.ndarray:
    """For each gain column of KE (4, g): the largest abscissa over the configurations q."""
    X, T = rest_states(model, q)
    m, g = X.shape[1], KE.shape[1]
    a = _batched_abscissa(model, np.repeat(X, g, axis=1), np.repeat(T, g, axis=1),
                          np.tile(KE, (1, m)), w)
    return a.reshape(m, g).max(axis=0)


#: the largest (K_p, K_d) grid a map evaluates (a 500 x 500 grid takes ~10 s on one core)
MAX_GRID_POINTS = 250_000
#: the largest gain a map takes (the laws' gains are capped there too)
MAX_GAIN = 1e6


def _grid(name: str, values) -> np.ndarray:
    v = np.asarray(values, dtype=float).ravel()
    if v.size == 0:
        raise ValueError(f"{name} is empty: give at least one gain value")
    if not np.all(np.isfinite(v)) or v.min() < 0 or v.max() > MAX_GAIN:
        shown = v.tolist() if v.size <= 6 else f"[{v.min():g} ... {v.max():g}]"
        raise ValueError(f"{name} = {shown}: allowed range [0, {MAX_GAIN:g}]")
    return np.unique(v)


class FrictionLinearization(Choice):
    """Where a map linearizes an arm's friction: ``WORST`` of the two (the default),
    ``AT_REST`` (its slope at zero speed, the steepest: a Coulomb friction's stick) or
    ``SLIDING`` (its viscous part γ6 only: while sliding fast)."""

    WORST = "worst"
    AT_REST = "at_rest"
    SLIDING = "sliding"
    label = classmethod(lambda cls: "friction")


def _plants(model: Model, friction) -> list[Model]:
    """The plant(s) a map linearizes for the friction option."""
    friction = FrictionLinearization.parse(friction)
    if not friction_assumption(model) or friction is FrictionLinearization.AT_REST:
        return [model]
    sliding = Model(model.symbolic, sliding_friction(model.params), check_definite=False)
    return [sliding] if friction is FrictionLinearization.SLIDING else [model, sliding]


def sliding_friction(params):
    """The arm with every friction (link and motor) reduced to its viscous part γ6: what
    the friction's linearization gives while sliding fast, where the Coulomb and Stribeck
    terms are flat (at rest they linearize to their steepest slope instead)."""
    import dataclasses

    def viscous(f):
        return type(f)(0.0, 0.0, 0.0, 0.0, 0.0, f.gamma6)
    return dataclasses.replace(params, friction=tuple(viscous(f) for f in params.friction),
                               motor_friction=tuple(viscous(f) for f in params.motor_friction))


def _slopes(f, v=np.linspace(0.0, 50.0, 20001)) -> tuple[float, float]:
    """(slope at rest, smallest slope over 0 ≤ v ≤ 50 rad/s) of a Makkar friction."""
    def sech2(a):
        return 1.0 / np.cosh(np.clip(a, -350, 350)) ** 2
    d = (f.gamma1 * (f.gamma2 * sech2(f.gamma2 * v) - f.gamma3 * sech2(f.gamma3 * v))
         + f.gamma4 * f.gamma5 * sech2(f.gamma5 * v) + f.gamma6)
    return float(d[0]), float(d.min())


def friction_assumption(model: Model, friction=FrictionLinearization.WORST) -> str:
    """What friction the maps' linearization assumes, in words (empty without any)."""
    p = model.params
    carried = [] if model.symbolic.friction.is_zero() else [("link", f) for f in p.friction]
    if model.symbolic.features.motor_friction:
        carried += [("motor", f) for f in p.motor_friction]
    carried = [(w, f) for w, f in carried if f.gammas[:5] != (0,) * 5]   # beyond viscous
    if not carried:
        return ""
    rest = ", ".join(f"{w} {_slopes(f)[0]:.4g}" for w, f in carried)
    dips = [(w, _slopes(f)[1]) for w, f in carried if _slopes(f)[1] < f.gamma6 - 1e-12]
    friction = FrictionLinearization.parse(friction)
    at_rest = f"at rest (its slope there, the steepest: {rest} N·m·s/rad)"
    text = {FrictionLinearization.WORST: "friction linearized twice, the map keeping the "
            f"worse: {at_rest} and sliding (its viscous part γ6 only)",
            FrictionLinearization.AT_REST: f"friction linearized {at_rest}, as if stuck",
            FrictionLinearization.SLIDING: "friction linearized sliding (its viscous part "
            "γ6 only)"}[friction]
    if dips:
        text += "; the Stribeck dip below γ6 (" + ", ".join(
            f"{w} slope down to {d:.4g}" for w, d in dips) + ") is in neither"
    return text


@dataclass(frozen=True)
class StabilityMap:
    """Spectral abscissa [1/s] of the constant-gain loop, ``abscissa[i, j]`` at
    K_p = ``kp[i]``, K_d = ``kd[j]``, the worst over the configurations sampled (and,
    for an arm with friction, over its two linearizations: ``friction`` says)."""

    kp: np.ndarray
    kd: np.ndarray
    kv: float
    abscissa: np.ndarray
    label: str = ""
    friction: str = ""

    @property
    def stable(self) -> np.ndarray:
        return self.abscissa < STABILITY_TOLERANCE

    def kd_limit(self, kp: float) -> float:
        """The upper edge of the first stable K_d interval of the grid, at the grid K_p
        nearest ``kp`` (``kd_limit()`` bisects it precisely); nan when none is stable."""
        i = int(np.argmin(np.abs(self.kp - kp)))
        ok = self.stable[i]
        if not ok.any():
            return math.nan
        j = int(np.argmax(ok))
        while j + 1 < len(ok) and ok[j + 1]:
            j += 1
        return float(self.kd[j])


def _fixed(kv, kn, gc) -> np.ndarray:
    """w = [K_v, K_n, G_c], checked against the laws' ranges."""
    return np.array([FIXED_GAIN_RANGES[name].check("analysis", name, v)
                     for name, v in (("kv", kv), ("kn", kn), ("gc", gc))])


def stability_map(model: Model, kp, kd, configurations, kv: float = PAPER_KV,
                  label: str = "", *, kn: float = NULL_SPACE_DAMPING,
                  gc: float = GRAVITY_COMPENSATION,
                  friction: FrictionLinearization | str = FrictionLinearization.WORST
                  ) -> StabilityMap:
    """Worst spectral abscissa of the constant-gain composite law over the (K_p, K_d) grid,
    at rest in each of ``configurations`` (N × n link angles); an arm's friction
    linearized as ``friction`` says (``FrictionLinearization``, the worse of at rest and
    sliding by default)."""
    kp, kd = _grid("kp", kp), _grid("kd", kd)
    if kp.size * kd.size > MAX_GRID_POINTS:
        raise ValueError(f"the grid has {kp.size} x {kd.size} = {kp.size * kd.size:,} points; "
                         f"allowed up to {MAX_GRID_POINTS:,} (coarsen --kp or --kd)")
    w = _fixed(kv, kn, gc)
    q = _configurations(model, configurations)
    P, D = np.meshgrid(kp, kd, indexing="ij")
    KE = np.vstack([P.ravel(), P.ravel(), D.ravel(), D.ravel()])
    worst = np.max([_worst_abscissa(m, q, KE, w) for m in _plants(model, friction)], axis=0)
    return StabilityMap(kp, kd, float(w[0]), worst.reshape(P.shape), label,
                        friction_assumption(model, friction))


class FrozenGains(Choice):
    """Which gains ``spectral_abscissa_along`` freezes: ``INTEGRAL``, the MSAC integral
    gains K_Ie (the adaptation's memory, what the arm keeps between corners), or
    ``TOTAL``, K_e = K_pe + K_Ie (with the error-driven spikes at the corners)."""

    INTEGRAL = "integral"
    TOTAL = "total"
    label = classmethod(lambda cls: "frozen gains")


def spectral_abscissa_along(model: Model, result, kv: float | None = None, every: float = 0.5,
                            gains: FrozenGains | str = FrozenGains.INTEGRAL
                            ) -> tuple[np.ndarray, np.ndarray]:
    """(t, max Re λ) every ``every`` s of a run, and at its last sample: the constant-gain
    loop with the gains the run has at t, at rest in the configuration it has at t.
    Positive: the gains the adaptation has built no longer stabilize the arm there.
    ``kv`` defaults to the run's own (its K_n and G_c are the run's)."""
    if not (every > 0 and math.isfinite(every)):
        raise ValueError(f"every = {every}: allowed range (0, inf) s")
    which = FrozenGains.parse(gains)
    law = result.law
    if law.composite is None:
        raise ValueError(f"the frozen-gain analysis freezes the composite law's K_e; law "
                         f"{law.name!r} reports none")
    idx = np.searchsorted(result.t, np.arange(0.0, result.t[-1] + 1e-9, every))
    idx = np.unique(np.append(idx[idx < len(result.t)], len(result.t) - 1))   # and the last
    if which is FrozenGains.INTEGRAL and law.composite.integral_gains is not None:
        ke = law.composite.integral_gains(result.law_state[idx])
    else:
        ke = result.monitor[idx]
    X, T = rest_states(model, result.x[idx, :model.n_links])
    own = {name: float(v) for name, v in zip(law.settings, result.settings.pack())}
    w = _fixed(own.get("kv", PAPER_KV) if kv is None else kv,
               own.get("kn", NULL_SPACE_DAMPING),
               own.get("gravity_compensation", GRAVITY_COMPENSATION))
    return result.t[idx], _batched_abscissa(model, X, T, ke.T, w)


#: K_d values per batch of kd_limit's scan (401 values over [0, kd_max])
KD_SCAN_CHUNK = 25


def kd_limit(model: Model, kp: float, configurations, kv: float = PAPER_KV,
             kd_max: float = 200.0, tol: float = 1e-3, *, kn: float = NULL_SPACE_DAMPING,
             gc: float = GRAVITY_COMPENSATION,
             friction: FrictionLinearization | str = FrictionLinearization.WORST) -> float:
    """The upper edge of the stable K_d interval at K_p = ``kp`` [N·s/m]: the constant-gain
    loop is stable, at rest in every one of ``configurations`` (and for an arm with
    friction, in both of its linearizations: ``friction_assumption``), for K_d just below
    it and not just above it (a coarse scan, then bisection to ``tol``). nan if no K_d up
    to ``kd_max`` is stable."""
    if not (math.isfinite(kp) and kp >= 0):
        raise ValueError(f"kp = {kp}: allowed range [0, inf) N/m")
    w = _fixed(kv, kn, gc)
    q = _configurations(model, configurations)
    plants = _plants(model, friction)

    def stable(kd_values) -> np.ndarray:
        kd_values = np.atleast_1d(kd_values)
        KE = np.vstack([np.full_like(kd_values, kp), np.full_like(kd_values, kp),
                        kd_values, kd_values])
        return np.all([_worst_abscissa(m, q, KE, w) < STABILITY_TOLERANCE for m in plants],
                      axis=0)

    scan = np.linspace(0.0, kd_max, 401)
    # the scan in chunks, in order, until it has passed the first stable K_d and the first
    # unstable one after it, where the bisection starts: each point's verdict is its own
    # (the same numbers in any batch), so these are the whole scan's, at a fraction of it
    ok = np.zeros(0, dtype=bool)
    for start in range(0, len(scan), KD_SCAN_CHUNK):
        ok = np.append(ok, stable(scan[start:start + KD_SCAN_CHUNK]))
        if ok.any() and not ok[int(np.argmax(ok)):].all():
            break
    if not ok.any():
        return math.nan
    j = int(np.argmax(ok))
    while j + 1 < len(ok) and ok[j + 1]:
        j += 1
    if j + 1 == len(ok):
        return kd_max
    lo, hi = scan[j], scan[j + 1]
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid)[0] else (lo, mid)
    return float(lo)


def msac_integral_bound(models: list[Model], configurations, kp_bound: float = 10.0,
                        margin: float = 0.8, kv: float = PAPER_KV, *,
                        kn: float = NULL_SPACE_DAMPING,
                        gc: float = GRAVITY_COMPENSATION) -> tuple[float, float]:
    """Bounds (K̄_Ip, K̄_Id) for the MSAC projection (``MsacSettings.kp_integral_max``,
    ``kd_integral_max``), from the constant-gain stability map of the design plants.

    Between the corners the errors vanish, K_pe ≈ 0, and MSAC is the constant-gain law
    with K_e = K_Ie. It stays stable while K_Ie stays in the stable region of the map;
    the long runs leave it by the top: the derivative gains creep up (σ_d forgets slowly)
    through the upper edge K_d,max(K_p). The bound keeps K_Ie in the box
    [0, K̄_Ip] × [0, K̄_Id] with K̄_Id = ``margin`` · min over the plants and over
    K_p ∈ [K̄_Ip/4, K̄_Ip] of K_d,max(K_p), so the box's top stays inside every design
    plant's stable region. ``kp_bound`` is the designer's choice of K̄_Ip; the
    ``configurations`` (N × n) are where the arm will work.
    """
    if not models:
        raise ValueError("msac_integral_bound needs at least one design plant")
    if not (math.isfinite(kp_bound) and kp_bound > 0):
        raise ValueError(f"kp_bound = {kp_bound}: allowed range (0, inf) N/m")
    if not (0 < margin <= 1):
        raise ValueError(f"margin = {margin}: allowed range (0, 1]")
    limits = [kd_limit(m, kp, configurations, kv, kn=kn, gc=gc) for m in models
              for kp in np.linspace(kp_bound / 4, kp_bound, 4)]
    if any(math.isnan(v) for v in limits):
        raise ValueError(f"no stable K_d at some K_p in [{kp_bound / 4:g}, {kp_bound:g}] "
                         "for one of the design plants: lower kp_bound")
    return float(kp_bound), float(margin * min(limits))
