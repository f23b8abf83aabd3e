r"""What Aer runs: the Grover iterate in the form Aer simulates fastest, proven equal to the
gate-level iterate.

The gate-level threshold oracle (:mod:`.oracles`) encodes ``q(x) - q_y`` into the value
register with a ladder of CNOTs and ``RZ`` rotations in the parity basis (``m 2^n`` CNOTs
for a table oracle); on a statevector simulator that ladder is thousands of passes over
the state. Its action is a diagonal unitary. :func:`diagonal_iterate` keeps every other
gate of the iterate as it is (``H`` on the value register, the inverse QFT, the sign
``Z``, the uncompute step, the diffusion ``A (2|0><0| - I) A^dagger``) and hands Aer the
phase block as diagonals: the phase

.. math:: |x\rangle|j\rangle \mapsto e^{2\pi i\, j\, q(x) / 2^m} |x\rangle|j\rangle
   = \prod_b e^{2\pi i\, j_b\, (2^b q(x) \bmod 2^m) / 2^m} |x\rangle|j\rangle

factorizes over the value bits ``j_b``, so it is ``m`` commuting
:class:`~qiskit.circuit.library.DiagonalGate` s, one on the index qubits and value qubit ``b``
(``m 2^{n+1}`` phases in all instead of ``2^{n+m}``: the Python-side copies and Aer's
conversion of the phase lists, which dominated a run's wall time, shrink by ``2^{m-1}/m``),

followed by one phase gate per value qubit for the threshold,
``|j> -> exp(-2 pi i j q_y / 2^m) |j>`` (the threshold stays a
:class:`~qiskit.circuit.Parameter`, bound per round). The gate-level encoding differs from
this one by phases that depend on ``x`` only, which cancel between the encode and the
uncompute step, so the two oracles, and the two iterates, are the same unitary:
``tests/test_aer_forms.py`` checks them equal as operators on every basis state of small
instances, table and separable, with unused codes.
"""

from __future__ import annotations

import math

import numpy as np
from qiskit.circuit import Parameter, ParameterExpression, QuantumCircuit, QuantumRegister
from qiskit.circuit.library import DiagonalGate, QFTGate

from .encoding import QuantizedCost
from .grover import diffusion, state_preparation

__all__ = ["diagonal_oracle", "diagonal_iterate", "DIAGONAL_MAX_QUBITS"]

#: the largest index + value register handed to Aer as one diagonal (2^k phases held in memory)
DIAGONAL_MAX_QUBITS = 24


def _registers(cost: QuantizedCost) -> tuple[list[QuantumRegister], QuantumRegister]:
    idx = [QuantumRegister(r.size, r.name) for r in cost.layout.registers if r.size > 0]
    return idx, QuantumRegister(cost.value_bits, "val")


def _phase_tables(cost: QuantizedCost) -> list[np.ndarray]:
    """Per value bit ``b``: ``exp(2 pi i j_b (2^b q(x) mod 2^m) / 2^m)`` with index ``x + 2^n j_b``
    (index qubits least significant, then value qubit ``b``)."""
    n, m = cost.layout.num_qubits, cost.value_bits
    if n + m > DIAGONAL_MAX_QUBITS:
        raise ValueError(f"diagonal form: {n + m} qubits exceed DIAGONAL_MAX_QUBITS = {DIAGONAL_MAX_QUBITS}")
    q = np.asarray(cost.q_of_codes(np.arange(2**n)), dtype=np.int64)
    ones = np.ones(2**n, dtype=complex)
    out = []
    for b in range(m):
        k = np.mod(q * (1 << b), 2**m)  # exact integer phase index: no rounding of large 2^b q
        out.append(np.concatenate([ones, np.exp(2j * math.pi * k / 2**m)]))
    return out


def diagonal_oracle(cost: QuantizedCost, threshold: int | float | ParameterExpression) -> QuantumCircuit:
    """The threshold oracle ``|x>|0> -> (-1)^[q(x) < q_y] |x>|0>`` with its phase block as one diagonal.

    Same unitary as :func:`qtraj.quantum.threshold_oracle` (see the module docstring).
    """
    idx, val = _registers(cost)
    m = cost.value_bits
    enc = QuantumCircuit(*idx, val, name="encode(q-y) diagonal")
    enc.h(val)
    index = enc.qubits[: cost.layout.num_qubits]
    for b, table in enumerate(_phase_tables(cost)):
        enc.append(DiagonalGate(table.tolist()), [*index, val[b]])
    for b in range(m):
        enc.p(-2 * math.pi * 2**b / 2**m * threshold, val[b])
    enc.append(QFTGate(m).inverse(), val)
    qc = QuantumCircuit(*idx, val, name="oracle (diagonal form)")
    qc.compose(enc, inplace=True, copy=False)
    qc.z(val[-1])
    qc.compose(enc.inverse(), inplace=True, copy=False)
    return qc


def diagonal_iterate(cost: QuantizedCost, threshold: int | float | Parameter,
                     prep: QuantumCircuit | None = None) -> QuantumCircuit:
    """``G = D O_y`` with the oracle of :func:`diagonal_oracle` and the package's diffusion."""
    prep = state_preparation(cost.layout) if prep is None else prep
    oracle = diagonal_oracle(cost, threshold)
    qc = QuantumCircuit(*oracle.qregs, name="G (diagonal form)")
    qc.compose(oracle, inplace=True, copy=False)
    qc.compose(diffusion(cost.layout, prep), qc.qubits[: cost.layout.num_qubits], inplace=True, copy=False)
    return qc
