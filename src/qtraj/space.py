"""Search spaces: finite products of per-variable value sets (paper, Section 3).

A :class:`SearchSpace` with ``D`` free variables, variable ``k`` taking one of the
``L_k`` values ``values[k][0..L_k-1]``, has ``N = L_0 * L_1 * ... * L_{D-1}`` states.

**Index order (stated once, here, and used everywhere in qtraj).** A state is
identified by its *digits* ``(d_0, ..., d_{D-1})``, ``0 <= d_k < L_k``, and by its
*index*

    index = d_0 + L_0 * (d_1 + L_1 * (d_2 + ... + L_{D-2} * d_{D-1}))

so variable 0 is the least significant digit. This matches Qiskit's little-endian
convention: in the quantum circuits the register of variable 0 holds the lowest
qubits, and inside each variable's register qubit 0 is the least significant bit
of the digit.

Indices are ``numpy.int64`` while ``N <= 2**62``; beyond that (the paper's
Example C has ``201**12 ~ 4.4e27`` states) they are Python integers in object
arrays, so indexing and sampling work for any ``N``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from ._limits import MAX_LEVELS, SizeLimitError, check_memory, fmt_count
from ._validation import ArgumentTypeError, as_generator, check_float, check_int, check_positive_int

_INT64_LIMIT = 2**62

FloatArray = npt.NDArray[np.float64]


class SearchSpace:
    """A finite product of per-variable value sets (mixed radix).

    Parameters
    ----------
    values:
        One 1-D sequence of floats per free variable: the values that variable may take.
        Values must be finite and distinct within a variable; their order defines the
        digit (``values[k][d]`` is digit ``d`` of variable ``k``).
    names:
        Optional names, one per variable (default ``v0, v1, ...``).
    """

    def __init__(self, values: Sequence[Any], names: Sequence[str] | None = None):
        if isinstance(values, np.ndarray) and values.ndim == 1:
            raise TypeError("values: expected one sequence of values per variable")
        vals = []
        for k, v in enumerate(values):
            a = np.array(v, dtype=float).reshape(-1)
            if a.size == 0:
                raise ValueError(f"values[{k}]: a variable needs at least one value")
            if not np.all(np.isfinite(a)):
                raise ValueError(f"values[{k}]: values must be finite")
            if np.unique(a).size != a.size:
                raise ValueError(f"values[{k}]: values must be distinct")
            a.setflags(write=False)
            vals.append(a)
        if not vals:
            raise ValueError("values: a search space needs at least one variable")
        self._values = tuple(vals)
        if names is None:
            names = [f"v{k}" for k in range(len(vals))]
        names = [str(n) for n in names]
        if len(names) != len(vals):
            raise ValueError(f"names: expected {len(vals)} names, got {len(names)}")
        self._names = tuple(names)
        self._levels = tuple(int(a.size) for a in vals)
        self._size = math.prod(self._levels)
        strides = [1]
        for L in self._levels[:-1]:
            strides.append(strides[-1] * L)
        self._strides = tuple(strides)

    # ------------------------------------------------------------------ basics
    @classmethod
    def uniform(
        cls,
        lows: Sequence[float] | FloatArray,
        highs: Sequence[float] | FloatArray,
        levels: int | Sequence[int],
        names: Sequence[str] | None = None,
    ) -> SearchSpace:
        """Evenly spaced values ``linspace(low_k, high_k, levels_k)`` per variable."""
        lows = list(lows)
        highs = list(highs)
        if len(lows) != len(highs):
            raise ValueError("lows and highs must have the same length")
        if isinstance(levels, (int, np.integer)):
            levels = [int(levels)] * len(lows)
        levels = [check_positive_int("levels", L) for L in levels]
        if len(levels) != len(lows):
            raise ValueError(f"levels: expected {len(lows)} entries, got {len(levels)}")
        # linspace, its rounded copy and the kernels' per-level tables: ~32 bytes a level
        check_memory(f"levels={max(levels):,} (the grid's value sets)", 32 * sum(levels),
                     hint="use fewer levels")
        vals: list[list[float] | FloatArray] = []
        for lo, hi, L in zip(lows, highs, levels, strict=True):
            if L == 1:
                vals.append([0.5 * (lo + hi)])
            else:
                if not hi > lo:
                    raise ValueError(f"bounds: need high > low, got [{lo}, {hi}]")
                # rounded to 12 decimals so that grid values print as written (0.2, not 0.2000000000000001)
                vals.append(np.round(np.linspace(lo, hi, L), 12))
        return cls(vals, names)

    @property
    def values(self) -> tuple[np.ndarray, ...]:
        """The value set of each variable (read-only arrays)."""
        return self._values

    @property
    def names(self) -> tuple[str, ...]:
        return self._names

    @property
    def levels(self) -> tuple[int, ...]:
        """``L_k``, the number of values of each variable."""
        return self._levels

    @property
    def ndim(self) -> int:
        """Number of free variables ``D``."""
        return len(self._levels)

    @property
    def size(self) -> int:
        """``N``, the number of states (a Python int, exact for any size)."""
        return self._size

    @property
    def strides(self) -> tuple[int, ...]:
        """Index weight of each variable's digit: ``stride_k = L_0 * ... * L_{k-1}``."""
        return self._strides

    @property
    def small(self) -> bool:
        """True when indices fit comfortably in int64 (``N <= 2**62``)."""
        return self._size <= _INT64_LIMIT

    @property
    def bounds(self) -> tuple[tuple[float, float], ...]:
        return tuple((float(v.min()), float(v.max())) for v in self._values)

    def __len__(self) -> int:
        if self._size > np.iinfo(np.int64).max:
            raise OverflowError("len() of a search space this large; use .size")
        return self._size

    def __repr__(self) -> str:
        lv = "x".join(str(L) for L in self._levels)
        return f"SearchSpace(N={self._size:,} = {lv}, names={list(self._names)})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SearchSpace):
            return NotImplemented
        return self._names == other._names and all(
            a.shape == b.shape and np.array_equal(a, b)
            for a, b in zip(self._values, other._values, strict=True)
        ) if self.ndim == other.ndim else False

    __hash__ = None  # type: ignore[assignment]

    # ------------------------------------------------------------- index maths
    def _as_index_array(self, index: Any) -> np.ndarray:
        idx = np.asarray(index)
        if self.small and idx.dtype != object:
            if not np.issubdtype(idx.dtype, np.integer):
                raise ArgumentTypeError(f"index: expected integers, got dtype {idx.dtype}")
            if idx.size and (idx.min() < 0 or idx.max() >= self._size):
                raise ValueError(f"index: must lie in [0, {self._size}), got {idx.min()}..{idx.max()}")
            return idx.astype(np.int64, copy=False)
        # Python ints (object arrays): check each one exactly before any conversion, so that
        # neither a float (1.5) nor an int beyond int64 is truncated or overflows on the way
        idx = np.asarray(index, dtype=object)
        flat = idx.reshape(-1)
        for i in flat:
            if not isinstance(i, (int, np.integer)) or isinstance(i, (bool, np.bool_)):
                raise ArgumentTypeError(f"index: expected integers, got {type(i).__name__}")
            if i < 0 or i >= self._size:
                raise ValueError(f"index: must lie in [0, {self._size}), got {i}")
        if self.small:
            return np.array([int(i) for i in flat], dtype=np.int64).reshape(idx.shape)
        return np.array([int(i) for i in flat], dtype=object).reshape(idx.shape)

    def _check_digits(self, digits: Any) -> np.ndarray:
        """``digits`` (..., D) as int64, every digit checked against its variable's range."""
        d = np.asarray(digits)
        if d.shape[-1:] != (self.ndim,):
            raise ValueError(f"digits: last axis must have length {self.ndim}, got shape {d.shape}")
        if d.dtype == object:  # Python ints: an exact range check needs no int64 conversion first
            if not all(isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))
                       for v in d.reshape(-1)):
                raise ArgumentTypeError("digits: expected integers, got a non-integer entry")
        elif not np.issubdtype(d.dtype, np.integer):
            raise ArgumentTypeError(f"digits: expected integers, got dtype {d.dtype}")
        for k, L in enumerate(self._levels):
            dk = d[..., k]
            if dk.size and (dk.min() < 0 or dk.max() >= L):
                bad = dk.min() if dk.min() < 0 else dk.max()
                raise ValueError(f"digits: digit k must lie in [0, L_k); variable {k} ({self._names[k]!r}) "
                                 f"has L_{k} = {L}, got {int(bad)}")
        return d.astype(np.int64)

    def digits(self, index: Any) -> np.ndarray:
        """Digits ``(..., D)`` (int64) of the state(s) ``index``."""
        idx = self._as_index_array(index)
        out = np.empty(idx.shape + (self.ndim,), dtype=np.int64)
        rem = idx.copy()
        for k, L in enumerate(self._levels):
            if self.small:
                rem, d = np.divmod(rem, L)
            else:
                q = np.empty(rem.shape, dtype=object)
                d = np.empty(rem.shape, dtype=np.int64)
                for j, r in np.ndenumerate(rem):
                    q[j], d[j] = divmod(r, L)
                rem = q
            out[..., k] = d
        return out

    def index(self, digits: Any) -> np.ndarray:
        """Index of the state(s) with the given digits ``(..., D)``."""
        d = self._check_digits(digits)
        if self.small:
            idx: np.ndarray = (d * np.array(self._strides, dtype=np.int64)).sum(axis=-1)
            return idx
        out = np.zeros(d.shape[:-1], dtype=object)
        for k, s in enumerate(self._strides):
            out = out + d[..., k].astype(object) * s
        return out

    def values_of_digits(self, digits: Any) -> np.ndarray:
        """Variable values ``(..., D)`` (float) for digits ``(..., D)`` (each in ``[0, L_k)``)."""
        d = self._check_digits(digits)
        out = np.empty(d.shape, dtype=float)
        for k, v in enumerate(self._values):
            out[..., k] = v[d[..., k]]
        return out

    def to_values(self, index: Any) -> np.ndarray:
        """Variable values ``(..., D)`` of the state(s) ``index``."""
        return self.values_of_digits(self.digits(index))

    def digits_of_values(self, values: Any, atol: float = 1e-9) -> np.ndarray:
        """Digits of states given by their values; every value must lie on the grid."""
        atol = check_float("atol", atol, minimum=0.0)
        x = np.asarray(values, dtype=float)
        if x.shape[-1:] != (self.ndim,):
            raise ValueError(f"values: last axis must have length {self.ndim}, got shape {x.shape}")
        out = np.empty(x.shape, dtype=np.int64)
        for k, v in enumerate(self._values):
            dist = np.abs(x[..., k, None] - v)
            d = np.argmin(dist, axis=-1)
            # "not <= atol" (not "> atol"): a NaN value is off every grid
            if not np.all(np.take_along_axis(dist, d[..., None], -1) <= atol):
                raise ValueError(f"values: variable {self._names[k]!r} has a value off its grid")
            out[..., k] = d
        return out

    def index_of_values(self, values: Any, atol: float = 1e-9) -> np.ndarray:
        return self.index(self.digits_of_values(values, atol))

    # ----------------------------------------------------------- enumeration
    def chunks(self, chunk_size: int = 1 << 20) -> Iterator[tuple[int, int]]:
        """Consecutive index ranges ``[start, stop)`` covering all N states."""
        chunk_size = check_positive_int("chunk_size", chunk_size)
        for start in range(0, self._size, chunk_size):
            yield start, min(start + chunk_size, self._size)

    def digits_range(self, start: int, stop: int) -> np.ndarray:
        """Digits of the consecutive states ``start .. stop-1`` (stop - start rows)."""
        start = check_int("start", start, 0, self._size)
        stop = check_int("stop", stop, 0, self._size)
        if not 0 <= start <= stop <= self._size:
            raise ValueError(f"range [{start}, {stop}) is not inside [0, {self._size}]")
        n = stop - start
        out = np.empty((n, self.ndim), dtype=np.int64)
        if n == 0:
            return out
        first = self.digits(np.array([start], dtype=object if not self.small else np.int64))[0]
        # carry-free vectorised decode of start + arange(n): decode the offset, add, propagate
        off = np.arange(n, dtype=np.int64)
        carry = np.zeros(n, dtype=np.int64)
        for k, L in enumerate(self._levels):
            off, dk = np.divmod(off, L)
            s = dk + first[k] + carry
            carry = s // L
            out[:, k] = s - carry * L
        return out

    # --------------------------------------------------------------- sampling
    def sample(self, n: int, rng: Any = None) -> np.ndarray:
        """``n`` distinct states, uniformly at random, as indices, in draw order.

        Never materialises all N states: indices (or, beyond int64, digits) are drawn
        uniformly and duplicates are redrawn.
        """
        n = check_positive_int("n", n)
        if n > self._size:
            raise ValueError(f"n: cannot draw {n} distinct states from a space of N={self._size}")
        gen = as_generator(rng)
        if self.small and n * 4 > self._size:
            return gen.permutation(self._size)[:n].astype(np.int64)
        got = np.empty((0, self.ndim), dtype=np.int64)
        while got.shape[0] < n:
            m = n - got.shape[0]
            draw = np.stack([gen.integers(0, L, size=m + 8) for L in self._levels], axis=1)
            allrows = np.concatenate([got, draw])
            _, first = np.unique(allrows, axis=0, return_index=True)
            got = allrows[np.sort(first)][:n]
        return self.index(got)

    # ------------------------------------------------------------- refinement
    def refine(
        self,
        center: Any,
        radius: float | Sequence[float] | FloatArray,
        step: float | Sequence[float] | FloatArray,
        names: Sequence[str] | None = None,
        *,
        clip: bool = True,
    ) -> SearchSpace:
        """A finer grid around a state (the second stage of the hybrid methods).

        Variable ``k`` takes the values ``c_k + j * step_k`` for the integers ``j`` with
        ``-radius_k <= j * step_k < radius_k`` (a half-open window), where ``c_k`` is the
        value of variable ``k`` at ``center`` (a state index, or a sequence of D values).
        With ``radius = 0.1`` and ``step = (0.05, 0.05, 0.01, 0.01)`` around the state
        ``(0.90, 0.55, 0.30, 0.10)`` this gives the paper's Example F grid (6400 states).

        ``clip`` (default True): the window is cut to this grid's bounds per variable
        (:attr:`bounds`, the smallest and largest value; a variable with one value keeps
        only that value), keeping the step, so every refined state lies inside this grid's
        box; ``center`` must then lie inside it too. The center itself (``j = 0``) is
        always a value of the refined grid, so the refined grid contains the state
        refined around. ``clip=False``: the window as it is, which may leave the box.
        """
        if np.ndim(center) == 0:
            c = self.to_values(np.array([center], dtype=object if not self.small else np.int64))[0]
        else:
            c = np.asarray(center, dtype=float)
            if c.shape != (self.ndim,):
                raise ValueError(f"center: expected an index or {self.ndim} values, got shape {c.shape}")
            if not np.all(np.isfinite(c)):
                raise ValueError(f"center: values must be finite, got {c.tolist()}")
        r = np.broadcast_to(np.asarray(radius, dtype=float), (self.ndim,))
        h = np.broadcast_to(np.asarray(step, dtype=float), (self.ndim,))
        for name, a in (("radius", r), ("step", h)):
            if not np.all(np.isfinite(a) & (a > 0)):  # NaN and inf included
                raise ValueError(f"{name}: must be finite and positive, got {a.tolist()}")
        vals = []
        for k, (ck, rk, hk) in enumerate(zip(c, r, h, strict=True)):
            ratio = float(rk) / float(hk)  # may be inf (radius 1e300, step 1e-300): only the clipped window is walked
            jmax = math.ceil(ratio - 1e-9) if ratio < 2.0**62 else 2**62
            j_lo, j_hi = -jmax, jmax
            lo, hi = float(self._values[k].min()), float(self._values[k].max())
            tol = 1e-9 * max(1.0, abs(lo), abs(hi))
            if clip:
                if not lo - tol <= ck <= hi + tol:
                    raise ValueError(f"center: variable {self._names[k]!r} has the value {float(ck)!r}, outside "
                                     f"the grid's bounds [{lo!r}, {hi!r}]")
                # only the steps that stay inside [lo, hi] (never an arange over the whole window)
                below = max(float(lo - ck - tol) / float(hk), -(2.0**62))  # finite even for a subnormal step
                above = min(float(hi - ck + tol) / float(hk), 2.0**62)
                j_lo = max(j_lo, min(0, math.ceil(below)))
                j_hi = min(j_hi, max(0, math.floor(above)))
            if j_hi - j_lo + 1 > MAX_LEVELS:
                raise SizeLimitError(f"step: the refined grid would have {fmt_count(j_hi - j_lo + 1)} levels for "
                                     f"variable {self._names[k]!r} (radius {float(rk):g}, step {float(hk):g}); "
                                     f"at most {MAX_LEVELS:,} per variable")
            j = np.arange(j_lo, j_hi + 1)
            jr = j * hk
            keep = ((jr >= -rk - 1e-12) & (jr < rk - 1e-12)) | (j == 0)
            v = np.round(ck + jr[keep], 12)
            if clip:
                v = np.unique(np.clip(v, lo, hi))  # round-off at a bound lands on the bound
            vals.append(v)
        return SearchSpace(vals, names if names is not None else self._names)
