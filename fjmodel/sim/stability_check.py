"""A stability map checked by simulation: the linearization's verdict at sampled grid
points against a run of the nonadaptive law with those constant gains.

The map (``control.analysis.stability_map``) linearizes at rest; friction, torque limits
and large motions are beyond what a linearization at rest can promise. At a few grid
points (both sides of the stability edge and the grid's corners) the law is run along the
path and the two verdicts are compared; a disagreement is reported, never hidden.

Examples
--------
>>> import fjmodel as fj
>>> from fjmodel.control.analysis import stability_map
>>> from fjmodel.sim.trajectory import path_configurations
>>> m = fj.build_model("linear")
>>> q = path_configurations(fj.square(), (4.5, 4.5), "up", 4)
>>> checks = check_map(m, stability_map(m, [7.0], [10.0], q), fj.square(), t_end=2.0)
>>> [(c.kp, c.kd, c.linearized_stable, c.simulated_stable) for c in checks]
[(7.0, 10.0, True, True)]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..control.analysis import StabilityMap
from ..control.nonadaptive import NonadaptiveSettings
from ..control.presets import GRAVITY_COMPENSATION, NULL_SPACE_DAMPING
from ..core.choices import Range

__all__ = ["MapCheck", "check_map", "grid_samples"]

_POINTS = Range(1, 50)


@dataclass(frozen=True)
class MapCheck:
    """One grid point: the gains, the linearization's abscissa [1/s] and verdict, the
    run's verdict (``diverged_at`` [s] when it diverged) and whether they agree."""

    kp: float
    kd: float
    abscissa: float
    linearized_stable: bool
    simulated_stable: bool
    diverged_at: float | None
    cause: str = ""

    @property
    def agrees(self) -> bool:
        return self.linearized_stable == self.simulated_stable

    def describe(self, t_end: float) -> str:
        lin = "stable" if self.linearized_stable else f"unstable ({self.abscissa:+.3g} 1/s)"
        sim = f"bounded over {t_end:g} s" if self.simulated_stable else \
            f"diverged at {self.diverged_at:.3g} s"
        return (f"K_p {self.kp:g}, K_d {self.kd:g}: linearization {lin}, simulation {sim}"
                + ("" if self.agrees else "  <- DISAGREE"))


def grid_samples(smap: StabilityMap, points: int = 6) -> list[tuple[int, int]]:
    """Grid indices to check: the least stable stable point and the least unstable
    unstable one (both sides of the edge), then the grid's corners, at most ``points``."""
    points = int(_POINTS.check("check_map", "points", points))
    a, ok = smap.abscissa, smap.stable
    picks = []
    if ok.any():
        picks.append(np.unravel_index(np.argmax(np.where(ok, a, -np.inf)), a.shape))
    if (~ok).any():
        picks.append(np.unravel_index(np.argmin(np.where(ok, np.inf, a)), a.shape))
    last = (a.shape[0] - 1, a.shape[1] - 1)
    picks += [last, (last[0], 0), (0, last[1]), (0, 0)]
    out = []
    for i, j in picks:
        if (int(i), int(j)) not in out:
            out.append((int(i), int(j)))
    return out[:points]


def check_map(model, smap: StabilityMap, path, points: int = 6, t_end: float | None = None,
              elbow="up", *, kn: float = NULL_SPACE_DAMPING,
              gc: float = GRAVITY_COMPENSATION) -> list[MapCheck]:
    """Run the nonadaptive law with the gains of ``grid_samples(smap, points)`` along
    ``path`` (for ``t_end``, default the path or 10 s, whichever is shorter) and compare
    each run's verdict with the map's."""
    from .simulate import SimulationDiverged, simulate
    t_end = min(path.duration, 10.0) if t_end is None else t_end
    out = []
    for i, j in grid_samples(smap, points):
        kp, kd = float(smap.kp[i]), float(smap.kd[j])
        gains = NonadaptiveSettings(kp=kp, kd=kd, kv=smap.kv, kn=kn, gravity_compensation=gc)
        try:
            simulate(model, path, gains, elbow=elbow, t_end=t_end)
            diverged, cause = None, ""
        except SimulationDiverged as err:
            diverged, cause = float(err.t), err.reason
        out.append(MapCheck(kp, kd, float(smap.abscissa[i, j]), bool(smap.stable[i, j]),
                            diverged is None, diverged, cause))
    return out
