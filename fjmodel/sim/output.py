"""Saving a run: the samples of a ``SimResult`` as CSV (with a units header) or NPZ,
written atomically (``fjmodel.files``).

The columns, in order (``samples_table``): t; the end effector y_p = [x, y, xdot, ydot];
the command u_m (``_d``); the reference model x_m (``_m``); the signal the law tracked
(``_target``); the torques; the law's reported gains; the law's state; the plant state
[q, dq, qm, dqm]. The CSV's first row names them, the second (``# units: ...``) gives
their units.

Examples
--------
>>> from fjmodel.sim.output import sample_columns
>>> [name for name, _ in sample_columns()][:6]
['t', 'x', 'y', 'xdot', 'ydot', 'x_d']
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..files import check_output, write_bytes
from .simulate import SimResult

__all__ = ["sample_columns", "samples_table", "write_samples", "SAMPLE_SUFFIXES"]

SAMPLE_SUFFIXES = (".csv", ".npz")


_TASK_UNITS = ("m", "m", "m/s", "m/s")


def _task(suffix: str) -> list[tuple[str, str]]:
    return [(f"{v}{suffix}", u) for v, u in zip(("x", "y", "xdot", "ydot"), _TASK_UNITS)]


def sample_columns() -> list[tuple[str, str]]:
    """(name, unit) of the task-space columns every saved run has, after ``t``."""
    return [("t", "s")] + _task("") + _task("_d") + _task("_m") + _task("_target")


def samples_table(result: SimResult) -> tuple[list[tuple[str, str]], np.ndarray]:
    """Columns (name, unit) and the table (the module's order).

    Parameters
    ----------
    result : SimResult
        A run.

    Returns
    -------
    tuple
        ([(name, unit), ...], the (samples × columns) array).
    """
    cols = [result.t[:, None], result.end_effector, result.desired, result.reference,
            result.target]
    names = sample_columns()
    law = result.law
    names += [(f"tau{j + 1}", "N*m") for j in range(result.tau.shape[1])]
    cols.append(result.tau)
    names += list(zip(law.monitor, law.monitor_units or ("1",) * len(law.monitor)))
    cols.append(result.monitor)
    if result.law_state is not None:
        names += list(zip(law.state, law.state_units or ("1",) * len(law.state)))
        cols.append(result.law_state)
    lay = result.model.state
    names += list(zip(lay.names, lay.units))
    cols.append(result.x)
    return names, np.hstack(cols)


def write_samples(result: SimResult, path: str | Path) -> Path:
    """Write the run's samples as .csv (a header row of names, a comment row of units) or
    .npz (one array per column); atomically.

    Parameters
    ----------
    result : SimResult
        A run.
    path : str or pathlib.Path
        Ending in .csv or .npz.

    Returns
    -------
    pathlib.Path
    """
    path = check_output(path, SAMPLE_SUFFIXES, "samples file")
    names, table = samples_table(result)
    buf = io.BytesIO()
    if path.suffix.lower() == ".npz":
        np.savez(buf, **{n: table[:, k] for k, (n, _) in enumerate(names)})
    else:
        header = ",".join(n for n, _ in names) + "\n# units: " + \
            ",".join(u for _, u in names)
        np.savetxt(buf, table, delimiter=",", header=header, comments="", fmt="%.10g")
    return write_bytes(path, buf.getvalue())
