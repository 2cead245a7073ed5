"""Your model against ours: ``compare(candidate, ...)`` and ``fjm compare --against``.

The candidate is your hand-coded model, a Python callable ``candidate(x, tau, params) ->
xdot`` (x the state in ``StateLayout`` order, [q, q̇, q_m, q̇_m] for a flexible model;
params the ``ArmParameters``), and optionally ``mass_matrix(q, params) -> M``. Both are
evaluated beside the energy-derived model at random states and torques: for your arm
(``params``) or, without one, for random valid arms of ``n_links`` links. The verdict
table is the one of the printed-equations comparison (``study.compare``), each row also
saying where the candidate departs: which entries, at which samples, and the worst one.

Examples
--------
>>> import numpy as np
>>> from fjmodel import build_model, paper_parameters
>>> ours = build_model("linear")
>>> rows = compare(lambda x, tau, p: ours.forward_dynamics(x, tau), paper_parameters(),
...                kind="linear", n_samples=20)
>>> [(r.quantity, r.verdict) for r in rows]
[('xdot', 'agree')]
"""

from __future__ import annotations

import importlib.util
import inspect
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..core.choices import Range
from ..core.models import Model, ModelKind, build_model
from ..core.params import ArmParameters
from ..testing import random_parameters, random_state
from .compare import Row

__all__ = ["compare", "load_callable", "format_departures", "CANDIDATE_TOLERANCE",
           "MAX_DEPARTING_SAMPLES"]

#: relative agreement demanded of a candidate (‖ours − yours‖∞ / ‖yours‖∞ per sample): a
#: numerically careful hand-coded model reaches ~1e-14; the slack covers its own solve
CANDIDATE_TOLERANCE = 1e-10
#: how many departing samples a row lists
MAX_DEPARTING_SAMPLES = 5
_SAMPLES = Range(1, 1e6, unit="samples")


@dataclass(frozen=True)
class _Quantity:
    name: str
    entries: tuple[str, ...]
    ours: Callable
    theirs: Callable


def _entries_xdot(model: Model) -> tuple[str, ...]:
    return tuple(f"d({e})/dt" for e in model.state.names)


def _call(fn, what: str, shape, *args) -> np.ndarray:
    try:
        out = fn(*args)
    except SystemExit as err:        # a candidate never ends the comparison, nor passes it
        raise ValueError(f"the candidate's {what} called sys.exit({err.code!r}) instead of "
                         "returning its result") from None
    except Exception as err:         # the candidate's own failure, named, one line
        raise ValueError(f"the candidate's {what} raised {type(err).__name__}: {err}") \
            from None
    if out is None:
        raise ValueError(f"the candidate's {what} returned None, not numbers (a missing "
                         "return?)")
    if np.iscomplexobj(out) or (isinstance(out, (list, tuple)) and any(
            isinstance(v, complex) for v in np.ravel(np.asarray(out, dtype=object)))):
        raise ValueError(f"the candidate's {what} returned complex numbers; expected real "
                         "ones (a complex result is never compared by its real part)")
    try:
        arr = np.asarray(out, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"the candidate's {what} returned {type(out).__name__}, not numbers") \
            from None
    if arr.size != int(np.prod(shape)):
        raise ValueError(f"the candidate's {what} returned shape {arr.shape}; expected "
                         f"{shape}")
    return arr.reshape(shape)


def _torque_scale(params: ArmParameters) -> np.ndarray:
    limits = np.array([r.torque_limit for r in params.rotors])
    return np.where(np.isfinite(limits), limits, 50.0)


def compare(candidate: Callable, params: ArmParameters | None = None, *,
            kind: ModelKind | str = "nonlinear", n_links: int | None = None,
            rotor_coupling=None, mass_matrix: Callable | None = None,
            n_samples: int = 200, seed: int = 0,
            tolerance: float = CANDIDATE_TOLERANCE) -> list[Row]:
    """Rows (``study.compare.Row``) of ``candidate`` (and ``mass_matrix``) against the
    energy-derived ``kind`` model: one per quantity (``xdot``, ``M``), with the departing
    entries and samples (``Row.entries``, ``Row.samples``).

    Parameters
    ----------
    candidate : callable
        Your ẋ = f(x, τ, params) (hand-coded equations).
    params : ArmParameters, optional
        Your arm (None: a fresh random valid arm per sample).
    kind : ModelKind or str, optional
        The model to compare with (default ``"nonlinear"``).
    n_links : int, optional
        With ``params`` None, the random arms' links (default 2).
    rotor_coupling : RotorCoupling or str, optional
        Of our nonlinear model (default ``energy``).
    mass_matrix : callable, optional
        Your M(q, params), compared too.
    n_samples : int, optional
        Random states (default 200).
    seed : int, optional
        Of the random states.
    tolerance : float, optional
        The relative difference a row passes at.

    Returns
    -------
    list of Row
    """
    if not callable(candidate):
        raise ValueError(f"candidate must be a callable (x, tau, params) -> xdot; got "
                         f"{type(candidate).__name__}")
    if mass_matrix is not None and not callable(mass_matrix):
        raise ValueError(f"mass_matrix must be a callable (q, params) -> M; got "
                         f"{type(mass_matrix).__name__}")
    if params is not None and not isinstance(params, ArmParameters):
        raise ValueError(f"params must be ArmParameters (load_parameters(file)); got "
                         f"{type(params).__name__}")
    if params is not None and n_links is not None and n_links != params.n_links:
        raise ValueError(f"n_links = {n_links} but params has {params.n_links} links")
    n = params.n_links if params is not None else (2 if n_links is None else n_links)
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)):
        raise ValueError(f"compare.n_samples = {n_samples!r} is not a whole number; allowed "
                         f"range {_SAMPLES.describe()}")
    n_samples = int(_SAMPLES.check("compare", "n_samples", n_samples))
    tolerance = Range(0, 1, low_open=True).check("compare", "tolerance", tolerance)
    kind = ModelKind.parse(kind)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"compare.seed = {seed!r}: allowed a whole number >= 0")
    rng = np.random.default_rng(seed)
    arm0 = params if params is not None else random_parameters(rng, n, "all")
    reference = build_model(kind, arm0, rotor_coupling=rotor_coupling)
    label = f"candidate vs {kind.value}" + (f"/{reference.rotor_coupling.value}"
                                             if kind is ModelKind.NONLINEAR else "")
    nx = reference.state.size
    quantities = [_Quantity("xdot", _entries_xdot(reference),
                            lambda m, x, tau, p: m.forward_dynamics(x, tau),
                            lambda m, x, tau, p: _call(candidate, "xdot", (nx,), x, tau, p))]
    if mass_matrix is not None:
        quantities.append(_Quantity(
            "M", tuple(f"M{i + 1}{j + 1}" for i in range(n) for j in range(n)),
            lambda m, x, tau, p: m.mass_matrix(x[:n]).ravel(),
            lambda m, x, tau, p: _call(mass_matrix, "mass matrix", (n, n), x[:n], p).ravel()))
    stats = {q.name: {"abs": 0.0, "rel": 0.0, "worst": -1, "entries": set(), "samples": []}
             for q in quantities}
    for i in range(n_samples):
        arm = params if params is not None else (
            arm0 if i == 0 else random_parameters(rng, n, "all"))
        model = reference if arm is arm0 else Model(reference.symbolic, arm)
        x = random_state(rng, n, kind.flexible)
        tau = rng.uniform(-1, 1, n) * _torque_scale(arm)
        for q in quantities:
            ours, theirs = q.ours(model, x, tau, arm), q.theirs(model, x, tau, arm)
            diff = np.abs(ours - theirs)
            if not np.all(np.isfinite(theirs)):
                diff = np.where(np.isfinite(theirs), diff, math.inf)
            finite = np.abs(theirs[np.isfinite(theirs)])
            scale = max(float(finite.max()) if finite.size else 0.0, 1e-300)
            rel = diff / scale
            s = stats[q.name]
            s["abs"] = max(s["abs"], float(diff.max()))
            if rel.max() > s["rel"]:
                s["rel"], s["worst"] = float(rel.max()), i
            bad = np.nonzero(rel > tolerance)[0]
            if bad.size:
                s["entries"].update(int(k) for k in bad)
                if len(s["samples"]) < MAX_DEPARTING_SAMPLES:
                    s["samples"].append(i)
    rows = []
    for q in quantities:
        s = stats[q.name]
        verdict = "MISMATCH" if s["entries"] else "agree"
        rows.append(Row(label, q.name, s["abs"], s["rel"], verdict,
                        entries=tuple(q.entries[k] for k in sorted(s["entries"])),
                        samples=tuple(s["samples"]), worst_sample=s["worst"],
                        tolerance=tolerance))
    return rows


def format_departures(rows: list[Row]) -> str:
    """Where each mismatching row departs, one line per row (empty when all agree)."""
    lines = []
    for r in rows:
        if r.verdict != "MISMATCH":
            continue
        more = "" if len(r.samples) < MAX_DEPARTING_SAMPLES else ", ..."
        lines.append(f"{r.model} {r.quantity}: departs in {', '.join(r.entries)} at samples "
                     f"{', '.join(map(str, r.samples))}{more} (worst: sample {r.worst_sample}, "
                     f"{r.max_rel:.2e} relative)")
    return "\n".join(lines)


def load_callable(spec: str) -> Callable:
    """The function ``FUNC`` of the Python file ``FILE.py`` named by ``FILE.py:FUNC``."""
    if ":" not in spec:
        raise ValueError(f"{spec!r}: expected FILE.py:FUNCTION")
    file, name = spec.rsplit(":", 1)
    path = Path(file)
    if path.suffix != ".py":
        raise ValueError(f"{spec!r}: expected FILE.py:FUNCTION (a .py file)")
    if not path.is_file():
        raise FileNotFoundError(f"{file}: no such file")
    module_spec = importlib.util.spec_from_file_location(f"_fjm_candidate_{path.stem}", path)
    module = importlib.util.module_from_spec(module_spec)
    try:
        module_spec.loader.exec_module(module)
    except SyntaxError as err:
        raise ValueError(f"{file}: line {err.lineno}: SyntaxError: {err.msg}") from None
    except Exception as err:
        raise ValueError(f"{file}: importing it raised {type(err).__name__}: {err}") from None
    fn = getattr(module, name, None)
    if not callable(fn):
        have = sorted(k for k, v in vars(module).items() if inspect.isfunction(v) and
                      v.__module__ == module.__name__)
        raise ValueError(f"{file} has no function {name!r}; it has: {', '.join(have) or 'none'}")
    return fn
