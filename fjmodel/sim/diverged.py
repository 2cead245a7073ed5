"""``SimulationDiverged``, the error of a run that left its bounds: a module of its own
(numpy only), so that ``fjm`` can catch it without loading the simulator."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .simulate import SimResult

__all__ = ["SimulationDiverged"]


class SimulationDiverged(RuntimeError):
    """The closed loop left its bounds; ``t`` and ``state`` say where, and ``partial``
    holds the samples before it (a ``SimResult``, or None when there are none).

    Parameters
    ----------
    t : float
        When [s].
    state : numpy.ndarray
        The plant state there.
    reason : str
        What left its bounds.
    cause : str
        What to look at.
    partial : SimResult, optional
        The samples before.
    """

    def __init__(self, t: float, state: np.ndarray, reason: str, cause: str,
                 partial: "SimResult | None" = None) -> None:
        self.t, self.state, self.reason, self.cause = t, state, reason, cause
        self.partial = partial
        with np.printoptions(precision=4, suppress=True, linewidth=10_000):
            super().__init__(f"simulation diverged at t = {t:.4f} s: {reason}; state X = "
                             f"{state}; likely cause: {cause}")
