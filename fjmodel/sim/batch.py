"""Many runs of one closed loop along one path, differing only in their numbers: the arm's
parameters, the law's settings and the reference model's (a sweep's draws).

``simulate`` does, per run, the work that depends on the path and the loop's structure
alone: the compiled loop, the segment rows and the sample grid, the segment table of the
outputs, the corner windows of the metrics. ``RunBatch`` does it once, then per run
packs P and X(0), integrates in one compiled call, evaluates the outputs in a second,
and computes the sweep's figures for the whole batch at once (vectorised over the runs):

    rows = RunBatch(model, path, settings, reference, t_end=60.0).run(draws)

Each figure is computed by the same arithmetic whatever the batch's size, so a draw run
alone (a batch of one) gives the same row bit for bit; a test checks it, and checks the
figures against ``simulate`` + ``metrics.evaluate`` to 1e-12. A run that leaves the
divergence bounds (or whose draw is invalid) is handed back as ``None``: the caller runs it
through ``simulate``, which names the time and the cause (rare, and never faster).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.closed_loop import closed_loop
from ..control.settings import ReferenceSettings, tolerances
from ..core.kinematics import Elbow
from ..core.models import Model
from .compiled import compiled_loop
from .simulate import (DivergenceBounds, Integrator, _Checker, _context, _plan,
                       _segment_grid, closed_loop_initial_state)
from .trajectory import Trajectory, check_workspace

__all__ = ["RunBatch", "Draw", "FIGURES"]

#: the figures of a run, one column each
FIGURES = ("overshoot_max_m", "rms_error_desired_m", "max_error_desired_m",
           "peak_torque_Nm", "peak_torque_after_transient_Nm", "final_gain_max")


@dataclass(frozen=True)
class Draw:
    """One run's numbers: its model (the drawn arm), the law's settings and the reference
    model (the loop's structure, the law and the tracked signal as the batch's)."""

    model: Model
    settings: object
    reference: ReferenceSettings


class RunBatch:
    """Runs of the closed loop of ``model``'s structure under ``settings``' law along ``path``
    (``simulate``'s arguments), compiled once; ``run`` takes the draws.

    Parameters
    ----------
    model : Model
        The base arm (its kind and effects fix the loop; each draw brings its own numbers).
    path : Trajectory
        The command.
    settings : LawSettings
        The base settings (their law and tracked signal fix the loop).
    reference : ReferenceSettings, optional
        The base reference model (its form fixes the loop).
    elbow : Elbow or str, optional
        The start's inverse-kinematics branch.
    t_end : float, optional
        The run's end (default the path's duration).
    rtol, atol : float, optional
        The compiled integrator's tolerances.
    dt_out : float, optional
        The output period [s].
    bounds : DivergenceBounds, optional
        Past these a run is handed back (``None``) for ``simulate`` to name.

    Raises
    ------
    ValueError
        Without a C compiler (the batch is the compiled path only), or a path or horizon
        ``simulate`` refuses.
    """

    def __init__(self, model: Model, path: Trajectory, settings, reference=None, *,
                 elbow=Elbow.UP, t_end: float | None = None, rtol: float | None = None,
                 atol: float | None = None, dt_out: float = 0.01,
                 bounds: DivergenceBounds | None = None) -> None:
        reference = reference or ReferenceSettings()
        self.path, self.law, self.elbow = path, settings.law, Elbow.parse(elbow)
        self.tracks, self.form = settings.tracks, reference.form
        self.rtol, self.atol = tolerances("RunBatch", rtol, atol)
        self.bounds = DivergenceBounds() if bounds is None else bounds
        t_end = path.duration if t_end is None else float(t_end)
        _plan(model, path, self.law, t_end, dt_out, Integrator.COMPILED, 1e-3)
        self.cl = closed_loop(model.symbolic, self.law, settings.tracks, reference.form,
                              path.degree)
        self.loop = compiled_loop(self.cl)
        if self.loop is None:
            raise ValueError("RunBatch needs the compiled closed loop (a C compiler); "
                             "simulate runs without one")
        self.symbolic = model.symbolic
        edges = [b for b in path.breakpoints if b < t_end - 1e-12] + [t_end]
        rows, grids = [], []
        for a, b in zip(edges[:-1], edges[1:]):
            rows.append(np.r_[a, b, path.segment_at(a).padded(path.degree)])
            grids.append(a + _segment_grid(b - a, dt_out))
        self.rows, self.t_new = np.array(rows), np.concatenate(grids)
        t = self.t = np.r_[0.0, self.t_new]
        seg = path.segment_table(t)                      # as simulate's _assemble
        self.desired = path.command_on(seg, t)
        if abs(t[-1] - path.duration) < 1e-9:
            seg[-1] = path.segment_table(t[-1:], left=True)[0]
        self.C, self.S = np.ascontiguousarray(seg[:, 1:]), t - seg[:, 0]
        first = path.segments[0]
        self.late = t >= first.t0 + (first.t1 - first.t0) / 4
        from .metrics import _corner_windows
        self.corners = list(_corner_windows(t, path))
        self._checked_lengths: set = set()
        # the scratch of one run, reused by every run (a worker allocating and faulting in
        # a fresh megabyte per run spends as long on it as on the integration)
        T, nx, lay = len(t), self.cl.layout.size, self.cl.layout
        self._X = np.empty((T + 1, nx))
        self._out = (np.empty((T, lay.n_links)), np.empty((T, max(len(self.law.monitor), 1))),
                     np.empty((T, 4)), np.empty((T, 4)))

    def _checks(self, d: Draw, X0: np.ndarray) -> None:
        """What ``simulate`` refuses of a run's numbers (the structure's checks were made
        once): an indefinite kinetic energy, a path outside this arm's workspace, a law's
        own refusal of this start X0."""
        d.model.check_definite()
        lengths = tuple(link.length for link in d.model.params.links)
        if lengths not in self._checked_lengths:
            check_workspace(self.path, lengths)
            self._checked_lengths.add(lengths)
        if self.law.check is not None:
            self.law.check(d.settings, d.model, self.path, X0[:d.model.state.size])

    def _one(self, d: Draw, px: np.ndarray, py: np.ndarray, tau: np.ndarray):
        """The run's final monitor (its end effector's x, y and |τ| written into ``px``,
        ``py`` and ``tau``) if it stayed within its bounds, else None."""
        if d.model.symbolic is not self.symbolic or d.settings.law is not self.law or \
                d.settings.tracks is not self.tracks or d.reference.form is not self.form:
            raise ValueError("a draw changes the loop's structure (its model kind or effects, "
                             "its law, tracked signal or reference form): run it alone")
        X0 = closed_loop_initial_state(d.model, self.path, d.settings, d.reference, self.elbow)
        self._checks(d, X0)
        P = np.concatenate([d.model.p, d.settings.pack(), d.reference.pack()])
        checker = _Checker(d.model.n_links, self.bounds, self.law, d.settings,
                           _context(d.model, self.path, X0, self.bounds))
        T = len(self.t)
        rc, _, _, _ = self.loop.integrate(X0, self.rows, P, self.t_new, self.rtol, self.atol,
                                          y_bound=checker.state_bounds(X0.size),
                                          out=self._X[1:])
        if rc != 0:
            return None
        X = self._X[:T]
        X[0] = X0
        torque, monitor, y_p, target = self.loop.outputs(X, self.S, self.C, P, out=self._out)
        gains = monitor[:, :len(self.law.monitor)]
        err = np.hypot(target[:, 0] - y_p[:, 0], target[:, 1] - y_p[:, 1])
        if not checker.cleared(X, err, gains, loop=self.loop) and \
                checker.first_violation(self.t, X, err, gains):
            return None
        px[:], py[:] = y_p[:, 0], y_p[:, 1]
        np.abs(torque, out=tau)
        return gains[-1].copy()

    def run(self, draws) -> list[dict | None]:
        """The figures (``FIGURES``) of each draw, or None for a run to give to
        ``simulate`` (it left its bounds: ``simulate`` names where and why)."""
        draws = list(draws)
        T, n = len(self.t), self.cl.layout.n_links
        px, py = np.empty((len(draws), T)), np.empty((len(draws), T))
        tau = np.empty((len(draws), T, n))
        final = []
        for k, d in enumerate(draws):
            try:
                final.append(self._one(d, px[k], py[k], tau[k]))
            except ValueError:               # simulate refuses it: it says why, in its row
                final.append(None)
        ok = [k for k, f in enumerate(final) if f is not None]
        out: list[dict | None] = [None] * len(draws)
        if not ok:
            return out
        if len(ok) < len(draws):
            px, py, tau = px[ok], py[ok], tau[ok]
        figures = self._figures(px, py, tau, [final[k] for k in ok])
        for j, k in enumerate(ok):
            out[k] = {name: float(v[j]) for name, v in figures.items()}
        return out

    def _figures(self, px: np.ndarray, py: np.ndarray, tau: np.ndarray, final: list) -> dict:
        """The figures of a stack of runs (end-effector x, y; ``tau``: |τ|), each by the
        same arithmetic as alone."""
        over = np.zeros(len(px))                       # no corner covered: 0
        for corner, d_in, w in self.corners:
            ex = (px[:, w] - corner[0]) * d_in[0] + (py[:, w] - corner[1]) * d_in[1]
            if ex.shape[1]:
                over = np.maximum(over, np.maximum(0.0, ex.max(axis=1)))
        err = np.hypot(px - self.desired[:, 0], py - self.desired[:, 1])
        # no sample after the transient: evaluate's argmax over all -inf picks sample 0
        late = tau[:, self.late] if self.late.any() else tau[:, :1]
        final = np.array([g.max() if g.size else math.nan for g in final])
        return {"overshoot_max_m": over,
                "rms_error_desired_m": np.sqrt(np.mean(err ** 2, axis=1)),
                "max_error_desired_m": err.max(axis=1),
                "peak_torque_Nm": tau.max(axis=(1, 2)),
                "peak_torque_after_transient_Nm": late.max(axis=(1, 2)),
                "final_gain_max": final}
