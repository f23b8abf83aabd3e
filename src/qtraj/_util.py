"""Small shared helpers: random generators, validation."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

RNGLike = "np.random.Generator | int | None"


def as_generator(rng: Any) -> np.random.Generator:
    """Return a ``numpy.random.Generator`` for ``rng`` (a Generator, an int seed or None)."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or isinstance(rng, numbers.Integral):
        if rng is not None and int(rng) < 0:
            raise ValueError(f"rng: a seed must be a non-negative integer, got {rng}")
        return np.random.default_rng(None if rng is None else int(rng))
    raise TypeError(
        f"rng: expected numpy.random.Generator, int seed or None, got {type(rng).__name__}"
    )


def seed_of(rng: Any) -> int | None:
    """The integer seed behind ``rng`` when it is one, for recording in results."""
    if rng is None or isinstance(rng, np.random.Generator):
        return None
    return int(rng)


def check_positive_int(name: str, value: Any, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    if int(value) < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value}")
    return int(value)
