"""The paper's printed two-link equations typed by hand in CasADi SX (eqs. 5, 6, 10, 11,
14, 16-18), solved for the accelerations as one would by hand (Cramer's rule on the
reduced 2x2 system). Generated to C beside the energy-derived kernels, it measures the
price, if any, of deriving the model from its energies."""

from __future__ import annotations

import casadi as ca

from fjmodel.core.params import ParameterLayout

__all__ = ["handwritten_forward_dynamics"]


def _printed_terms(x, p):
    par = ParameterLayout(2).split(p)
    l1 = par["l"][0]
    m1, m2 = par["m"]
    lc1, lc2 = par["lc"]
    I1, I2 = par["I"]
    q2 = x[1]
    dq1, dq2 = x[2], x[3]
    c2, s2 = ca.cos(q2), ca.sin(q2)
    m11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2   # eq. (5)
    m12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    m22 = m2 * lc2**2 + I2
    hq = -m2 * l1 * lc2 * s2                                                   # eq. (6)
    cq1 = hq * (dq2 * dq1 + (dq1 + dq2) * dq2)
    cq2 = -hq * dq1 * dq1
    return par, (m11, m12, m22), (cq1, cq2)


def handwritten_forward_dynamics(kind: str) -> ca.Function:
    """``fj_hw_<kind>_forward_dynamics(x, tau, p) -> xdot`` for kind linear or nonlinear."""
    x, tau, p = ca.SX.sym("x", 8), ca.SX.sym("tau", 2), ca.SX.sym("p", ParameterLayout(2).size)
    par, (m11, m12, m22), (cq1, cq2) = _printed_terms(x, p)
    d = [x[4] - x[0], x[5] - x[1]]
    if kind == "linear":                                                    # eqs. (10)-(11)
        tk = [par["k"][i] * d[i] for i in range(2)]
        f = [0, 0]
    else:                                                                   # eqs. (14), (18)
        tk = [par["a1"][i] * d[i]**3 + par["a2"][i] * d[i]
              - par["ksw"][i] * ca.exp(-par["asw"][i] * d[i]**2) * d[i] for i in range(2)]
        f = [par["g1"][i] * (ca.tanh(par["g2"][i] * x[2 + i]) - ca.tanh(par["g3"][i] * x[2 + i]))
             + par["g4"][i] * ca.tanh(par["g5"][i] * x[2 + i]) + par["g6"][i] * x[2 + i]
             for i in range(2)]
    jm1, jm2 = par["Jm"]
    r1, r2 = tk[0] - cq1 - f[0], tk[1] - cq2 - f[1]
    u1, u2 = tau[0] - tk[0], tau[1] - tk[1]
    if kind == "nonlinear":        # S = [[0, Jm2], [0, 0]]: eliminate ddqm2 = u2/Jm2 - ddq1
        a11, rhs1 = m11 - jm2, r1 - u2
    else:
        a11, rhs1 = m11, r1
    det = a11 * m22 - m12 * m12
    ddq1 = (m22 * rhs1 - m12 * r2) / det
    ddq2 = (a11 * r2 - m12 * rhs1) / det
    ddqm1 = u1 / jm1
    ddqm2 = u2 / jm2 - (ddq1 if kind == "nonlinear" else 0)
    xdot = ca.vertcat(x[2], x[3], ddq1, ddq2, x[6], x[7], ddqm1, ddqm2)
    return ca.Function(f"fj_hw_{kind}_forward_dynamics", [x, tau, p], [xdot],
                       ["x", "tau", "p"], ["xdot"], {"cse": True})
