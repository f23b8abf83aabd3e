r"""Cost models of reversible fixed-point arithmetic: Toffolis per operation, and what a family's model declares.

A family whose cost can be computed reversibly (capability ``"arithmetic"``) prices its own
circuit with an :class:`ArithmeticModel` (``problems/<family>/arithmetic_model.py``, reached
through :meth:`qtraj.problems.base.Problem.arithmetic_model`): the operations of its cost in
``b``-bit fixed point, each priced by the Toffoli formulas below, and an exact integer
emulation of the arithmetic that chooses the width. Generic code (the resource estimate)
sees only this interface, never a family.

The formulas (Toffolis of one operation on ``w``-bit words; temporary logical ANDs uncomputed
by measurement, so an AND costs one Toffoli and its uncompute none):

* :func:`toff_add`: in-place addition, ``w - 1`` (Gidney, *Halving the cost of quantum
  addition*, Quantum 2, 74 (2018));
* :func:`toff_linear`: ``sum_k d_k c_k`` over the index bits, ``n (w - 1)``;
* :func:`toff_mult`: schoolbook product, ``b (2a - 1)``;
* :func:`toff_const_mult`: times a classical constant, ``(popcount - 1)(w - 1)``;
* :func:`toff_div`: non-restoring division, ``w (w - 1)`` (Thapliyal et al. 2021);
* :func:`toff_sqrt`: non-restoring square root, ``w (w + 3) / 2`` (Muñoz-Coreas & Thapliyal 2018);
* :func:`toff_compare`: ``x < c`` for a classical ``c``, ``w``.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "ArithmeticModel", "toff_add", "toff_linear", "toff_mult", "toff_const_mult", "toff_div", "toff_sqrt",
    "toff_compare", "fixed", "digits_box", "linear_consts", "box_max",
]

FloatArray = npt.NDArray[np.float64]


# ====================================================================== Toffolis per operation
def toff_add(w: int) -> int:
    """An in-place ``w``-bit addition: ``w - 1`` Toffolis (temporary logical ANDs, uncomputed by
    measurement; Gidney, *Halving the cost of quantum addition*, Quantum 2, 74 (2018))."""
    return max(w - 1, 0)


def toff_linear(n_bits: int, w: int) -> int:
    """``sum_k d_k c_k`` over the index register (classical ``c_k``): one controlled addition of the
    shifted constant per index bit, the constant loaded by CNOTs from the control (Clifford),
    then added: ``n (w - 1)`` (Gidney 2018)."""
    return n_bits * toff_add(w)


def toff_mult(a: int, b: int) -> int:
    """Schoolbook product of an ``a``- and a ``b``-bit register: ``b`` controlled additions of ``a``
    bits, each ``a`` ANDs to copy the addend under the control plus an ``a``-bit addition:
    ``b (2a - 1)`` (Gidney 2018; the ``~2n^2`` of schoolbook multiplication in Gidney, *Windowed
    quantum arithmetic*, arXiv:1905.07682 (2019))."""
    return b * (a + toff_add(a))


def toff_const_mult(w: int, constant_int: int) -> int:
    """A ``w``-bit register times a classical constant: one shifted addition per set bit of the
    constant beyond the first (the first is a copy, Clifford): ``(popcount - 1)(w - 1)``."""
    ones = bin(abs(int(constant_int))).count("1")
    return max(ones - 1, 0) * toff_add(w)


def toff_div(w: int) -> int:
    """A ``w``-bit quotient by non-restoring division: ``w`` add-or-subtract steps of ``w`` bits
    (the choice by CNOTs from the partial remainder's sign): ``w (w - 1)`` (Thapliyal,
    Muñoz-Coreas, Varun, Humble, *Quantum circuit designs of integer division optimizing
    T-count and T-depth*, IEEE TETC 9, 1045 (2021))."""
    return w * toff_add(w)


def toff_sqrt(w: int) -> int:
    """A ``w``-bit root of a ``2w``-bit radicand by the non-restoring algorithm: step ``i`` adds or
    subtracts on ``i + 2`` bits: ``sum_i (i + 1) = w (w + 3) / 2`` (Muñoz-Coreas & Thapliyal,
    *T-count and qubit optimized quantum circuit design of the non-restoring square root
    algorithm*, ACM JETC 14, 36 (2018))."""
    return w * (w + 3) // 2


def toff_compare(w: int) -> int:
    """``x < c`` for a classical ``c``: the carry chain of ``x - c`` (Gidney 2018): ``w`` Toffolis."""
    return w


# ====================================================================== fixed point and the digit box
def fixed(x: float, f: int) -> int:
    """``x`` in fixed point with ``f`` fraction bits, rounded to the nearest integer: ``round(x 2^f)``."""
    return int(round(x * 2**f))


def digits_box(problem: Any) -> tuple[FloatArray, FloatArray, list[int]]:
    """Uniform grids only: per variable the first value, the step and the level count.

    A register value must be an affine function of its digits (``v_k = lo_k + step_k d_k``);
    a non-uniform grid raises ``ValueError`` naming the problem.
    """
    lo, step, L = [], [], []
    for v in problem.space.values:
        d = np.diff(v)
        if v.size > 1 and not np.allclose(d, d[0], rtol=1e-9, atol=1e-12):
            raise ValueError(f"arithmetic oracle: {problem.name}'s grid is not uniform (a register value must be "
                             "an affine function of its digits)")
        lo.append(float(v[0]))
        step.append(float(d[0]) if v.size > 1 else 0.0)
        L.append(int(v.size))
    return np.array(lo), np.array(step), L


def linear_consts(base: FloatArray, basis: FloatArray, lo: FloatArray, step: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``base + sum_k v_k basis[k]`` with ``v_k = lo_k + step_k d_k`` as ``alpha + sum_k d_k beta[k]``."""
    alpha = base + lo @ basis
    beta = step[:, None] * basis
    return alpha, beta


def box_max(alpha: FloatArray, beta: FloatArray, L: Sequence[int]) -> float:
    """The largest ``|alpha + sum_k d_k beta[k]|`` over the digit box (per column, then the max)."""
    span = np.asarray(L, dtype=float)[:, None] - 1
    hi = alpha + np.sum(np.maximum(beta, 0) * span, axis=0)
    lo = alpha + np.sum(np.minimum(beta, 0) * span, axis=0)
    return float(np.max(np.maximum(np.abs(hi), np.abs(lo))))


# ====================================================================== what a family's model declares
class ArithmeticModel(abc.ABC):
    """A family's cost model of its reversible threshold oracle (capability ``"arithmetic"``).

    ``family``: a short name of the arithmetic; ``construction``: one paragraph saying what the
    circuit computes, in order. Subclasses give the float form of the cost the circuit
    evaluates (:meth:`float_cost`, equal to the batch cost), its exact fixed-point emulation
    (:meth:`separated`), the largest register magnitude (:meth:`ranges`) and the Toffolis
    (:meth:`toffolis`); :meth:`precision` chooses the width from them.
    """

    family: str = ""
    construction: str = ""

    @abc.abstractmethod
    def float_cost(self, digits: Sequence[int]) -> float:
        """The cost of the state with these digits, in floating point (the arithmetic the circuit approximates)."""

    @abc.abstractmethod
    def separated(self, best_two: Sequence[Sequence[int]], f: int, best_cost: float) -> bool:
        """True when the fixed-point arithmetic at ``f`` fraction bits ranks ``best_two[0]`` strictly
        before ``best_two[1]`` (``best_cost``: the first's float cost)."""

    @abc.abstractmethod
    def ranges(self, best_cost: float) -> float:
        """The largest magnitude a register holds over the digit box (for the integer bits)."""

    @abc.abstractmethod
    def toffolis(self, w: int, f: int, n: int) -> tuple[int, dict[str, int], int]:
        """Per oracle call at ``w``-bit words (``f`` fraction bits) on ``n`` index qubits:
        ``(toffolis, toffolis by operation, workspace qubits beside the index register)``."""

    def precision(self, best_two: Sequence[Sequence[int]], *, max_fraction_bits: int = 64) -> dict[str, Any]:
        """The smallest fixed-point width at which the arithmetic ranks ``best_two`` apart.

        ``best_two``: the digits of the grid's best state and of its best state of a different
        cost. ``f`` is the smallest number of fraction bits from which on (up to
        ``max_fraction_bits``) the emulated arithmetic (:meth:`separated`) keeps the best state
        strictly first. The integer bits hold :meth:`ranges` and one sign bit.
        """
        if len(best_two) != 2:
            raise ValueError("best_two: expected the digits of two states")
        c1, c2 = (self.float_cost(s) for s in best_two)
        if not c1 < c2:
            raise ValueError(f"best_two: the first state must cost strictly less (got {c1!r} and {c2!r})")
        ok = [self.separated(best_two, f, abs(c1)) for f in range(1, max_fraction_bits + 1)]
        if not ok[-1]:
            raise ValueError(f"arithmetic precision: the best two states are not separated even at {max_fraction_bits} "
                             "fraction bits")
        f0 = max_fraction_bits
        while f0 > 1 and ok[f0 - 2]:
            f0 -= 1
        ibits = math.ceil(math.log2(self.ranges(abs(c1)) + 1)) + 1  # one sign bit
        return {"fraction_bits": f0, "integer_bits": ibits, "word_bits": f0 + ibits,
                "best": [int(x) for x in best_two[0]], "second": [int(x) for x in best_two[1]], "best_cost": c1,
                "second_cost": c2, "gap": c2 - c1, "relative_gap": (c2 - c1) / abs(c1) if c1 else math.inf}
