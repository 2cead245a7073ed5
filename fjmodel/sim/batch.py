"""Many runs of one closed loop along one path, differing only in their numbers: the arm's
parameters, the law's settings and the reference model's (a sweep's draws).

``simulate`` does, per run, the work that depends on the path and the loop's structure
alone: the compiled loop, the segment rows and the sample grid, the segment table of the
outputs, the corner windows of the metrics. ``RunBatch`` does it once (the grid's arrays
converted for C once, ``compiled.PreparedRuns``), then packs every draw's P and X(0),
then per run integrates in one compiled call and, in a second, checks the run's bounds and
takes its figures in one pass over the samples (``fj_run_figures``: no output stored, no
numpy pass over the samples), and last takes the rows of the whole batch at once:

    rows = RunBatch(model, path, settings, reference, t_end=60.0).run(draws)

Each run is computed alone, so a draw run alone (a batch of one) gives the same row bit
for bit; a test checks it, and checks the figures against ``simulate`` +
``metrics.evaluate`` to 1e-12. A run that leaves the divergence bounds (or whose draw is
invalid) is handed back as ``None``: the caller runs it through ``simulate``, which names
the time and the cause (rare, and never faster).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.closed_loop import closed_loop
from ..control.settings import ReferenceSettings, tolerances
from ..core.kinematics import Elbow, inverse_kinematics
from ..core.models import Model
from .compiled import PreparedRuns, compiled_loop
from .simulate import (DivergenceBounds, Integrator, _Checker, _plan,
                       _segment_grid, closed_loop_state)
from .trajectory import Trajectory, check_workspace

__all__ = ["RunBatch", "Draw", "FIGURES"]

#: the figures of a run, one column each (the first five in the order of the compiled
#: ``fj_run_figures``' output; the last from the monitor at the last sample)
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
        t = np.r_[0.0, self.t_new]
        seg = path.segment_table(t)                      # as simulate's _assemble
        desired = path.command_on(seg, t)
        if abs(t[-1] - path.duration) < 1e-9:
            seg[-1] = path.segment_table(t[-1:], left=True)[0]
        C, S = np.ascontiguousarray(seg[:, 1:]), t - seg[:, 0]
        first = path.segments[0]
        late = np.flatnonzero(t >= first.t0 + (first.t1 - first.t0) / 4)
        from .metrics import _corner_windows
        corners = list(_corner_windows(t, path))
        self._starts: dict = {}                  # link lengths -> the start's angles
        self._last_packed: dict = {}             # type -> (settings or reference, its pack)
        n = model.n_links
        checker = _Checker(n, self.bounds, self.law, settings)
        # the path's arrays converted for C once; a run is two C calls (integration, then
        # the bounds and figures in one pass over the samples)
        self.runs = PreparedRuns(
            self.loop, self.rows, self.t_new, S, C, desired[:, :2],
            checker.state_bounds(self.cl.layout.size),
            np.r_[n:2 * n, 3 * n:4 * n], checker.torsion_pairs(),
            [self.bounds.max_rate, self.bounds.max_torsion, self.bounds.max_error,
             self.bounds.max_gain if self.law.monitor_bound else np.inf],
            [np.r_[corner, d_in] for corner, d_in, _ in corners],
            [(w.start, w.stop) for _, _, w in corners],
            # no sample after the transient: evaluate's argmax over all -inf picks sample 0
            (late[0], len(t)) if late.size else (0, 1), self.rtol, self.atol,
            self.cl.n_params)

    def _start(self, model: Model) -> np.ndarray:
        """The start's link angles: ``simulate``'s inverse kinematics of the path's first
        point, once per link lengths (a draw that keeps them reuses them), and the path
        checked against that arm's workspace then."""
        lengths = tuple(link.length for link in model.params.links)
        q = self._starts.get(lengths)
        if q is None:
            q = inverse_kinematics(self.path.start()[:2], lengths, self.elbow)
            check_workspace(self.path, lengths)
            if len(self._starts) >= 256:       # drawn lengths: each draw its own; stay flat
                self._starts.clear()
            self._starts[lengths] = q
        return q

    def _checks(self, d: Draw, X0: np.ndarray) -> None:
        """What ``simulate`` refuses of a run's numbers (the structure's checks were made
        once, the workspace's per link lengths by ``_start``): an indefinite kinetic
        energy, a law's own refusal of this start X0."""
        d.model.check_definite()
        if self.law.check is not None:
            self.law.check(d.settings, d.model, self.path, X0[:d.model.state.size])

    def _prepare(self, d: Draw) -> tuple[np.ndarray, np.ndarray]:
        """(X(0), P) of a draw; ``ValueError`` where ``simulate`` would refuse it."""
        if d.model.symbolic is not self.symbolic or d.settings.law is not self.law or \
                d.settings.tracks is not self.tracks or d.reference.form is not self.form:
            raise ValueError("a draw changes the loop's structure (its model kind or effects, "
                             "its law, tracked signal or reference form): run it alone")
        X0 = closed_loop_state(d.model.rest_state(self._start(d.model)), d.model, self.path,
                               d.settings, d.reference)       # simulate's X(0), initial=None
        self._checks(d, X0)
        return X0, np.concatenate([d.model.p, self._packed(d.settings), self._packed(d.reference)])

    def _packed(self, numbers) -> np.ndarray:
        """``numbers.pack()`` (settings or reference model: frozen), the last one of each
        kind kept: the draws that leave them at the base's share it (only read here)."""
        kind = type(numbers)
        last = self._last_packed.get(kind)
        if last is None or last[0] is not numbers:
            last = self._last_packed[kind] = (numbers, numbers.pack())
        return last[1]

    def run(self, draws) -> list[dict | None]:
        """The figures (``FIGURES``) of each draw, or None for a run to give to
        ``simulate`` (it left its bounds, or ``simulate`` refuses its numbers: ``simulate``
        names where and why).

        Every draw's X(0) and P first, then the compiled runs back to back, then the rows:
        the batch's Python in passes of its own, not between two C calls whose 768-kB
        sample buffer has just evicted the objects it touches from the caches."""
        prepared = []
        for d in draws:
            try:
                prepared.append(self._prepare(d))
            except ValueError:               # simulate refuses it: it says why, in its row
                prepared.append(None)
        runs, n_gains = self.runs, len(self.law.monitor)
        figures = np.full((len(draws), len(FIGURES)), math.nan)
        monitors = np.full((len(draws), runs.monitor.size), math.nan)
        stayed = [False] * len(draws)
        for i, x0_p in enumerate(prepared):
            try:
                stayed[i] = x0_p is not None and runs.run(*x0_p)
            except ValueError:               # sizes the C would misread: simulate says why
                continue
            if stayed[i]:
                figures[i, :5] = runs.figures                    # fj_run_figures' order
                monitors[i] = runs.monitor                       # copies, no numpy pass
        if n_gains:                                              # the last gains' largest
            figures[:, 5] = monitors[:, :n_gains].max(axis=1)
        return [dict(zip(FIGURES, row)) if ok else None
                for row, ok in zip(figures.tolist(), stayed)]
