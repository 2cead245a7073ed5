"""Energy-derived models against the paper's printed equations (``handcoded.py``).

Both sides are evaluated at many random states and random valid parameter sets. Each row
of the table gives the largest absolute difference, the largest relative difference
(‖a − b‖∞ / ‖b‖∞ per sample) and a verdict. Where the two differ by construction the
printed side is amended by the term that explains the difference, and the row says so:
the one such case is the rotor coupling of eq. (16) (see ``energies.RotorCoupling``):

* ``energy``: ½ J_m2 (q̇_1 + q̇_m2)² gives the printed S and adds J_m2 to M_11;
* ``eq15_as_printed``: eq. (15) adds J_m2 to M_11 and gives no S at all.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..core.energies import RotorCoupling
from ..core.models import ModelKind, symbolic_model
from ..core.params import ArmParameters
from ..testing import random_parameters, random_state
from . import handcoded as hc

__all__ = ["Row", "compare_models", "format_table", "as_printed_indefinite_fraction",
           "TOLERANCE"]

#: relative agreement demanded of the symbolic and the hand-coded side
TOLERANCE = 1e-12


@dataclass(frozen=True)
class Row:
    model: str
    quantity: str
    max_abs: float
    max_rel: float
    verdict: str
    #: the explained term, and the relative residual once the printed side carries it
    explanation: str = ""
    residual_rel: float = 0.0
    #: where a candidate departs (``study.candidate``): the entries past the tolerance,
    #: the first samples where they are, the sample of the largest difference
    entries: tuple[str, ...] = ()
    samples: tuple[int, ...] = ()
    worst_sample: int = -1
    tolerance: float = 1e-12

    @property
    def ok(self) -> bool:
        return self.verdict in ("agree", "differ as explained")


@dataclass(frozen=True)
class _Case:
    label: str
    kind: ModelKind
    coupling: RotorCoupling
    printed: Callable[[np.ndarray, np.ndarray, ArmParameters], dict]
    amended: Callable[[np.ndarray, np.ndarray, ArmParameters], dict] | None = None
    explanation: str = ""


def _derived(symbolic, X: np.ndarray, TAU: np.ndarray, P: np.ndarray) -> list[dict]:
    """The derived side at N samples (rows of X, TAU, P) in one mapped call per quantity."""
    N, n = X.shape[0], symbolic.n_links
    f = symbolic.functions

    def mapped(name, *args):                 # (N, rows, cols) or (N, rows)
        F = f[name]
        out = np.asarray(F.map(N)(*[a.T for a in args], P.T))
        rows, cols = F.size1_out(0), F.size2_out(0)
        out = out.reshape(rows, N, cols).transpose(1, 0, 2)
        return out[:, :, 0] if cols == 1 else out

    Q, DQ = X[:, :n], X[:, n:2 * n]
    C = mapped("coriolis", Q, DQ)
    out = {"M": mapped("mass_matrix", Q), "C": C, "C dq": np.array([c @ dq for c, dq in zip(C, DQ)]),
           "c (vector form)": mapped("coriolis_vector", Q, DQ),
           "xdot": mapped("forward_dynamics", X, TAU)}
    if symbolic.kind.flexible:
        out["S"] = mapped("coupling", Q)
        out["k(q,qm)(qm-q)"] = mapped("stiffness_torque", Q, X[:, 2 * n:3 * n])
        if symbolic.kind is ModelKind.NONLINEAR:
            out["f(dq)"] = mapped("friction", DQ)
    for key, value in out.items():
        if not np.all(np.isfinite(value)):
            raise ValueError(f"the derived {key} is not finite at a sample")
    return [{key: value[i] for key, value in out.items()} for i in range(N)]


def _printed_common(x, params) -> dict:
    q, dq = x[:2], x[2:4]
    C = hc.coriolis(q, dq, params)
    return {"M": hc.mass_matrix(q, params), "C": C, "C dq": C @ dq, "c (vector form)": C @ dq}


def _printed_rigid(x, tau, params) -> dict:
    return {**_printed_common(x, params), "xdot": hc.rigid_forward_dynamics(x, tau, params)}


def _printed_linear(x, tau, params) -> dict:
    return {**_printed_common(x, params), "S": np.zeros((2, 2)),
            "k(q,qm)(qm-q)": hc.linear_stiffness(x[:2], x[4:6], params),
            "xdot": hc.linear_forward_dynamics(x, tau, params)}


def _printed_nonlinear(x, tau, params) -> dict:
    return {**_printed_common(x, params), "S": hc.coupling_matrix(params),
            "k(q,qm)(qm-q)": hc.nonlinear_stiffness(x[:2], x[4:6], params),
            "f(dq)": hc.friction(x[2:4], params),
            "xdot": hc.nonlinear_forward_dynamics(x, tau, params)}


def _amend_nonlinear(S_of: Callable[[ArmParameters], np.ndarray]):
    """The printed nonlinear equations with J_m2 added to M_11 and S replaced."""
    def amended(x, tau, params) -> dict:
        out = _printed_nonlinear(x, tau, params)
        dq, dqm = x[2:4], x[6:8]
        M = out["M"] + np.diag([params.rotors[1].inertia, 0.0])
        S = S_of(params)
        tk = out["k(q,qm)(qm-q)"]
        A = np.block([[M, S], [S.T, hc.rotor_inertia(params)]])
        rhs = np.concatenate([tk - out["C dq"] - out["f(dq)"], np.asarray(tau) - tk])
        acc = np.linalg.solve(A, rhs)
        return {**out, "M": M, "S": S, "xdot": np.concatenate([dq, acc[:2], dqm, acc[2:]])}
    return amended


_CASES = (
    _Case("rigid", ModelKind.RIGID, RotorCoupling.NONE, _printed_rigid),
    _Case("linear", ModelKind.LINEAR, RotorCoupling.NONE, _printed_linear),
    _Case("nonlinear/as_printed", ModelKind.NONLINEAR, RotorCoupling.AS_PRINTED,
          _printed_nonlinear),
    _Case("nonlinear/energy", ModelKind.NONLINEAR, RotorCoupling.ENERGY, _printed_nonlinear,
          _amend_nonlinear(hc.coupling_matrix),
          "rotor energy 1/2 Jm2 (dq1 + dqm2)^2 adds Jm2 to M11, which eq. (16) omits"),
    _Case("nonlinear/eq15_as_printed", ModelKind.NONLINEAR, RotorCoupling.EQ15_AS_PRINTED,
          _printed_nonlinear, _amend_nonlinear(lambda params: np.zeros((2, 2))),
          "eq. (15) 1/2 Jm2 (dq1^2 + dqm2^2) adds Jm2 to M11 and yields S = 0, not the "
          "printed S"),
)


def _rel(a, b) -> float:
    """The largest over the samples (rows) of ||a - b||_inf / ||b||_inf (||a||_inf where
    b is zero)."""
    scale = np.abs(b).max(axis=1)
    diff = np.abs(a - b).max(axis=1)
    return float(np.where(scale > 0, diff / np.where(scale > 0, scale, 1.0),
                          np.abs(a).max(axis=1)).max())


def compare_models(n_samples: int = 1000, seed: int = 0) -> list[Row]:
    """Evaluate every case at ``n_samples`` random (state, torque, parameter) triples."""
    rng = np.random.default_rng(seed)
    rows: list[Row] = []
    for case in _CASES:
        symbolic = symbolic_model(case.kind, 2, case.coupling)
        stats: dict[str, list[float]] = {}
        draws = []
        for _ in range(n_samples):
            params = random_parameters(rng)
            draws.append((params, random_state(rng, 2, case.kind.flexible),
                          rng.uniform(-50, 50, 2)))
        batch = _derived(symbolic, *(np.array([d[k] for d in draws]) for k in (1, 2)),
                         np.array([d[0].pack() for d in draws]))
        values: dict[str, tuple[list, list, list]] = {}
        for (params, x, tau), derived in zip(draws, batch):
            printed = case.printed(x, tau, params)
            amended = case.amended(x, tau, params) if case.amended else printed
            for key, value in derived.items():
                v = values.setdefault(key, ([], [], []))
                v[0].append(value)
                v[1].append(printed[key])
                v[2].append(amended[key])
        for key, (derived_, printed_, amended_) in values.items():
            d, p, a = (np.array(v, dtype=float).reshape(n_samples, -1)
                       for v in (derived_, printed_, amended_))
            stats[key] = [float(np.abs(d - p).max()), _rel(d, p), _rel(d, a)]
        for key, (abs_, rel, residual) in stats.items():
            if rel <= TOLERANCE:
                verdict, why = "agree", ""
            elif case.amended and residual <= TOLERANCE:
                verdict, why = "differ as explained", case.explanation
            else:
                verdict, why = "MISMATCH", case.explanation
            rows.append(Row(case.label, key, abs_, rel, verdict, why, residual,
                            tolerance=TOLERANCE))
    return rows


def format_table(rows: list[Row]) -> str:
    """The comparison as a plain-text table, then the explanations."""
    head = f"{'model':<30} {'quantity':<16} {'max |diff|':>11} {'max rel':>10}  verdict"
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r.model:<30} {r.quantity:<16} {r.max_abs:11.3e} {r.max_rel:10.3e}  "
                     f"{r.verdict}")
    notes = {(r.model, r.explanation, r.residual_rel) for r in rows if r.explanation and
             r.verdict != "agree"}
    if notes:
        lines.append("")
        for model in sorted({m for m, _, _ in notes}):
            expl = next(e for m, e, _ in notes if m == model)
            resid = max(res for m, _, res in notes if m == model)
            lines.append(f"{model}: {expl}; with that term added to the printed equations "
                         f"the residual is {resid:.1e} relative.")
    tol = max((r.tolerance for r in rows), default=TOLERANCE)
    lines.append(f"\nTolerance: {tol:g} relative (max over samples of "
                 "||derived - other||_inf / ||other||_inf).")
    return "\n".join(lines)


def as_printed_indefinite_fraction(n_samples: int = 1000, seed: int = 0) -> float:
    """Share of random (parameter set, q) for which eq. (16)'s printed coupling makes the
    kinetic energy indefinite.

    With S = [[0, J_m2], [0, 0]] but no J_m2 in M_11, the full mass matrix
    [[M, S], [Sᵀ, J_m]] is positive definite only while M(q) − J_m2 e1e1ᵀ is: a heavy
    outer rotor on light links breaks it, and the model then has no forward dynamics
    worth the name. The ``energy`` coupling never does.
    """
    rng = np.random.default_rng(seed)
    model = symbolic_model(ModelKind.NONLINEAR, 2, RotorCoupling.AS_PRINTED)
    full = model.functions["full_mass_matrix"]
    bad = 0
    for _ in range(n_samples):
        p = random_parameters(rng).pack()
        M = np.asarray(full(rng.uniform(-np.pi, np.pi, 2), p))
        bad += np.linalg.eigvalsh(M).min() <= 0
    return bad / n_samples
