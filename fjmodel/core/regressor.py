"""The rigid (slow) dynamics linear in lumped inertial parameters: the regressor Y, derived.

The quasi-steady-state model of the composite laws is the rigid arm with the rotors
locked to their links, eq. (37),

    H(q) q̈ + C(q, q̇) q̇ + ∂U_g/∂q = τ,   H = M + N² J_m,

from the same energies as every model (``energies.link_kinetic_energy``,
``energies.rigid_rotor_kinetic_energy``, ``energies.gravity_potential``). Slotine–Li
adaptation needs it in the form

    H(q) a + C(q, q̇) v + ∂U_g/∂q = Y(q, q̇, v, a) θ,

linear in a vector θ. Found by code, in two steps:

1. **Standard parameters.** Per link i, π_i = [m_i, h_i = m_i l_ci, Izz_i = I_i + m_i l_ci²,
   Jr_i = N_i² J_mi] (mass, first moment, inertia about the joint, reflected rotor
   inertia; ``STANDARD``). The energies are written in them (l_ci = h_i / m_i,
   I_i = Izz_i − h_i² / m_i: the terms in h_i² / m_i cancel, since a body's kinetic energy
   is linear in its mass, first and second moments), Y = ∂τ/∂π (a CasADi jacobian), and
   π is then set to a constant (m = 1, h = 0, Izz = Jr = 0): Y does not depend on π, so
   any value gives the same Y, and this one removes the cancelled terms structurally.
   Y depends on the lengths l and the gravity g, which are known (kinematic) numbers.
2. **Base parameters** (Gautier's numerical method, 1990): Y is evaluated at random
   states (and random lengths, for the structure); a standard parameter whose column
   is zero does not move the dynamics and is dropped; one whose column is a combination
   of columns kept before it only moves with them and is regrouped into them. Columns
   are taken in the order of ``STANDARD`` per link, link 1 first, so the regrouped base
   parameters come out as in the textbooks (e.g. θ_Izz1 = Izz_1 + Jr_1 + l_1² m_2).
   For an arm, the combination θ = K π is fitted by least squares on its own lengths.

The planar two-link arm without gravity and rotors has 3 base parameters, the number of
Spong, Hutchinson & Vidyasagar (Robot Modeling and Control, Wiley 2006: the two-link
planar arm's "linearity in the parameters" example, θ = [m_1 l_c1² + m_2(l_1² + l_c2²) +
I_1 + I_2, m_2 l_1 l_c2, m_2 l_c2² + I_2] in the horizontal plane). Under gravity the same
book lists 5, adding m_1 l_c1 + m_2 l_1 and m_2 l_c2; the code finds 4: with l_1 known,
m_2 l_1 l_c2 = l_1 · (m_2 l_c2), so one of the five is redundant. The rotors add Jr_2
(Jr_1 regroups into θ_Izz1). For n planar links the code finds 2n − 1 base parameters
horizontally (Izz_i of every link, h_i from the second on), 2n under gravity, and each
rotor after the first adds its Jr_i; ``tests/test_regressor.py`` checks all of it.

Examples
--------
>>> base = base_structure(2, gravity=False)
>>> base.names
('Izz_1', 'h_2', 'Izz_2', 'Jr_2')
>>> base_structure(2, gravity=False, rotors=False).n_base
3
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from . import energies
from .lagrange import christoffel_coriolis
from .params import ArmParameters, ParameterLayout

__all__ = ["STANDARD", "standard_names", "standard_parameters", "regressor_function",
           "BaseStructure", "base_structure", "base_parameters", "rigid_torque_function"]

#: the standard parameters of one link: mass, first moment m l_c, inertia about the joint
#: I + m l_c², reflected rotor inertia N² J_m
STANDARD = ("m", "h", "Izz", "Jr")
_UNITS = {"m": "kg", "h": "kg·m", "Izz": "kg·m²", "Jr": "kg·m²"}
#: the tolerance of the rank decisions, relative to the largest column norm
_RANK_TOL = 1e-9


def standard_names(n_links: int, rotors: bool = True) -> tuple[str, ...]:
    """``m_1, h_1, Izz_1, Jr_1, m_2, …`` (without ``Jr_i`` when ``rotors`` is False)."""
    kinds = STANDARD if rotors else STANDARD[:3]
    return tuple(f"{k}_{i + 1}" for i in range(n_links) for k in kinds)


def standard_parameters(params: ArmParameters, rotors: bool = True) -> np.ndarray:
    """π of an arm, ``standard_names`` order."""
    out = []
    for link, rotor in zip(params.links, params.rotors):
        out += [link.mass, link.mass * link.com, link.inertia + link.mass * link.com ** 2]
        if rotors:
            out.append(rotor.gear_ratio ** 2 * rotor.inertia)
    return np.asarray(out, dtype=float)


def _torque(n: int, gravity: bool, rotors: bool, q, dq, v, a, pi, p) -> ca.SX:
    """H(q) a + C(q, q̇) v (+ ∂U_g/∂q), written in the standard parameters π."""
    par = ParameterLayout(n).split(p)
    stride = len(STANDARD) if rotors else 3
    m = [pi[stride * i] for i in range(n)]
    h = [pi[stride * i + 1] for i in range(n)]
    izz = [pi[stride * i + 2] for i in range(n)]
    com = [h[i] / m[i] for i in range(n)]
    inertia = [izz[i] - h[i] * h[i] / m[i] for i in range(n)]
    T = energies.link_kinetic_energy(q, dq, par["l"], m, com, inertia)
    if rotors:
        T = T + energies.rigid_rotor_kinetic_energy(dq, [pi[stride * i + 3] for i in range(n)])
    H = ca.hessian(T, dq)[0]
    tau = ca.mtimes(H, a) + ca.mtimes(christoffel_coriolis(H, q, dq), v)
    if gravity:
        U = energies.gravity_potential(q, par["l"], m, com, par["gravity"])
        tau = tau + ca.gradient(U, q)
    return tau


@lru_cache(maxsize=None)
def regressor_function(n_links: int, gravity: bool = False, rotors: bool = True
                       ) -> ca.Function:
    """``fj_regressor(q, dq, v, a, p) -> Y`` (n × len(standard_names)): Y π = H a + C v
    (+ ∂U_g/∂q with ``gravity``), for the packed arm parameters p (their lengths and g)."""
    n = n_links
    q, dq, v, a = (ca.SX.sym(k, n) for k in ("q", "dq", "v", "a"))
    p = ca.SX.sym("p", ParameterLayout(n).size)
    names = standard_names(n, rotors)
    pi = ca.SX.sym("pi", len(names))
    Y = ca.jacobian(_torque(n, gravity, rotors, q, dq, v, a, pi, p), pi)
    # Y does not depend on π (τ is linear in it): any value gives the same Y; this one
    # (m = 1, h = Izz = Jr = 0) removes the h²/m terms that cancel.
    pi0 = np.array([1.0 if name.startswith("m_") else 0.0 for name in names])
    Y = ca.substitute(Y, pi, ca.DM(pi0))
    if ca.depends_on(Y, pi):  # pragma: no cover - guarded by the linearity tests
        raise ArithmeticError("the regressor depends on the parameters it multiplies")
    return ca.Function("fj_regressor", [q, dq, v, a, p], [Y], ["q", "dq", "v", "a", "p"],
                       ["Y"], {"cse": True})


@lru_cache(maxsize=None)
def rigid_torque_function(n_links: int, gravity: bool = False, rotors: bool = True
                          ) -> ca.Function:
    """``(q, dq, v, a, pi, p) -> H a + C v (+ ∂U_g/∂q)`` in the standard parameters,
    before the regressor is formed (the tests check Y π against it and the models)."""
    n = n_links
    q, dq, v, a = (ca.SX.sym(k, n) for k in ("q", "dq", "v", "a"))
    p = ca.SX.sym("p", ParameterLayout(n).size)
    pi = ca.SX.sym("pi", len(standard_names(n, rotors)))
    return ca.Function("fj_rigid_torque", [q, dq, v, a, pi, p],
                       [_torque(n, gravity, rotors, q, dq, v, a, pi, p)])


def _samples(n: int, gravity: bool, rotors: bool, lengths, g: float, count: int,
             seed: int) -> np.ndarray:
    """Y stacked at ``count`` random (q, q̇, v, a) for the given lengths and g."""
    rng = np.random.default_rng(seed)
    layout = ParameterLayout(n)
    p = np.zeros(layout.size)
    for i, length in enumerate(lengths):
        p[layout.index("l", i)] = length
    p[layout.index("gravity")] = g
    Y = regressor_function(n, gravity, rotors)
    # the draws of one sample after another (the same stream), Y at all of them in one call
    q, dq, v, a = rng.uniform(-np.pi, np.pi, (count, 4, n)).transpose(1, 2, 0)
    out = np.asarray(Y.map(count)(q, dq, v, a, np.tile(p[:, None], (1, count))))
    return out.reshape(n, count, -1).transpose(1, 0, 2).reshape(count * n, -1)


def _greedy_columns(W: np.ndarray) -> list[int]:
    """The columns of W kept in order: each that raises the rank of those kept before."""
    scale = max(np.linalg.norm(W, axis=0).max(), 1.0)
    kept: list[int] = []
    for j in range(W.shape[1]):
        trial = W[:, kept + [j]]
        s = np.linalg.svd(trial, compute_uv=False)
        if s[-1] > _RANK_TOL * scale:
            kept.append(j)
    return kept


@dataclass(frozen=True)
class BaseStructure:
    """Which standard parameters carry the base parameters (their columns of Y are kept):
    ``names`` and their ``columns`` in ``standard_names(n, rotors)``."""

    n_links: int
    gravity: bool
    rotors: bool
    columns: tuple[int, ...]
    names: tuple[str, ...]

    @property
    def n_base(self) -> int:
        return len(self.columns)

    @property
    def units(self) -> tuple[str, ...]:
        return tuple(_UNITS[name.split("_")[0]] for name in self.names)

    def regressor(self, q, dq, v, a, p):
        """Y_b(q, q̇, v, a) (n × n_base), numeric or symbolic: Y_b θ = H a + C v (+ g)."""
        Y = regressor_function(self.n_links, self.gravity, self.rotors)(q, dq, v, a, p)
        return Y[:, list(self.columns)]


@lru_cache(maxsize=None)
def base_structure(n_links: int, gravity: bool = False, rotors: bool = True
                   ) -> BaseStructure:
    """The base parameters of the n-link planar arm (Gautier's method at random states and
    random lengths: the structure, valid for any arm but a set of measure zero)."""
    n = int(n_links)
    rng = np.random.default_rng(7)
    W = _samples(n, gravity, rotors, rng.uniform(0.5, 2.0, n), 9.81, 8 * len(STANDARD) * n, 1)
    kept = _greedy_columns(W)
    names = standard_names(n, rotors)
    return BaseStructure(n, bool(gravity), bool(rotors), tuple(kept),
                         tuple(names[j] for j in kept))


def _snap(v: float) -> float:
    short = float(f"{v:.8g}")
    return short if abs(short - v) <= 1e-13 * max(abs(v), 1.0) else float(v)


def base_parameters(params: ArmParameters, structure: BaseStructure | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(θ, K) of an arm: its base parameters θ = K π (π: ``standard_parameters``), K fitted
    on the arm's lengths (the dropped columns of Y as combinations of the kept ones)."""
    n = params.n_links
    base = structure or base_structure(n, params.gravity != 0.0)
    g = params.gravity if params.gravity != 0.0 else 9.81
    W = _samples(n, base.gravity, base.rotors, [link.length for link in params.links], g,
                 8 * len(STANDARD) * n, 2)
    kept = list(base.columns)
    beta, *_ = np.linalg.lstsq(W[:, kept], W, rcond=None)
    # K's entries are polynomials in the lengths (l_1 l_2, l_1², 1, ...), exact in
    # principle; the fit leaves ~1e-15 of noise that depends on the BLAS kernel the machine
    # runs. An entry within 1e-13 of a number of 8 significant digits (the paper's 4.5 m
    # links give 20.25, 1.0, ...) is that number: the same θ, and generated C, on every
    # machine; any other moves by nothing
    K = np.vectorize(_snap)(np.where(np.abs(beta) < 1e-10, 0.0, beta))
    return K @ standard_parameters(params, base.rotors), K
