"""Saving a run: the samples of a ``SimResult`` as CSV (with a units header) or NPZ,
written atomically (``fjmodel.files``).

Examples
--------
>>> from fjmodel.sim.output import sample_columns
>>> [name for name, _ in sample_columns()][:4]
['t', 'x', 'y', 'x_d']
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..files import check_output, write_bytes
from .simulate import SimResult

__all__ = ["sample_columns", "samples_table", "write_samples", "SAMPLE_SUFFIXES"]

SAMPLE_SUFFIXES = (".csv", ".npz")


def sample_columns() -> list[tuple[str, str]]:
    """(name, unit) of the leading columns every saved run has."""
    return [("t", "s"), ("x", "m"), ("y", "m"), ("x_d", "m"), ("y_d", "m"), ("x_m", "m"),
            ("y_m", "m")]


def samples_table(result: SimResult) -> tuple[list[tuple[str, str]], np.ndarray]:
    """Columns (name, unit) and the table: t, end effector, command, reference position,
    torques, the law's reported gains, the law's state, the plant state."""
    cols = [result.t, result.end_effector[:, 0], result.end_effector[:, 1],
            result.desired[:, 0], result.desired[:, 1], result.reference[:, 0],
            result.reference[:, 1]]
    names = sample_columns()
    for j in range(result.tau.shape[1]):
        names.append((f"tau{j + 1}", "N*m"))
        cols.append(result.tau[:, j])
    for k, name in enumerate(result.law.monitor):
        names.append((name, "gain"))
        cols.append(result.gains[:, k])
    if result.law_state is not None:
        for k, name in enumerate(result.law.state):
            names.append((name, "gain"))
            cols.append(result.law_state[:, k])
    lay = result.model.state
    for k, (name, unit) in enumerate(zip(lay.names, lay.units)):
        names.append((name, unit))
        cols.append(result.x[:, k])
    return names, np.column_stack(cols)


def write_samples(result: SimResult, path: str | Path) -> Path:
    """Write the run's samples as .csv (a header row of names, a comment row of units) or
    .npz (one array per column); atomically."""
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
