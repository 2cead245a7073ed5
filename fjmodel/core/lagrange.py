"""Generic Euler–Lagrange equations from energies (paper Section II, eqs. 1–4).

For generalized coordinates z, kinetic energy T(z, ż) = ½ żᵀ M(z) ż, potential U(z) and
non-conservative generalized forces Q(z, ż, τ), the Lagrangian L = T − U (eq. 1) gives
(eq. 2)

    M(z) z̈ + C(z, ż) ż + ∂U/∂z = Q,                                        (eq. 4)

    M = ∂²T/∂ż²,
    C_kj = Σ_i Γ_kji ż_i,  Γ_kji = ½ (∂M_kj/∂z_i + ∂M_ki/∂z_j − ∂M_ij/∂z_k)   (Christoffel)

The Christoffel form is the one of eq. (6), for which Ṁ − 2C is skew-symmetric. The
forward dynamics uses the cheaper Coriolis vector C ż = (∂²T/∂ż∂z) ż − ∂T/∂z and solves
for z̈ by blocks: with z = [q, q_m] the mass matrix is [[M(q), S], [Sᵀ, J_m]] with J_m
diagonal, so q̈ comes from the n×n Schur complement M − S J_m⁻¹ Sᵀ (an LDLᵀ solve without
pivoting, valid because it is positive definite; closed form for 2×2) and
q̈_m = J_m⁻¹ (r_m − Sᵀ q̈).
No dense symbolic inverse is formed; structural zeros are skipped.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

__all__ = ["EquationsOfMotion", "derive", "solve_spd", "christoffel_coriolis", "coriolis_vector"]


@dataclass(frozen=True)
class EquationsOfMotion:
    """Symbolic equations of motion M z̈ + C ż + g = Q (all CasADi SX)."""

    z: ca.SX
    dz: ca.SX
    M: ca.SX        #: mass matrix ∂²T/∂ż²
    C: ca.SX        #: Christoffel Coriolis matrix, C ż = c
    c: ca.SX        #: Coriolis/centrifugal vector C(z, ż) ż
    g: ca.SX        #: ∂U/∂z (elastic forces)
    Q: ca.SX        #: non-conservative generalized forces
    ddz: ca.SX      #: forward dynamics z̈
    T: ca.SX
    U: ca.SX


def christoffel_coriolis(M: ca.SX, z: ca.SX, dz: ca.SX) -> ca.SX:
    """C(z, ż) from the Christoffel symbols of M(z)."""
    n = z.shape[0]
    dM = [ca.reshape(ca.jacobian(ca.vec(M), z[i]), n, n) for i in range(n)]
    # the n³ scalar terms built with SX.binary, the same nodes as CasADi's Python
    # operators make (``sum(0.5 * (a + b - c) * dz_i)``) without their dispatch (~45 µs a
    # scalar operation: most of a 7-joint robot's derivation)
    add, sub, mul = ca.OP_ADD, ca.OP_SUB, ca.OP_MUL
    binary, zero, half = ca.SX.binary, ca.SX(0), ca.SX(0.5)
    d = [[[dM[i][k, j] for j in range(n)] for k in range(n)] for i in range(n)]
    rates = [dz[i] for i in range(n)]
    C = ca.SX.zeros(n, n)
    for k in range(n):
        for j in range(n):
            total = zero
            for i in range(n):
                term = binary(sub, binary(add, d[i][k][j], d[j][k][i]), d[k][i][j])
                total = binary(add, total, binary(mul, binary(mul, half, term), rates[i]))
            C[k, j] = total
    return C


def _ldl_solve(A, b) -> list:
    """Solve A x = b for symmetric positive definite A: closed form up to 2×2 (one
    reciprocal of the determinant), LDLᵀ without pivoting beyond."""
    n = len(b)
    if n == 1:
        return [b[0] / A[0][0]]
    if n == 2:
        inv_det = 1 / (A[0][0] * A[1][1] - A[0][1] * A[1][0])
        return [(A[1][1] * b[0] - A[0][1] * b[1]) * inv_det,
                (A[0][0] * b[1] - A[1][0] * b[0]) * inv_det]
    L = [[0] * n for _ in range(n)]
    d = [0] * n
    for j in range(n):
        d[j] = A[j][j] - sum(L[j][k] * L[j][k] * d[k] for k in range(j))
        for i in range(j + 1, n):
            L[i][j] = (A[i][j] - sum(L[i][k] * L[j][k] * d[k] for k in range(j))) / d[j]
    y = list(b)
    for i in range(n):
        y[i] = y[i] - sum(L[i][k] * y[k] for k in range(i))
    x = [y[i] / d[i] for i in range(n)]
    for i in reversed(range(n)):
        x[i] = x[i] - sum(L[k][i] * x[k] for k in range(i + 1, n))
    return x


def _nonzero(a) -> bool:
    """False for a structural zero (a Python 0 or an SX zero)."""
    if isinstance(a, ca.SX):
        return not a.is_zero()
    return a != 0


def _entries(M: ca.SX) -> list[list]:
    """Rows of M as nested lists of SX scalars (structural zeros become 0)."""
    return [[0 if M[i, j].is_zero() else M[i, j] for j in range(M.shape[1])]
            for i in range(M.shape[0])]


def solve_spd(M: ca.SX, rhs: ca.SX, n_first: int | None = None) -> ca.SX:
    """z̈ = M⁻¹ rhs for a symmetric positive definite M, exploiting its block structure.

    With ``n_first`` given and the trailing block diagonal (the rotors), the trailing
    unknowns are eliminated first (Schur complement); otherwise one LDLᵀ solve.
    """
    A = _entries(M)
    r = [rhs[i] for i in range(rhs.shape[0])]
    n = len(r)
    if n_first is None or n_first == n:
        return ca.vertcat(*_ldl_solve(A, r))
    m = n_first
    trailing = range(m, n)
    if any(_nonzero(A[i][j]) for i in trailing for j in trailing if i != j):
        return ca.vertcat(*_ldl_solve(A, r))
    inv_d = {i: 1 / A[i][i] for i in trailing}
    # Schur complement of the diagonal trailing block: A11 - B D^-1 B^T, r1 - B D^-1 r2
    schur = [[A[i][j] - sum(A[i][k] * inv_d[k] * A[j][k] for k in trailing
                            if _nonzero(A[i][k]) and _nonzero(A[j][k]))
              for j in range(m)] for i in range(m)]
    reduced = [r[i] - sum(A[i][k] * inv_d[k] * r[k] for k in trailing if _nonzero(A[i][k]))
               for i in range(m)]
    lead = _ldl_solve(schur, reduced)
    tail = [inv_d[k] * (r[k] - sum(A[j][k] * lead[j] for j in range(m) if _nonzero(A[j][k])))
            for k in trailing]
    return ca.vertcat(*lead, *tail)


def _symmetric(M: ca.SX) -> ca.SX:
    """M with its lower triangle taken from the upper one: ∂²T/∂ż² is symmetric, and the
    hessian builds the two triangles as separate expressions; one of them suffices."""
    n = M.shape[0]
    S = ca.SX(M)
    for i in range(n):
        for j in range(i):
            S[i, j] = M[j, i]
    return S


def coriolis_vector(T: ca.SX, z: ca.SX, dz: ca.SX, directional: bool = False) -> ca.SX:
    """C(z, ż) ż = (∂²T/∂ż∂z) ż − ∂T/∂z. ``directional``: the first term as one forward
    directional derivative of ∂T/∂ż along ż (AD, ``jtimes``) instead of the n × n Jacobian
    times ż: the same function, about 25 % fewer operations for a 6- or 7-joint arm."""
    dT_ddz = ca.gradient(T, dz)
    first = ca.jtimes(dT_ddz, z, dz) if directional else ca.mtimes(ca.jacobian(dT_ddz, z), dz)
    return first - ca.gradient(T, z)


def derive(z: ca.SX, dz: ca.SX, T: ca.SX, U: ca.SX, Q: ca.SX,
           n_first: int | None = None, directional: bool = False) -> EquationsOfMotion:
    """Euler–Lagrange equations of (T, U, Q) in coordinates z, eqs. (2)–(4).

    ``n_first``: number of leading coordinates (the links) to keep when the trailing
    block of M is diagonal (the rotors); see ``solve_spd``. ``directional``: the Coriolis
    vector by a directional derivative (``coriolis_vector``; the spatial models use it,
    the planar ones keep the Jacobian form their committed C was generated from).
    """
    dT_ddz = ca.gradient(T, dz)
    M = _symmetric(ca.jacobian(dT_ddz, dz))
    c = coriolis_vector(T, z, dz, directional)
    g = ca.gradient(U, z)
    ddz = solve_spd(M, Q - c - g, n_first)
    return EquationsOfMotion(z=z, dz=dz, M=M, C=christoffel_coriolis(M, z, dz), c=c, g=g, Q=Q,
                             ddz=ddz, T=T, U=U)
