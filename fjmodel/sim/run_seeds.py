"""The random generators of a batch of a sweep's runs: run k of seed s draws from
``numpy.random.default_rng([s, k])`` (the run is its seed), the seeding of the whole batch
computed at once.

``default_rng([s, k])`` costs ~40 µs, nearly all of it in ``SeedSequence`` (a hash of the
entropy's 32-bit words into a pool of 4, then ``generate_state``: a few dozen operations on
4-word arrays, each a Python-level call) and in building a ``PCG64``. Both are fixed,
published algorithms (NumPy keeps the streams of ``SeedSequence`` and ``PCG64`` across
versions, NEP 19), so here they run as numpy operations on arrays over the batch's runs
(O'Neill's ``seed_seq_fe``, as NumPy implements it: pool of 4 words, no spawn key), and
one ``Generator`` is set to each run's PCG64 state in turn:

    for k, rng in zip(indices, run_generators(seed, indices)):
        value = rng.uniform(a, b)          # == default_rng([seed, k]).uniform(a, b)

A test compares the states with ``default_rng``'s for seeds of one to seven 32-bit words,
index 0 and indices past 2³².
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from functools import lru_cache

import numpy as np

__all__ = ["run_generators", "run_states"]

_POOL = 4                                    # SeedSequence's default pool size
_INIT_A, _MULT_A = 0x43B0D7E5, 0x931E8875    # the entropy's hash
_INIT_B, _MULT_B = 0x8B51F9DD, 0x58F38DED    # generate_state's hash
_MIX_L, _MIX_R = np.uint32(0xCA01F9DD), np.uint32(0x4973F715)
_SHIFT = np.uint32(16)
_MASK32, _MASK128 = 2**32 - 1, 2**128 - 1
_PCG_MULT = 0x2360ED051FC65DA44385DF649FCCF645     # PCG64's 128-bit LCG multiplier


def _words(value: int) -> list[int]:
    """``value``'s 32-bit words, least significant first ([0] for 0), as SeedSequence
    reads an entropy integer."""
    if value < 0:
        raise ValueError(f"a seed's entries must be >= 0; got {value}")
    out = [value & _MASK32]
    value >>= 32
    while value:
        out.append(value & _MASK32)
        value >>= 32
    return out


@lru_cache(maxsize=16)
def _hash_constants(n: int, init: int, mult: int) -> tuple[np.ndarray, np.ndarray]:
    """(XOR, multiplier) of the hash's first n calls, as columns: they do not depend on
    the data (each call XORs the constant in, multiplies it by ``mult``, then multiplies
    the value by it)."""
    xor, mul, c = [], [], init
    for _ in range(n):
        xor.append(c)
        c = (c * mult) & _MASK32
        mul.append(c)
    return (np.array(xor, dtype=np.uint32)[:, None], np.array(mul, dtype=np.uint32)[:, None])


def _hashmix(v: np.ndarray, xor: np.ndarray, mul: np.ndarray) -> np.ndarray:
    v = (v ^ xor) * mul                      # uint32 arithmetic: modulo 2³²
    return v ^ (v >> _SHIFT)


def _mix(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    r = _MIX_L * x - _MIX_R * y
    return r ^ (r >> _SHIFT)


def _pools(entropy: np.ndarray) -> np.ndarray:
    """SeedSequence's pool (4 words × runs) of each column of ``entropy`` (words × runs,
    uint32)."""
    n_words, n_runs = entropy.shape
    xor, mul = _hash_constants(_POOL * _POOL + max(0, n_words - _POOL) * _POOL,
                               _INIT_A, _MULT_A)
    first = np.zeros((_POOL, n_runs), dtype=np.uint32)  # entropy shorter than the pool: 0s
    first[:min(n_words, _POOL)] = entropy[:_POOL]
    pool = _hashmix(first, xor[:_POOL], mul[:_POOL])
    at = _POOL
    for src in range(_POOL):                 # each word mixed into the three others, in turn
        dst = [d for d in range(_POOL) if d != src]
        pool[dst] = _mix(pool[dst], _hashmix(pool[src], xor[at:at + 3], mul[at:at + 3]))
        at += 3
    for src in range(_POOL, n_words):        # entropy beyond the pool: into every word
        pool = _mix(pool, _hashmix(entropy[src], xor[at:at + _POOL], mul[at:at + _POOL]))
        at += _POOL
    return pool


def run_states(seed: int, indices: Sequence[int]) -> list[tuple[int, int]]:
    """The PCG64 (state, inc) of ``default_rng([seed, k])`` for each k of ``indices``.

    Parameters
    ----------
    seed : int
        The sweep's seed, >= 0.
    indices : sequence of int
        The runs, each >= 0.

    Returns
    -------
    list of (int, int)
        ``PCG64().state["state"]``'s ``state`` and ``inc`` of each run.
    """
    head = _words(int(seed))
    rows = [head + _words(int(k)) for k in indices]
    out: list = [None] * len(rows)
    for n_words in sorted({len(r) for r in rows}):      # one pass per entropy length
        at = [i for i, r in enumerate(rows) if len(r) == n_words]
        entropy = np.array([rows[i] for i in at], dtype=np.uint32).T
        pool = _pools(entropy)
        # generate_state(4, uint64): 8 words from the pool, cycled, paired little-endian
        w = _hashmix(pool[[0, 1, 2, 3, 0, 1, 2, 3]], *_hash_constants(8, _INIT_B, _MULT_B))
        w = w.astype(np.uint64)
        pairs = (w[0::2] | (w[1::2] << np.uint64(32))).T.tolist()
        for i, (a, b, c, d) in zip(at, pairs):
            # pcg_setseq_128_srandom_r(initstate = a:b, initseq = c:d)
            inc = ((((c << 64) | d) << 1) | 1) & _MASK128
            state = (inc + ((a << 64) | b)) & _MASK128       # one step from 0 gives inc
            out[i] = ((state * _PCG_MULT + inc) & _MASK128, inc)
    return out


def run_generators(seed: int, indices: Sequence[int]) -> Iterator[np.random.Generator]:
    """A ``Generator`` in the state of ``default_rng([seed, k])`` for each k in turn (one
    object, reset each time: draw from it before taking the next)."""
    bits = np.random.PCG64(0)
    rng = np.random.Generator(bits)
    for state, inc in run_states(seed, indices):
        bits.state = {"bit_generator": "PCG64", "state": {"state": state, "inc": inc},
                      "has_uint32": 0, "uinteger": 0}
        yield rng
