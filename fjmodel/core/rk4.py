"""The classic fixed-step Runge–Kutta step, symbolic (used for the closed loop's fixed-step
integrator and for the exported C steps)."""

from __future__ import annotations

from typing import Callable

__all__ = ["rk4_step"]


def rk4_step(f: Callable, x, h, t=None):
    """x(t + h) by one RK4 step of ẋ = f(x, t), or of ẋ = f(x) when ``t`` is None."""
    if t is None:
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
    else:
        k1 = f(x, t)
        k2 = f(x + h / 2 * k1, t + h / 2)
        k3 = f(x + h / 2 * k2, t + h / 2)
        k4 = f(x + h * k3, t + h)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
