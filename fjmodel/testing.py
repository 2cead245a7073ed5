"""Random valid parameter sets and states, shared by the tests, the comparison with the
printed equations and the check of the generated C (one seeded source of test data).

Examples
--------
>>> import numpy as np
>>> p = random_parameters(np.random.default_rng(0), n_links=3)
>>> p.n_links, random_state(np.random.default_rng(0), 3, True).shape
(3, (12,))
"""

from __future__ import annotations

import numpy as np

from .core.params import ArmParameters, Friction, FrictionScope, Joint, Link, Rotor

__all__ = ["random_parameters", "random_state"]

#: the uniform draws ``random_parameters`` takes per link
_DRAWS_PER_LINK = 16


def random_parameters(rng: np.random.Generator, n_links: int = 2,
                      friction_scope: FrictionScope | str = FrictionScope.NONLINEAR
                      ) -> ArmParameters:
    """A random valid parameter set, broad enough to exercise every term; its link
    friction enters the nonlinear model only, as the paper's does (``friction_scope="all"``:
    every model).

    Parameters
    ----------
    rng : numpy.random.Generator
        The random source.
    n_links : int, optional
        Default 2.
    friction_scope : FrictionScope or str, optional
        Default ``"nonlinear"``.

    Returns
    -------
    ArmParameters
    """
    # the draws in one call (16 per link): ``low + (high - low) * d`` of the next double d is
    # what rng.uniform(low, high) computes, so the numbers and the stream's state after
    # them are those of one uniform call per number, bit for bit (a test checks it), at a
    # fifth of the time
    draws = iter(rng.random(_DRAWS_PER_LINK * n_links).tolist())

    def uniform(low: float, high: float) -> float:
        return low + (high - low) * next(draws)
    links, rotors, joints, frictions = [], [], [], []
    for _ in range(n_links):
        length, mass = uniform(0.5, 5.0), uniform(0.2, 5.0)
        links.append(Link(length, mass, uniform(0.2, 0.8) * length,
                          mass * length**2 / 12 * uniform(0.5, 2.0)))
        rotors.append(Rotor(uniform(0.05, 2.0)))
        a2 = uniform(50.0, 1000.0)
        joints.append(Joint(uniform(50.0, 2000.0), uniform(0.0, 1000.0), a2,
                            uniform(0.0, 0.9) * a2, uniform(100.0, 5000.0)))
        g3 = uniform(1.0, 100.0)
        frictions.append(Friction(uniform(0, 1), g3 + uniform(0, 100), g3,
                                  uniform(0, 3), uniform(1, 200), uniform(0, 1)))
    return ArmParameters(tuple(links), tuple(rotors), tuple(joints), tuple(frictions),
                         friction_scope=friction_scope)


def random_state(rng: np.random.Generator, n_links: int, flexible: bool) -> np.ndarray:
    """x = [q, q̇, q_m, q̇_m] with torsions up to ±0.2 rad (rigid: [q, q̇]).

    Parameters
    ----------
    rng : numpy.random.Generator
        The random source.
    n_links : int
        The arm's links.
    flexible : bool
        A flexible model's state.

    Returns
    -------
    numpy.ndarray
    """
    q = rng.uniform(-np.pi, np.pi, n_links)
    dq = rng.uniform(-3, 3, n_links)
    if not flexible:
        return np.concatenate([q, dq])
    return np.concatenate([q, dq, q + rng.uniform(-0.2, 0.2, n_links),
                           rng.uniform(-3, 3, n_links)])
