"""The one family of argument validators every public function uses.

Rules (the Cirq / SciPy convention, one place):

* a value of the wrong *type* raises :class:`ArgumentTypeError`, which is both a
  ``TypeError`` and a ``ValueError`` (``except ValueError`` in a CLI and
  ``pytest.raises(TypeError)`` in a test both catch it, as numpy's ``AxisError`` is
  both a ``ValueError`` and an ``IndexError``);
* a value out of range raises ``ValueError``;
* every message starts with the parameter's name and states the accepted range.
"""

from __future__ import annotations

import functools
import inspect
import math
import numbers
from collections.abc import Callable, Sequence
from typing import Any, TypeAlias, TypeVar, cast

import numpy as np

from ._limits import MAX_LEVELS, SizeLimitError

__all__ = [
    "ArgumentTypeError", "RNGLike", "as_generator", "seed_of", "accepts_seed", "check_int", "check_positive_int",
    "check_float", "check_levels",
]

#: what every stochastic function accepts as ``rng``
RNGLike: TypeAlias = "np.random.Generator | int | None"


class ArgumentTypeError(TypeError, ValueError):
    """An argument of the wrong type (a ``TypeError`` that is also a ``ValueError``)."""


def as_generator(rng: Any) -> np.random.Generator:
    """Return a ``numpy.random.Generator`` for ``rng`` (a Generator, an int seed or None)."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or (isinstance(rng, numbers.Integral) and not isinstance(rng, bool)):
        if rng is not None and int(rng) < 0:
            raise ValueError(f"rng: a seed must be a non-negative integer, got {rng}")
        return np.random.default_rng(None if rng is None else int(rng))
    raise ArgumentTypeError(
        f"rng: expected numpy.random.Generator, int seed or None, got {type(rng).__name__}"
    )


def seeded(rng: Any) -> tuple[int | None, np.random.Generator]:
    """``(seed, generator)`` for ``rng``. ``None`` draws a fresh 63-bit seed from the OS
    (recorded in results, so a run without a seed can be repeated with ``rng=seed``); an int
    is its own seed; a Generator is used as given (seed ``None``: not recordable)."""
    if rng is None:
        import secrets

        rng = secrets.randbits(63)
    gen = as_generator(rng)  # first: a bad rng gets as_generator's message, not int()'s
    return seed_of(rng), gen


_F = TypeVar("_F", bound=Callable[..., Any])


def accepts_seed(func: _F) -> _F:
    """Let ``func(..., rng=...)`` also take ``seed=``, the name SciPy and Qiskit use.

    ``seed`` takes what ``rng`` takes (an int, a ``numpy.random.Generator`` or ``None``) and
    means the same; giving both (neither ``None``) raises ``ValueError`` naming the two. The
    wrapper has the attribute ``accepts_seed = True``; its signature is ``func``'s.

    Examples
    --------
    >>> from qtraj import get_problem, random_search
    >>> prob = get_problem("pwl-small", levels=3)
    >>> random_search(prob, 5, seed=1).index == random_search(prob, 5, rng=1).index
    True
    """
    sig = inspect.signature(func)
    if "rng" not in sig.parameters:
        raise TypeError(f"accepts_seed: {func.__qualname__} has no rng parameter")
    names = list(sig.parameters)
    rng_pos = names.index("rng")
    positional = sig.parameters["rng"].kind in (inspect.Parameter.POSITIONAL_ONLY,
                                                inspect.Parameter.POSITIONAL_OR_KEYWORD)

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        if "seed" in kwargs:
            seed = kwargs.pop("seed")
            rng = kwargs.get("rng", args[rng_pos] if positional and len(args) > rng_pos else None)
            if seed is not None and rng is not None:
                raise ValueError(f"seed, rng: give one of them (they are the same), not both (seed={seed!r}, rng={rng!r})")
            if seed is not None:
                if positional and len(args) > rng_pos:
                    args = (*args[:rng_pos], seed, *args[rng_pos + 1:])
                else:
                    kwargs["rng"] = seed
        return func(*args, **kwargs)

    wrapper.accepts_seed = True  # type: ignore[attr-defined]  # the signature shown stays func's (autodoc reads its source)
    return cast(_F, wrapper)


def seed_of(rng: Any) -> int | None:
    """The integer seed behind ``rng`` when it is one, for recording in results."""
    if rng is None or isinstance(rng, np.random.Generator):
        return None
    return int(rng)


def _range_text(minimum: int | float | None, maximum: int | float | None) -> str:
    if minimum is not None and maximum is not None:
        return f"in [{minimum}, {maximum}]"
    if minimum is not None:
        return f">= {minimum}"
    if maximum is not None:
        return f"<= {maximum}"
    return ""


def check_int(name: str, value: Any, minimum: int | None = 1, maximum: int | None = None) -> int:
    """``value`` as an ``int`` in ``[minimum, maximum]`` (either bound may be ``None``)."""
    rng = _range_text(minimum, maximum)
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ArgumentTypeError(f"{name}: expected an integer {rng}, got {value!r}".replace("  ", " "))
    v = int(value)
    if (minimum is not None and v < minimum) or (maximum is not None and v > maximum):
        raise ValueError(f"{name}: expected an integer {rng}, got {v}")
    return v


def check_positive_int(name: str, value: Any, minimum: int = 1) -> int:
    """``value`` as an ``int >= minimum``."""
    return check_int(name, value, minimum)


def check_float(name: str, value: Any, *, minimum: float | None = None, maximum: float | None = None,
                open_minimum: bool = False) -> float:
    """``value`` as a finite ``float`` in the range (``open_minimum``: strictly above ``minimum``)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ArgumentTypeError(f"{name}: expected a finite number, got {value!r}")
    v = float(value)
    low_bad = minimum is not None and (v <= minimum if open_minimum else v < minimum)
    if not math.isfinite(v) or low_bad or (maximum is not None and v > maximum):
        lo = "" if minimum is None else (f"> {minimum}" if open_minimum else f">= {minimum}")
        hi = "" if maximum is None else f"<= {maximum}"
        bounds = " and ".join(s for s in (lo, hi) if s)
        raise ValueError(f"{name}: expected a finite number{' ' + bounds if bounds else ''}, got {value!r}")
    return v


def check_levels(levels: Any, ndim: int, default: Sequence[int] | None = None, *, minimum: int = 1,
                 name: str = "levels") -> list[int]:
    """Levels per variable: ``None`` (``default``), one integer for every variable, or ``ndim`` integers."""
    if levels is None:
        if default is None:
            raise ValueError(f"{name}: required")
        return [int(v) for v in default]
    if isinstance(levels, numbers.Integral) and not isinstance(levels, bool):
        return _levels_capped(name, [check_int(name, levels, minimum)] * ndim)
    if isinstance(levels, (str, bytes)) or not isinstance(levels, (Sequence, np.ndarray)):
        raise ArgumentTypeError(f"{name}: expected an integer >= {minimum} or {ndim} of them, got {levels!r}")
    out = [check_int(name, v, minimum) for v in levels]
    if len(out) != ndim:
        raise ValueError(f"{name}: expected one integer or {ndim} integers, got {len(out)}")
    return _levels_capped(name, out)


def _levels_capped(name: str, out: list[int]) -> list[int]:
    if max(out, default=0) > MAX_LEVELS:
        raise SizeLimitError(f"{name}: at most {MAX_LEVELS:,} per variable, got {max(out):,}")
    return out


def check_floats(name: str, value: Any, ndim: int, *, minimum: float | None = 0.0, open_minimum: bool = True) -> np.ndarray:
    """One finite number for every variable, or ``ndim`` of them (default: each ``> 0``), as a float array."""
    if isinstance(value, (str, bytes)) or isinstance(value, bool):
        raise ArgumentTypeError(f"{name}: expected a number or {ndim} numbers, got {value!r}")
    arr = np.asarray(value, dtype=object).reshape(-1) if np.ndim(value) else np.array([value], dtype=object)
    if arr.size not in (1, ndim):
        raise ValueError(f"{name}: expected one number or {ndim} (one per variable), got {arr.size}")
    out = np.array([check_float(name, v, minimum=minimum, open_minimum=open_minimum) for v in arr.tolist()])
    return np.broadcast_to(out, (ndim,)).copy()


def _int_rule(lo: int, hi: int | None = None) -> Any:
    return lambda name, v: check_int(name, v, lo, hi)


def _float_rule(lo: float | None, hi: float | None = None, open_lo: bool = True) -> Any:
    return lambda name, v: check_float(name, v, minimum=lo, maximum=hi, open_minimum=open_lo)


def _seed_tau(name: str, v: Any) -> float:
    if isinstance(v, numbers.Real) and not isinstance(v, bool) and v == math.inf:
        return math.inf
    return check_float(name, v, minimum=0.0, open_minimum=True)


#: the accepted range of every numeric method option, by keyword (one place; the method
#: functions check their own as well): a refusal names the option and the range. Upper
#: bounds are where a value stops being a setting and becomes a request for unbounded work
#: (a time guard of 10^9 s is 32 years; 4096 chords are past any gain in the length bound).
OPTION_RULES: dict[str, Any] = {
    "max_seconds": _float_rule(0.0, 1e9),
    "n_samples": _int_rule(1),
    "finalists": _int_rule(1),  # capped at N by the searches
    "top_k": _int_rule(1),  # capped at N by the search
    "chunk_size": _int_rule(1),
    "refine_budget": _int_rule(1, 1 << 40),
    "chords": _int_rule(8, 4096),
    "capacity": _int_rule(1, 1 << 30),
    "root_depth": _int_rule(0, 20),
    "batches": _int_rule(1, 1 << 20),
    "tau": _float_rule(0.0, 0.01, open_lo=False),
    "lam": _float_rule(1.0, 100.0),
    "resolution": _float_rule(0.0),
    "max_value_bits": _int_rule(2, 62),
    "max_memory_bytes": _int_rule(1),
    "seed_tau": _seed_tau,
}


def check_options(options: dict[str, Any]) -> None:
    """Check every numeric option in ``options`` that :data:`OPTION_RULES` knows (``None``: the default)."""
    for name, value in options.items():
        rule = OPTION_RULES.get(name)
        if rule is not None and value is not None:
            rule(name, value)
