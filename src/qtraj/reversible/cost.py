"""The contract between a family's reversible cost circuit and the generic arithmetic oracle.

A family that can evaluate its cost reversibly declares the capability ``"arithmetic"`` and
returns a :class:`ReversibleCost` from ``Problem.reversible_cost(...)``. The generic oracle
(:mod:`qtraj.quantum`) composes ``U = compute()``, compares the cost register with a threshold
register, flips the phase where ``valid`` and ``cost < threshold``, and applies ``U^dagger``.

Bit order (stated once): the index register is laid out exactly as
:class:`qtraj.quantum.layout.ProductLayout` lays it out: variable ``k``'s digit ``d_k`` in
``index_bits[k]`` consecutive qubits, least significant first, variables in order. Every
other register is little-endian unsigned (qubit 0 the least significant bit).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol, runtime_checkable


@runtime_checkable
class ReversibleCost(Protocol):
    """What a family's reversible cost is.

    ``compute()`` is a ``QuantumCircuit`` of X, CX, CCX (and multi-controlled X) gates only,
    a permutation of basis states, acting as

        ``|d>_index |0>_cost |0>_valid |0>_work -> |d>_index |c(d)>_cost |v(d)>_valid |g(d)>_work``

    for every digit vector ``d`` with ``0 <= d_k < levels[k]``; its registers are, in this
    order, the index qubits (``sum(index_bits)``, see the module's bit order), ``cost``
    (``word_bits`` qubits), ``valid`` (one qubit: 1 exactly where the state is feasible and
    its fixed-point cost did not saturate), then any workspace. ``emulate(d)`` is the exact
    integer the circuit writes into ``cost`` (``None`` where ``valid`` is 0): the
    specification the circuit is checked against on every basis state. Codes with a digit
    ``>= levels[k]`` are the generic oracle's business (never marked), not the family's.
    """

    levels: tuple[int, ...]
    index_bits: tuple[int, ...]
    word_bits: int
    fraction_bits: int

    def compute(self) -> Any:
        """The circuit ``U`` above (a ``QuantumCircuit``)."""
        ...

    def emulate(self, digits: Sequence[int]) -> int | None:
        """The integer ``U`` writes into ``cost`` for ``digits``, or ``None`` where ``valid = 0``."""
        ...

    def threshold_int(self, y: float) -> int:
        """The integer threshold ``t`` with ``c(d) < t`` exactly where the emulated cost of ``d`` is below ``y``
        (one rule, monotone in ``y``)."""
        ...

    def cost_of_int(self, q: int) -> float:
        """The cost an integer of the cost register stands for (for reports)."""
        ...

    def info(self) -> Mapping[str, Any]:
        """How the width was chosen and what the circuit holds (JSON-ready)."""
        ...
