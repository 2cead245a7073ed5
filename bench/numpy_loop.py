"""What a user would otherwise write: the closed loop as a numpy right-hand side for
scipy's solve_ivp (hand-coded plant from fjmodel.handcoded, the laws and the reference
model typed in numpy), restarted at every corner like fjmodel.simulate."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from fjmodel.control.msac import MsacSettings
from fjmodel.control.nonadaptive import NonadaptiveSettings
from fjmodel.control.reference import reference_initial_state
from fjmodel.control.settings import Tracks
from fjmodel.core.kinematics import Elbow, inverse_kinematics
from fjmodel.core.params import ArmParameters
from fjmodel.sim.trajectory import square
from fjmodel.study import handcoded as hc
from fjmodel.study.scenarios import Reading

__all__ = ["numpy_square_run"]


def _task(q, dq, l1, l2):
    s1, c1, s12, c12 = np.sin(q[0]), np.cos(q[0]), np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    J = np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
    return np.array([l1 * c1 + l2 * c12, l1 * s1 + l2 * s12]), J @ dq, J


def _rhs(model: str, params: ArmParameters, law: str, settings: Reading, c: np.ndarray):
    l1, l2 = params.links[0].length, params.links[1].length
    plant = hc.linear_forward_dynamics if model == "linear" else hc.nonlinear_forward_dynamics
    wn, xi = settings.reference.wn, settings.reference.xi
    g_na, g_ms = NonadaptiveSettings(), MsacSettings()
    rate_p = np.array([g_ms.gamma_pp, g_ms.gamma_pp, g_ms.gamma_dp, g_ms.gamma_dp])
    rate_i = np.array([g_ms.gamma_pi, g_ms.gamma_pi, g_ms.gamma_di, g_ms.gamma_di])
    sigma = np.array([g_ms.sigma_p, g_ms.sigma_p, g_ms.sigma_d, g_ms.sigma_d])

    def f(s, X):
        x, xm = X[:8], X[8:12]
        um = np.array([c[0] + c[2] * s, c[1] + c[3] * s, c[2], c[3]])
        pos, vel, J = _task(x[:2], x[2:4], l1, l2)
        target = {Tracks.COMMAND: um, Tracks.REFERENCE: xm,
                  Tracks.REFERENCE_POSITION: np.concatenate([xm[:2], um[2:]])}[settings.tracks]
        e = target - np.concatenate([pos, vel])
        fast = (x[2:4] - x[6:8])
        if law == "msac":
            kI = X[12:16]
            ke = e * e * rate_p + kI
            tau = J.T @ np.array([ke[0] * e[0] + ke[2] * e[2], ke[1] * e[1] + ke[3] * e[3]]) \
                + g_ms.kv * fast
            extra = [e * e * rate_i - sigma * kI]
        else:
            tau = J.T @ (g_na.kp * e[:2] + g_na.kd * e[2:]) + g_na.kv * fast
            extra = []
        xm_dot = np.array([xm[2], xm[3], wn**2 * (um[0] - xm[0]) - 2 * xi * wn * xm[2],
                           wn**2 * (um[1] - xm[1]) - 2 * xi * wn * xm[3]])
        return np.concatenate([plant(x, tau, params), xm_dot, *extra])
    return f


def numpy_square_run(model: str, law: str, params: ArmParameters, settings: Reading,
                     elbow: Elbow, method: str, rtol: float, atol: float,
                     dt_out: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """(t, end-effector xy) sampled every dt_out, integrated by solve_ivp(method)."""
    path = square()
    l1, l2 = params.links[0].length, params.links[1].length
    q0 = inverse_kinematics(path.command(0.0)[:2], (l1, l2), elbow)
    um0 = path.command(0.0)
    X = np.concatenate([q0, [0, 0], q0, [0, 0], reference_initial_state(settings.reference, um0),
                        np.zeros(4) if law == "msac" else []])
    ts, xys = [np.array([0.0])], [_task(q0, np.zeros(2), l1, l2)[0][None, :]]
    for seg in path.segments:
        dur = seg.t1 - seg.t0
        grid = np.linspace(dt_out, dur, int(round(dur / dt_out)))
        c = seg.padded(1)
        sol = solve_ivp(_rhs(model, params, law, settings, c), (0.0, dur), X, method=method,
                        t_eval=grid, rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(sol.message)
        X = sol.y[:, -1]
        ts.append(seg.t0 + sol.t)
        xys.append(np.array([_task(sol.y[:2, k], sol.y[2:4, k], l1, l2)[0]
                             for k in range(sol.y.shape[1])]))
    return np.concatenate(ts), np.vstack(xys)
