"""Control (paper Sections III–V): the law protocol and its registry, the paper's set-up
(``presets``), the reference model (eq. 49), the nonadaptive and MSAC composite laws
(eqs. 38–44), the Slotine–Li comparison law, the closed loop as one ODE, and the stability analysis."""

from . import msac, nonadaptive, sli  # noqa: F401  (each registers its law)
