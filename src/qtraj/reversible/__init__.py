"""Reversible fixed-point arithmetic as Qiskit gates, and the contract of a reversible cost.

This package sits below :mod:`qtraj.problems` in the data flow (it imports only Qiskit and
:mod:`qtraj._validation`), so that a problem family can build the circuit that computes its
own cost from the index register (``problems/<family>/arithmetic.py``) while
:mod:`qtraj.quantum` turns any such circuit into a threshold oracle without naming a family.

* :mod:`.cost`: :class:`ReversibleCost`, what a family hands to the generic arithmetic oracle.
"""

from .cost import ReversibleCost

__all__ = ["ReversibleCost"]
