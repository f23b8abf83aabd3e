"""Reversible fixed-point arithmetic as Qiskit gates, and the contract of a reversible cost.

This package sits below :mod:`qtraj.problems` in the data flow (it imports only Qiskit,
numpy and :mod:`qtraj._validation`), so that a problem family can build the circuit that
computes its own cost from the index register (``problems/<family>/arithmetic.py``) while
:mod:`qtraj.quantum` turns any such circuit into a threshold oracle without naming a family.

* :mod:`.cost`: :class:`ReversibleCost`, what a family hands to the generic arithmetic oracle.
* :mod:`.gates`: the arithmetic gates (X, CX, CCX, MCX only; each a permutation of basis
  states): constant and register addition, subtraction, multiplication, squaring, absolute
  value, division, square root, comparison.
* :mod:`.model`: the Toffoli formulas per operation and ``ArithmeticModel``, the cost model
  that sizes an arithmetic oracle where its circuit is too large to build.
* :mod:`.permutation`: a classical simulator of such circuits on basis states (bit arithmetic,
  vectorized over a batch of states), to check them on every basis state.
"""

from typing import TYPE_CHECKING, Any

from .cost import ReversibleCost

if TYPE_CHECKING:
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
        mcx_ladder,
        ripple_add,
    )
    from .permutation import (
        PermutationProgram,
        chain_order,
        compile_permutation,
        simulate,
        simulate_many,
    )

#: names loaded on first use, so that importing the cost models (:mod:`.model`, which every
#: family reaches) does not import Qiskit
_LAZY = {
    **{k: "gates" for k in ("Absolute", "Add", "AddConstant", "Compare", "CompareConstant", "Divide", "Multiply",
                            "Square", "SquareRoot", "Subtract", "mcx_ladder", "ripple_add")},
    **{k: "permutation" for k in ("PermutationProgram", "chain_order", "compile_permutation", "simulate",
                                  "simulate_many")},
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "Absolute", "Add", "AddConstant", "Compare", "CompareConstant", "Divide", "Multiply", "PermutationProgram",
    "ReversibleCost", "Square", "SquareRoot", "Subtract", "chain_order", "compile_permutation", "mcx_ladder", "ripple_add", "simulate",
    "simulate_many",
]
