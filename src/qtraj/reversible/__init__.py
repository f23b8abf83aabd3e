"""Reversible fixed-point arithmetic as Qiskit gates, and the contract of a reversible cost.

This package sits below :mod:`qtraj.problems` in the data flow (it imports only Qiskit,
numpy and :mod:`qtraj._validation`), so that a problem family can build the circuit that
computes its own cost from the index register (``problems/<family>/arithmetic.py``) while
:mod:`qtraj.quantum` turns any such circuit into a threshold oracle without naming a family.

* :mod:`.cost`: :class:`ReversibleCost`, what a family hands to the generic arithmetic oracle.
* :mod:`.gates`: the arithmetic gates (X, CX, CCX, MCX only; each a permutation of basis
  states): constant and register addition, subtraction, multiplication, squaring, absolute
  value, division, square root, comparison.
* :mod:`.permutation`: a classical simulator of such circuits on basis states (bit arithmetic,
  vectorized over a batch of states), to check them on every basis state.
"""

from .cost import ReversibleCost
from .gates import (
    Absolute,
    Add,
    AddConstant,
    Compare,
    CompareConstant,
    Divide,
    Multiply,
    Square,
    SquareRoot,
    Subtract,
    ripple_add,
)
from .permutation import PermutationProgram, compile_permutation, simulate, simulate_many

__all__ = [
    "Absolute", "Add", "AddConstant", "Compare", "CompareConstant", "Divide", "Multiply", "PermutationProgram",
    "ReversibleCost", "Square", "SquareRoot", "Subtract", "compile_permutation", "ripple_add", "simulate",
    "simulate_many",
]
