"""A sweep's batch seeds its runs at once (``sim.run_seeds``): each run's generator is
``default_rng([seed, k])``'s, state for state and draw for draw."""

import numpy as np
import pytest

from fjmodel.sim.run_seeds import run_generators, run_states
from fjmodel.sim.sweep import Distribution, SweepSpec, _draw, _draws

#: seeds of one to seven 32-bit words (0 is one word, [0]), and indices at the words' edges
SEEDS = (0, 1, 7, 2026, 2**32 - 1, 2**32, 2**40 + 7, 2**64 + 3, 2**100 + 11, 2**200 + 5)
INDICES = (0, 1, 2, 61, 999, 10**6, 2**32 - 1, 2**32, 2**33 + 5)


@pytest.mark.parametrize("seed", SEEDS)
def test_each_runs_state_is_default_rngs(seed):
    states = run_states(seed, INDICES)
    for k, (state, inc) in zip(INDICES, states):
        ref = np.random.default_rng([seed, k]).bit_generator.state["state"]
        assert (state, inc) == (ref["state"], ref["inc"]), (seed, k)


def test_each_runs_draws_are_default_rngs():
    indices = list(range(40)) + [2**32 + 1]
    for k, rng in zip(indices, run_generators(2026, indices)):
        ref = np.random.default_rng([2026, k])
        got = (rng.uniform(0, 1), rng.normal(1, 2), rng.lognormal(0, 1), rng.integers(5))
        assert got == (ref.uniform(0, 1), ref.normal(1, 2), ref.lognormal(0, 1),
                       ref.integers(5)), k


def test_a_batch_draws_each_run_as_it_draws_alone():
    spec = SweepSpec(runs=100, seed=11, model="linear", controller="msac",
                     vary={"joints.stiffness": Distribution("uniform", (300.0, 700.0)),
                           "links.mass": Distribution("normal", (1.5, 0.1)),
                           "joints.damping": Distribution("lognormal", (-3.0, 0.5)),
                           "settings.kv": Distribution("choice", (10.0, 20.0, 30.0)),
                           "gravity": Distribution("fixed", (9.81,))})
    indices = range(37, 100)
    assert _draws(spec, indices) == [_draw(spec, k) for k in indices]


def test_a_negative_seed_entry_is_refused():
    with pytest.raises(ValueError, match=r"^a seed's entries must be >= 0; got -1$"):
        run_states(-1, [0])
