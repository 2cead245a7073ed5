"""Closed-loop simulation of the scenarios of Section VI.

``simulate(model, path, settings, reference)`` integrates plant + reference model +
controller (+ MSAC gains) as one ODE (``closed_loop.py``), segment by segment: the
integrator restarts at every breakpoint of the path, where the commanded velocity jumps,
so the jumps are never smeared. The integrators:

* ``compiled`` (what ``auto``, the default, picks where a C compiler is found): the closed
  loop generated to C and cached on disk (``sim.compiled``), Dormand–Prince 5(4) with dense
  output in one C call, every output in another; tolerances ``rtol``/``atol``;
* ``cvodes`` (``auto`` without a compiler): CasADi's CVODES, BDF, over CasADi's virtual
  machine;
* ``rk4``: classic fixed-step Runge–Kutta, the step fitted to each segment
  (h ≤ ``rk4_step``), run as one CasADi ``mapaccum`` per segment; the C export replays it.

A run that diverges (non-finite state, a rate, torsion, tracking error or gain past its
bound, or an integrator failure) raises ``SimulationDiverged`` with the time, the state
and the likely cause: never a result with NaN in it.
"""

from __future__ import annotations

import dataclasses
import math
import re
import warnings
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..control import presets
from ..control.closed_loop import ClosedLoop, closed_loop
from ..control.law import Law, LawSettings
from ..control.limits import DivergenceBounds, OperatingLimits
from ..control.reference import reference_initial_state
from ..control.settings import ReferenceSettings, tolerances
from ..core.choices import Choice, Range, vector
from ..core.kinematics import Elbow, inverse_kinematics
from ..core.mapping import evaluate_columns
from ..core.models import Model
from .compiled import compiled_loop, compiler, unavailable_reason
from .diverged import SimulationDiverged
from .trajectory import Trajectory, check_workspace

__all__ = ["Integrator", "DivergenceBounds", "SimulationDiverged", "SimResult", "simulate",
           "initial_state", "closed_loop_initial_state", "closed_loop_state", "fixed_steps",
           "substep", "SAMPLE_SLACK"]

#: relative slack of the fixed-step and sampling rules (a step count of 15 s / 1 ms is
#: 15000, not 15001): the one place the rule's tolerance lives (the C harness is given
#: the step counts Python computes with it)
SAMPLE_SLACK = 1e-9


class Integrator(Choice):
    AUTO = "auto"
    COMPILED = "compiled"
    CVODES = "cvodes"
    RK4 = "rk4"
    label = classmethod(lambda cls: "integrator")


#: what one run may cost: output samples, fixed steps, bytes of samples kept
MAX_SAMPLES = 5_000_000
MAX_RK4_STEPS = 20_000_000
MAX_SAMPLE_BYTES = 2 * 1024**3
_STEP = Range(0, 10.0, low_open=True, unit="s")
_HORIZON = Range(0, 1e6, low_open=True, unit="s")


def _plan(model: Model, path: Trajectory, law: Law, t_end: float, dt_out: float,
          integrator: "Integrator", rk4_step: float) -> None:
    """Refuse, before any work, a run whose cost is beyond the stated limits."""
    samples = t_end / dt_out + len(path.segments) + 1
    width = model.state.size + 4 + len(law.state) + 2 * model.n_links + len(law.monitor) + 12
    if samples > MAX_SAMPLES or samples * width * 8 > MAX_SAMPLE_BYTES:
        raise ValueError(f"t_end / dt_out = {t_end:g} s / {dt_out:g} s asks for {samples:.3g} "
                         f"samples; allowed up to {MAX_SAMPLES:.0e} samples and "
                         f"{MAX_SAMPLE_BYTES / 1024**3:g} GiB: raise dt_out or shorten the run")
    if integrator is Integrator.RK4 and t_end / rk4_step > MAX_RK4_STEPS:
        raise ValueError(f"t_end / rk4_step = {t_end:g} s / {rk4_step:g} s asks for "
                         f"{t_end / rk4_step:.3g} RK4 steps; allowed up to {MAX_RK4_STEPS:.0e}:"
                         " raise rk4_step or shorten the run")


@dataclass
class SimResult:
    """Sampled closed-loop run. Arrays have one row per output time ``t``.

    x: plant state [q, q̇, q_m, q̇_m]; tau: motor torques [N·m]; monitor: the law's reported
    signals (``law.monitor``; for the composite laws K_e = [K_p11, K_p22, K_d11, K_d22],
    eq. 41, constant for the nonadaptive law); law_state: the law's state z (the MSAC
    integral gains k_I; None for a static law); reference: the reference-model state x_m
    (eq. 49); desired: u_m; end_effector: y_p = [x, y, ẋ, ẏ] (eq. 48); target: what the
    law compared y_p with. The settings the run used are its last fields.

    Attributes
    ----------
    t : numpy.ndarray
        The output times [s].
    x, tau, monitor, reference, desired, end_effector, target : numpy.ndarray
        One row per time (above).
    law_state : numpy.ndarray or None
        The law's state.
    path : Trajectory
        The commanded path.
    law, settings : Law, LawSettings
        The law and its settings.
    reference_settings : ReferenceSettings
        The reference model.
    model : Model
        The plant.
    elbow : Elbow
        The inverse kinematics' branch of the start.
    integrator : Integrator
        The integrator used.
    rk4_step : float or None
        The ``rk4`` integrator's step [s].
    notes : tuple of str
        What the run chose that its caller did not ask for.
    """

    t: np.ndarray
    x: np.ndarray
    tau: np.ndarray
    monitor: np.ndarray
    reference: np.ndarray
    desired: np.ndarray
    end_effector: np.ndarray
    target: np.ndarray
    law_state: np.ndarray | None
    path: Trajectory
    law: Law
    settings: LawSettings
    reference_settings: ReferenceSettings
    model: Model
    elbow: Elbow
    integrator: Integrator
    #: the step the ``rk4`` integrator took [s] (None for the adaptive ones)
    rk4_step: float | None = None
    #: what the run chose that its caller did not ask for, one line each
    notes: tuple = ()

    @property
    def corner_times(self) -> np.ndarray:
        return self.path.corner_times

    @property
    def gains(self) -> np.ndarray:
        """``monitor``, its name before 0.3 (one release: a DeprecationWarning)."""
        import warnings
        warnings.warn("SimResult.gains is now SimResult.monitor (the law's reported "
                      "signals, K_e for the composite laws)", DeprecationWarning, stacklevel=2)
        return self.monitor

    def head(self, n: int) -> "SimResult":
        """The first ``n`` samples.

        Parameters
        ----------
        n : int
            How many.

        Returns
        -------
        SimResult
        """
        cut = {f.name: getattr(self, f.name)[:n] for f in dataclasses.fields(self)
               if isinstance(getattr(self, f.name), np.ndarray)}
        return dataclasses.replace(self, **cut)


def initial_state(model: Model, path: Trajectory, elbow: Elbow | str, initial=None) -> np.ndarray:
    """The plant's x(0).

    ``initial`` None: at rest on the path's first point, its link angles by inverse
    kinematics (the branch ``elbow``; ``core.kinematics.inverse_kinematics``, the
    equal-bend solution for n > 2); n numbers: at rest with those link angles [rad]; in
    both cases the motor angles hold the links against gravity (``Model.rest_state``;
    q_m = q without gravity). 4n numbers: the whole state [q, q̇, q_m, q̇_m], as given."""
    n = model.n_links
    if initial is None:
        lengths = tuple(link.length for link in model.params.links)
        return model.rest_state(inverse_kinematics(path.start()[:2], lengths,
                                                   Elbow.parse(elbow)))
    size = np.size(initial) if not isinstance(initial, (str, bytes)) else 0
    if size == model.state.size:
        return vector(initial, model.state.size, f"initial (the state {model.state.names})")
    if size != n:
        raise ValueError(f"initial: expected {n} link angles [rad] or the {model.state.size} "
                         f"entries of the state {model.state.names}; got {initial!r}")
    q = vector(initial, n, "initial (link angles [rad])")
    limit = OperatingLimits().max_angle
    if np.abs(q).max() > limit:
        raise ValueError(f"initial: link angle {np.abs(q).max():g} rad is out of range; allowed "
                         f"range [-{limit:g}, {limit:g}] rad")
    return model.rest_state(q)


def closed_loop_initial_state(model: Model, path: Trajectory, settings: LawSettings,
                              reference: ReferenceSettings, elbow: Elbow | str,
                              initial=None) -> np.ndarray:
    """X(0) = [x(0), x_m(0), z(0)] (``ClosedLoopLayout`` order; x(0): ``initial_state``)."""
    return closed_loop_state(initial_state(model, path, elbow, initial), model, path, settings,
                             reference)


def closed_loop_state(x0: np.ndarray, model: Model, path: Trajectory, settings: LawSettings,
                      reference: ReferenceSettings) -> np.ndarray:
    """X(0) of the plant's state ``x0``: [x0, x_m(0), z(0)] (the reference model at the
    path's start, the law's own initial state)."""
    return np.concatenate([x0, reference_initial_state(reference, path.start()),
                           settings.law.initial_state(settings, model.params)])


def substep(h: float, h_max: float) -> float:
    """``h``, or h / k with the fewest equal sub-steps k that bring it to ``h_max`` or
    below (a step rule's limit: ``sim.step_rule``)."""
    return h if h <= h_max else h / math.ceil(h / h_max - 1e-9)


def fixed_steps(duration: float, h_max: float) -> int:
    """Steps of a fixed-step integration of ``duration`` with steps of at most ``h_max``:
    ceil(duration / h_max) with a relative slack of ``SAMPLE_SLACK``."""
    return max(1, int(math.ceil(duration / h_max - SAMPLE_SLACK)))


def _context(model: Model, path: Trajectory, X0: np.ndarray, bounds: DivergenceBounds) -> dict:
    """What besides the gains may explain a divergence: the start's rates, the command's
    speed against the arm's reach, the stiffest joint mode."""
    n = model.n_links
    rates = np.abs(np.r_[X0[n:2 * n], X0[3 * n:4 * n]]).max()
    reach = sum(link.length for link in model.params.links)
    return {"start_rate": float(rates), "max_rate": bounds.max_rate,
            "speed": path.peak_speed, "reach": reach}


def _cause(law: Law, settings, reason: str, context: dict | None = None) -> str:
    c = context or {}
    if c.get("start_rate", 0.0) > 0.5 * c.get("max_rate", np.inf):
        return (f"the start: its rates reach {c['start_rate']:.3g} rad/s, near the "
                f"{c['max_rate']:g} rad/s bound before the law acts (initial=...)")
    if c.get("speed", 0.0) > 2.0 * c.get("reach", np.inf):
        return (f"the command: {c['speed']:.3g} m/s along the path, more than twice the arm's "
                f"reach ({c['reach']:.3g} m) per second, faster than the arm can follow")
    hint = law.divergence_hint(settings, reason) if law.divergence_hint else None
    if hint:
        return hint
    if "torsion" in reason or "rate" in reason:
        return ("joint vibration grew without bound: gains too high for the joint stiffness "
                "(or the joint damping too low)")
    return "tracking lost: the gains cannot hold the arm on the path"


class _Checker:
    def __init__(self, n: int, bounds: DivergenceBounds, law: Law, settings,
                 context: dict | None = None):
        self.n, self.bounds, self.law, self.settings = n, bounds, law, settings
        self.context = context

    def state_bounds(self, size: int) -> np.ndarray:
        """|X_i| bounds the compiled integrator checks at every accepted step: the rates'
        (q̇, q̇_m); the rest unbounded (checked at the samples)."""
        n, out = self.n, np.full(size, np.inf)
        out[n:2 * n] = out[3 * n:4 * n] = self.bounds.max_rate
        return out

    def torsion_pairs(self) -> np.ndarray:
        """The (q_m,i, q_i) column pairs of X whose difference is a torsion."""
        n = self.n
        return np.array([(2 * n + i, i) for i in range(n)])

    def cleared(self, X: np.ndarray, err: np.ndarray, ke: np.ndarray, loop=None) -> bool:
        """True when the whole run is inside its bounds (the usual case), in one pass per
        quantity: |X| per column (a NaN or an infinity anywhere shows in its column's
        peak), the torsions, the tracking error, the gains. ``loop``: a compiled loop, whose
        C takes the peaks of X in one pass (numpy's column passes over a sample-major X
        cost ten times as much)."""
        n, b = self.n, self.bounds
        if loop is not None:
            peak, torsion = loop.sample_peaks(X, self.torsion_pairs())
            torsion = torsion.max()
        else:                            # columns contiguous: each reduction one pass
            Xt = np.ascontiguousarray(X.T)
            peak = np.maximum(Xt.max(axis=1), -Xt.min(axis=1))
            torsion = np.abs(Xt[2 * n:3 * n] - Xt[:n]).max()
        return bool(np.isfinite(peak).all() and max(peak[n:2 * n].max(), peak[3 * n:4 * n].max())
                    <= b.max_rate and torsion <= b.max_torsion
                    and not err.max(initial=-np.inf) > b.max_error and not (
                        self.law.monitor_bound and ke.shape[1] and
                        np.abs(ke).max() > b.max_gain))

    def first_violation(self, t: np.ndarray, X: np.ndarray, err: np.ndarray,
                        ke: np.ndarray) -> tuple[int, str] | None:
        if self.cleared(X, err, ke):
            return None
        n, b = self.n, self.bounds
        x = X[:, :4 * n]
        rates = np.maximum(np.abs(x[:, n:2 * n]).max(axis=1), np.abs(x[:, 3 * n:]).max(axis=1))
        tests = [
            (~np.isfinite(X).all(axis=1), "non-finite state"),
            (rates > b.max_rate, f"a joint or motor rate exceeds {b.max_rate:g} rad/s"),
            (np.abs(x[:, 2 * n:3 * n] - x[:, :n]).max(axis=1) > b.max_torsion,
             f"a joint torsion exceeds {b.max_torsion:g} rad"),
            (err > b.max_error, f"the tracking error exceeds {b.max_error:g} m"),
        ]
        if self.law.monitor_bound and ke.shape[1]:
            tests.append((np.abs(ke).max(axis=1) > b.max_gain, f"a gain exceeds {b.max_gain:g}"))
        hits = [(int(np.argmax(bad)), why) for bad, why in tests if bad.any()]
        return min(hits) if hits else None

    def error(self, t, X, i, why, partial=None) -> SimulationDiverged:
        return SimulationDiverged(float(t[i]), X[i], why,
                                  _cause(self.law, self.settings, why, self.context), partial)


@lru_cache(maxsize=64)
def _cvodes(cl: ClosedLoop, grid: tuple, rtol: float, atol: float) -> ca.Function:
    X, s, c, P = (ca.SX.sym(n, cl.ode.size1_in(i)) for i, n in enumerate("XscP"))
    dae = {"x": X, "t": s, "p": ca.vertcat(c, P), "ode": cl.ode(X, s, c, P)}
    return ca.integrator("fj_closed_loop", "cvodes", dae, 0.0, list(grid),
                         {"abstol": atol, "reltol": rtol, "max_num_steps": 20000,
                          "regularity_check": True, "disable_internal_warnings": True})




#: steps per CasADi mapaccum call: building one costs time in proportion to its length,
#: so a long segment runs as calls of this many steps (a few ms to build, cached)
RK4_CHUNK = 1000


@lru_cache(maxsize=64)
def _rk4(cl: ClosedLoop, n_steps: int) -> ca.Function:
    Z = ca.SX.sym("Z", cl.layout.size + 1)
    c, P, h = ca.SX.sym("c", cl.layout.n_segment), ca.SX.sym("P", cl.n_params), ca.SX.sym("h")
    X1, s1 = cl.rk4_step(Z[:-1], Z[-1], c, P, h)
    step = ca.Function("fj_rk4_step_aug", [Z, ca.vertcat(c, P, h)], [ca.vertcat(X1, s1)])
    return step.mapaccum("fj_rk4_segment", n_steps)


def _segment_grid(duration: float, dt_out: float) -> np.ndarray:
    """Local output times in (0, duration], ending exactly at the segment's end."""
    k = int(np.floor(duration / dt_out + SAMPLE_SLACK))
    grid = dt_out * np.arange(1, k + 1)
    if k == 0 or duration - grid[-1] > SAMPLE_SLACK * duration:
        grid = np.append(grid, duration)
    else:
        grid[-1] = duration
    return grid


def _integrate_segment(cl, X0, c, P, duration, dt_out, integrator, rtol, atol, rk4_step,
                       loop=None):
    """(local sample times, states) of one segment; RK4 in the compiled ``loop`` when
    given (the same arithmetic), else in CasADi."""
    grid = _segment_grid(duration, dt_out)
    if integrator is Integrator.CVODES:
        F = _cvodes(cl, tuple(np.round(grid, 12)), rtol, atol)
        Xs = np.asarray(F(x0=X0, p=np.concatenate([c, P]))["xf"]).T
        return grid, Xs
    n_steps = fixed_steps(duration, rk4_step)
    h = duration / n_steps
    times = h * np.arange(1, n_steps + 1)
    idx = np.searchsorted(times, grid - SAMPLE_SLACK * duration)
    if loop is not None:
        return times[idx], loop.rk4(X0, c, P, n_steps, h, idx)
    z, args, chunks = np.append(X0, 0.0), np.concatenate([c, P, [h]]), []
    for k in [RK4_CHUNK] * (n_steps // RK4_CHUNK) + [n_steps % RK4_CHUNK]:
        if k:       # the same steps in the same order: chunking changes no bit
            chunks.append(np.asarray(_rk4(cl, k)(z, args)).T)
            z = chunks[-1][-1]
    Z = np.vstack(chunks)
    return times[idx], Z[idx, :-1]


def _locate_failure(checker, cl, X0, c, P, a, b, dt_out, rk4_step):
    """After an integrator failure in [a, b]: replay the segment with fixed-step RK4; the
    samples up to the first that leaves the bounds and its index, so the error names the
    time (None when the replay stays in bounds)."""
    t_loc, X = _integrate_segment(cl, X0, c, P, b - a, dt_out, Integrator.RK4, 0, 0,
                                  min(rk4_step, 1e-3))
    bad = checker.first_violation(a + t_loc, X, np.zeros(len(X)), np.zeros((len(X), 1)))
    return (a + t_loc, X, bad) if bad else None


def simulate(model: Model, path: Trajectory, settings: LawSettings | None = None,
             reference: ReferenceSettings | None = None, *,
             elbow: Elbow | str = Elbow(presets.PAPER_ELBOW),
             integrator: Integrator | str = Integrator.AUTO, dt_out: float = 0.01,
             rtol: float | None = None, atol: float | None = None, rk4_step: float = 1e-3,
             t_end: float | None = None, bounds: DivergenceBounds | None = None,
             check_path: bool = True, initial=None, gains: LawSettings | None = None) -> SimResult:
    """Simulate ``model`` following ``path`` under the law whose settings are ``settings``.

    With no optional argument this is the paper's run (``control.presets``).

    Parameters
    ----------
    model : Model
        A flexible-joint model (``build_model("linear" | "nonlinear")``).
    path : Trajectory
        The command u_m(t) (``square()``, ``circle``, ``line``).
    settings : LawSettings
        ``MsacSettings()``, ``NonadaptiveSettings()``, or any law's settings (``control.law``).
    reference : ReferenceSettings, optional
        The ideal model of eq. (49); default ``ReferenceSettings()``, the paper's.
    elbow : Elbow or str
        Inverse-kinematics branch of the initial configuration (default the paper's, up).
    initial : array-like, optional
        The plant's start (``initial_state``): None, at rest on the path's first point
        (inverse kinematics); n link angles [rad], at rest there; or the whole state
        (4n). At rest, the motor angles hold the links against gravity.
    integrator : Integrator or str
        ``"auto"`` (``"compiled"``, or ``"cvodes"`` without a C compiler), ``"compiled"``,
        ``"cvodes"`` (tolerances ``rtol``, ``atol``) or ``"rk4"`` (steps ≤ ``rk4_step`` s;
        stepped in the compiled closed loop where a compiler is found, CasADi's otherwise:
        the same numbers to the last bit).
    dt_out : float
        Output period [s].
    t_end : float, optional
        Defaults to the path's duration (the command holds its last point afterwards).
    bounds : DivergenceBounds, optional
        Past these the run is declared diverged (default ``DivergenceBounds()``, the
        defaults table's).
    rtol, atol : float, optional
        The adaptive integrators' tolerances (default 1e-8, 1e-10).
    rk4_step : float, optional
        The ``rk4`` integrator's largest step [s] (default 1e-3).
    check_path : bool, optional
        Refuse a path that leaves the arm's workspace (default True).
    gains : LawSettings, optional
        The name of ``settings`` before 0.3 (deprecated).

    Returns
    -------
    SimResult

    Raises
    ------
    SimulationDiverged
        Naming the time, the state and the likely cause; ``partial`` holds the samples
        before it.

    Examples
    --------
    >>> from fjmodel import NonadaptiveSettings, build_model, square
    >>> run = simulate(build_model("linear"), square(), NonadaptiveSettings(), t_end=15.0)
    >>> float(run.t[-1]), run.tau.shape, run.law.name
    (15.0, (1501, 2), 'nonadaptive')
    """
    if gains is not None:
        warnings.warn("simulate(gains=...) is now simulate(settings=...) (a law has "
                      "settings, not only gains)", DeprecationWarning, stacklevel=2)
        if settings is not None:
            raise ValueError("simulate: give the law's settings once (settings=)")
        settings = gains
    law = getattr(settings, "law", None)
    if not isinstance(law, Law):
        raise ValueError(f"settings must be the settings of a control law (MsacSettings, "
                         f"NonadaptiveSettings, ...); got {type(settings).__name__}")
    if not isinstance(model, Model):
        raise ValueError(f"model must be a Model (build_model(...)); got {type(model).__name__}")
    if not isinstance(path, Trajectory):
        raise ValueError(f"path must be a Trajectory (square(), circle(...), line(...)); got "
                         f"{type(path).__name__}")
    if reference is not None and not isinstance(reference, ReferenceSettings):
        raise ValueError(f"reference must be ReferenceSettings; got {type(reference).__name__}")
    bounds = DivergenceBounds() if bounds is None else bounds
    if not isinstance(bounds, DivergenceBounds):
        raise ValueError(f"bounds must be DivergenceBounds; got {type(bounds).__name__}")
    model.check_definite()                 # an indefinite model is never simulated
    reference = reference or ReferenceSettings()
    integrator = Integrator.parse(integrator)
    elbow = Elbow.parse(elbow)
    dt_out = _STEP.check("simulate", "dt_out", dt_out)
    rk4_step = _STEP.check("simulate", "rk4_step", rk4_step)
    rtol, atol = tolerances("simulate", rtol, atol)
    t_end = path.duration if t_end is None else _HORIZON.check("simulate", "t_end", t_end)
    _plan(model, path, law, t_end, dt_out, integrator, rk4_step)
    if check_path:
        check_workspace(path, tuple(link.length for link in model.params.links))
    speed_limit = OperatingLimits().max_command_speed
    if path.peak_speed > speed_limit:
        raise ValueError(f"path '{path.name}' commands {path.peak_speed:.3g} m/s; allowed up "
                         f"to {speed_limit:g} m/s (OperatingLimits.max_command_speed, what "
                         "the embedded controller accepts)")
    if law.check is not None:          # before anything is built or compiled
        law.check(settings, model, path, initial_state(model, path, elbow, initial))
    notes = []
    if integrator is Integrator.RK4:   # never a step beyond RK4's stability for this arm
        from .step_rule import run_step    # (here: its linearization is RK4's alone)
        rule = run_step(model, path, settings, reference, elbow, initial)
        if rk4_step > rule.h_max:
            h = substep(rk4_step, rule.h_max)
            notes.append(f"rk4: sub-stepping at {h:.3g} s ({rk4_step / h:.0f} steps per "
                         f"{rk4_step:g} s asked; {rule.describe()})")
            rk4_step = h
            _plan(model, path, law, t_end, dt_out, integrator, rk4_step)
    cl = closed_loop(model.symbolic, law, settings.tracks, reference.form, path.degree)
    loop = None
    if integrator in (Integrator.AUTO, Integrator.COMPILED):
        loop = compiled_loop(cl)
        if loop is None and integrator is Integrator.COMPILED:
            raise ValueError(f"integrator 'compiled' is unavailable: {unavailable_reason()}; "
                             "allowed without it: auto, cvodes, rk4")
        integrator = Integrator.COMPILED if loop is not None else Integrator.CVODES
    elif integrator is Integrator.RK4 and compiler() is not None:
        loop = compiled_loop(cl)           # its steps in C (CasADi's without a compiler)
    dopri = loop if integrator is Integrator.COMPILED else None
    P = np.concatenate([model.p, settings.pack(), reference.pack()])
    X0 = closed_loop_initial_state(model, path, settings, reference, elbow, initial)
    edges = [b for b in path.breakpoints if b < t_end - 1e-12] + [t_end]
    checker = _Checker(model.n_links, bounds, law, settings, _context(model, path, X0, bounds))
    info = {"settings": settings, "reference_settings": reference, "model": model,
            "elbow": elbow, "integrator": integrator, "notes": tuple(notes),
            "rk4_step": rk4_step if integrator is Integrator.RK4 else None}

    def diverged(t_new, X_new, i, why) -> SimulationDiverged:
        """The error at new sample i, with every sample before it as ``partial``."""
        t_all = np.concatenate(ts + [t_new[:i]])
        X_all = np.vstack(Xs + [X_new[:i]])
        partial = _assemble(cl, path, t_all, X_all, P, info, loop) \
            if len(t_all) > 1 else None
        return checker.error(t_new, X_new, i, why, partial)

    ts, Xs = [np.array([0.0])], [X0[None, :]]
    if dopri is not None:
        rows, grids = [], []
        for a, b in zip(edges[:-1], edges[1:]):
            rows.append(np.r_[a, b, path.segment_at(a).padded(path.degree)])
            grids.append(a + _segment_grid(b - a, dt_out))
        t_new = np.concatenate(grids)
        rc, X, t_stop, _ = dopri.integrate(X0, np.array(rows), P, t_new, rtol, atol,
                                          y_bound=checker.state_bounds(X0.size))
        if rc == 4:          # stopped inside the integrator: the state past a bound last
            t_new = np.append(t_new[:len(X) - 1], t_stop)
        bad = checker.first_violation(t_new[:len(X)], X, np.zeros(len(X)),
                                      np.zeros((len(X), 1))) if rc != 0 and len(X) else None
        if bad:                       # (a complete run is checked whole below)
            raise diverged(t_new, X, *bad)
        if rc != 0:
            why = {1: "non-finite state", 3: "a kernel error"}.get(
                rc, "the step size of the compiled integrator underflowed")
            raise diverged(np.append(t_new[:len(X)], t_stop),
                           np.vstack([X, np.full((1, X0.size), np.nan)]), len(X),
                           f"{why} at t = {t_stop:.4f} s")
        ts.append(t_new)
        Xs.append(X)
        edges = []
    for a, b in zip(edges[:-1], edges[1:]):
        c = path.segment_at(a).padded(path.degree)
        try:
            t_loc, X = _integrate_segment(cl, Xs[-1][-1], c, P, b - a, dt_out, integrator,
                                          rtol, atol, rk4_step, loop)
        except RuntimeError as err:
            replay = _locate_failure(checker, cl, Xs[-1][-1], c, P, a, b, dt_out, rk4_step)
            if replay:
                raise diverged(replay[0], replay[1], *replay[2]) from None
            flag = re.search(r'returned "(\w+)"', str(err))
            why = (f"the {integrator.value} integrator failed in [{a:g}, {b:g}] s "
                   f"({flag.group(1) if flag else err})")
            raise diverged(np.array([a]), Xs[-1][-1:], 0, why) from None
        bad = checker.first_violation(a + t_loc, X, np.zeros(len(X)), np.zeros((len(X), 1)))
        if bad:
            raise diverged(a + t_loc, X, *bad)
        ts.append(a + t_loc)
        Xs.append(X)
    t, X = np.concatenate(ts), np.vstack(Xs)
    result = _assemble(cl, path, t, X, P, info, loop)
    err = np.hypot(*(result.target[:, :2] - result.end_effector[:, :2]).T)
    bad = checker.first_violation(t, X, err, result.monitor)
    if bad:
        raise checker.error(t, X, bad[0], bad[1], result.head(bad[0]) if bad[0] > 1 else None)
    return result


def _assemble(cl: ClosedLoop, path: Trajectory, t, X, P, info: dict, loop=None) -> SimResult:
    """Evaluate torques, gains and outputs at the samples: with the command in force at
    each sample (right-continuous, so t = 0 and the corners show the step's torque),
    except the last sample, which keeps the last segment rather than the hold after it.
    Compiled (``loop``) where the run was, else CasADi's mapped outputs."""
    seg = path.segment_table(t)
    desired = path.command_on(seg, t)          # right-continuous, the hold at the end
    if abs(t[-1] - path.duration) < 1e-9:
        seg[-1] = path.segment_table(t[-1:], left=True)[0]
    C, S = seg[:, 1:], t - seg[:, 0]
    if loop is not None:
        tau, monitor, y_p, target = loop.outputs(X, S, C, P)
    else:
        out = evaluate_columns(cl.outputs, len(t), X.T, S[None, :], C.T, P)
        tau, monitor, y_p, target = (o.T for o in out)
    lay = cl.layout
    return SimResult(t=t, x=X[:, lay.plant], tau=tau, monitor=monitor.reshape(len(t), -1),
                     reference=X[:, lay.reference], desired=desired,
                     end_effector=y_p, target=target,
                     law_state=X[:, lay.law_state] if lay.law.has_state else None,
                     path=path, law=lay.law, **info)
