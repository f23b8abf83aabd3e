r"""Threshold oracles: phase -1 exactly on the codes with ``q(code) < q_y``.

Construction (Grover Adaptive Search style: Gilliam, Woerner, Gonciulea, *Grover Adaptive
Search for Constrained Polynomial Binary Optimization*, Quantum 5, 428 (2021)):

1. **encode** ``|x>|0>_val -> e^{-i psi(x)} |x>|v(x) mod 2^m>``, ``v(x) = q(x) - q_y``:
   ``H`` on the ``m`` value qubits, a diagonal phase ``exp(2 pi i j v(x) / 2^m)`` on
   ``|x>|j>``, then the inverse QFT on the value register;
2. ``Z`` on the value register's sign qubit (its most significant bit, two's complement);
3. **uncompute**: the inverse of step 1.

The diagonal phase is compiled in the *parity (Walsh) basis*. Writing
``v(x) = sum_S w_S z_S(x)`` with ``z_S = prod_{i in S} (-1)^{x_i}`` and ``j_b = (1 - z_b)/2``,

.. math:: 2\pi j v / 2^m = \sum_b \theta_b v/2 - \sum_b\sum_S (\theta_b w_S / 2) z_b z_S,
   \qquad \theta_b = 2\pi 2^b / 2^m .

The first sum depends on ``x`` only; the uncompute step removes it again, so it is left
out (that is the phase ``psi``). Each remaining factor ``exp(-i theta_b w_S/2 Z_b Z_S)`` is
an ``RZ(theta_b w_S)`` on value qubit ``b`` after CNOTs fold the parity of ``S`` into it.
The parities are visited in Gray-code order, so consecutive ones differ by one CNOT.

* ``table``: ``S`` ranges over all subsets of the index qubits: ``m 2^n`` CNOTs per
  encoding, growing with N.
* ``separable``: each term on one or two variables contributes only the subsets of its
  own qubits: ``m sum_t 2^{k_t}`` CNOTs, ``k_t <= 2 ceil(log2 L)``; polynomial in the number
  of variables and levels, independent of N.

The threshold enters only through the constant term ``w_{}`` (one ``RZ`` per value
qubit), so a circuit built with a :class:`~qiskit.circuit.Parameter` threshold is
transpiled once and bound per round.

:class:`ThresholdOracleGate` is the oracle as a Qiskit ``Gate`` (its definition built on
first use from :func:`encoder`); :func:`threshold_oracle` returns a circuit holding one.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from qiskit.circuit import (
    Gate,
    Parameter,
    ParameterExpression,
    QuantumCircuit,
    QuantumRegister,
    Qubit,
)
from qiskit.circuit.library import QFTGate

from .._validation import ArgumentTypeError
from .encoding import QuantizedCost


def walsh_coefficients(values: np.ndarray) -> np.ndarray:
    """``w_S = 2^-k sum_x v(x) (-1)^{popcount(S & x)}`` for a table over ``k`` bits (fast WHT)."""
    w = np.asarray(values, dtype=float).copy()
    n = w.size
    if n & (n - 1):
        raise ValueError("walsh_coefficients: table size must be a power of two")
    h = 1
    while h < n:
        w = w.reshape(-1, 2, h)
        a = w[:, 0, :] + w[:, 1, :]
        b = w[:, 0, :] - w[:, 1, :]
        w = np.stack([a, b], axis=1).reshape(-1)
        h *= 2
    return np.asarray(w / n)


def _gray(k: int) -> npt.NDArray[np.int64]:
    i = np.arange(2**k, dtype=np.int64)
    g: npt.NDArray[np.int64] = i ^ (i >> 1)
    return g


def parity_terms(cost: QuantizedCost) -> list[tuple[int, float]]:
    """``[(mask over index qubits, w_S)]`` for ``q(x)`` (without the threshold), in walk order.

    The constant term (mask 0) comes first. Zero coefficients are dropped.
    """
    acc: dict[int, float] = {}
    order: list[int] = []
    if cost.kind == "table":
        assert cost.table is not None  # kind "table" always comes with its table
        w = walsh_coefficients(cost.table.astype(float))
        n = cost.layout.num_qubits
        for g in _gray(n):
            acc[int(g)] = w[g]
            order.append(int(g))
    else:
        for t in cost.terms:
            k = len(t.qubits)
            w = walsh_coefficients(t.table.astype(float))
            for g in _gray(k):
                mask = 0
                for j in range(k):
                    if (g >> j) & 1:
                        mask |= 1 << t.qubits[j]
                if mask not in acc:
                    acc[mask] = 0.0
                    order.append(mask)
                acc[mask] += w[g]
    if 0 not in acc:
        acc[0] = 0.0
        order.insert(0, 0)
    order.remove(0)
    out = [(0, acc[0])]
    out += [(m, acc[m]) for m in order if abs(acc[m]) > 1e-12]
    return out


def _registers(cost: QuantizedCost) -> tuple[list[QuantumRegister], QuantumRegister]:
    idx = [QuantumRegister(r.size, r.name) for r in cost.layout.registers if r.size > 0]
    val = QuantumRegister(cost.value_bits, "val")
    return idx, val


def phase_encoding(cost: QuantizedCost, threshold: int | float | ParameterExpression) -> QuantumCircuit:
    """The diagonal ``exp(2 pi i j (q(x) - q_y) / 2^m)`` on ``|x>|j>`` (x-only phases dropped).

    ``threshold`` is the integer ``q_y`` (or a Parameter standing for it).
    """
    idx, val = _registers(cost)
    qc = QuantumCircuit(*idx, val, name="phase(q-y)")
    index_qubits = [q for r in idx for q in r]
    m = cost.value_bits
    terms = parity_terms(cost)
    w0 = terms[0][1]
    for b in range(m):
        theta = 2 * np.pi * 2**b / 2**m
        # constant term, with the threshold folded in: w_{} - q_y
        qc.rz(theta * (w0 - threshold), val[b])
        cur = 0
        for mask, w in terms[1:]:
            ang = theta * w
            # RZ(a + 2 pi) = -RZ(a): a global phase, undone by the uncompute step
            ang = (ang + np.pi) % (2 * np.pi) - np.pi
            if abs(ang) < 1e-12:
                continue
            _fold_parity(qc, cur ^ mask, index_qubits, val[b])
            cur = mask
            qc.rz(ang, val[b])
        _fold_parity(qc, cur, index_qubits, val[b])  # back to the bare value qubit
    return qc


def _fold_parity(qc: QuantumCircuit, mask: int, index_qubits: Sequence[Qubit], target: Qubit) -> None:
    """CNOT every index qubit in ``mask`` onto ``target`` (toggles those bits of its parity)."""
    i = 0
    while mask:
        if mask & 1:
            qc.cx(index_qubits[i], target)
        mask >>= 1
        i += 1


def encoder(cost: QuantizedCost, threshold: int | float | ParameterExpression) -> QuantumCircuit:
    """``|x>|0> -> e^{-i psi(x)} |x>|q(x) - q_y mod 2^m>`` (H, phase encoding, inverse QFT)."""
    idx, val = _registers(cost)
    qc = QuantumCircuit(*idx, val, name="encode(q-y)")
    qc.h(val)
    qc.compose(phase_encoding(cost, threshold), inplace=True)
    qc.append(QFTGate(cost.value_bits).inverse(), val)
    return qc


def _check_threshold(cost: QuantizedCost, threshold: int | float | ParameterExpression) -> int | ParameterExpression:
    """The integer ``q_y`` (checked against the cost's range), or the Parameter as given."""
    if isinstance(threshold, ParameterExpression):
        return threshold
    if isinstance(threshold, (bool, np.bool_)) or not isinstance(threshold, numbers.Real):
        raise ArgumentTypeError(f"threshold: expected an integer q_y (or from_cost=...), got {threshold!r}")
    if isinstance(threshold, numbers.Integral):
        q_y = int(threshold)
    else:
        v = float(threshold)
        if not (math.isfinite(v) and v.is_integer()):
            raise ValueError(f"threshold: expected an integer q_y (or from_cost=...), got {threshold}")
        q_y = int(v)
    if not cost.q_lo - 1 <= q_y <= cost.q_hi:
        raise ValueError(f"threshold: q_y must lie in [{cost.q_lo - 1}, {cost.q_hi}], got {q_y}")
    return q_y


def _oracle_definition(cost: QuantizedCost, threshold: int | float | ParameterExpression) -> QuantumCircuit:
    """encode, ``Z`` on the sign qubit, uncompute: the body of :class:`ThresholdOracleGate`."""
    idx, val = _registers(cost)
    enc = encoder(cost, threshold)
    qc = QuantumCircuit(*idx, val, name="oracle")
    label = f"y={threshold}"
    g = enc.to_gate(label=f"encode q-{label}")
    g_inv = g.inverse()
    g_inv.label = f"uncompute q-{label}"
    qc.append(g, qc.qubits)
    qc.z(val[-1], label="sign")
    qc.append(g_inv, qc.qubits)
    return qc


def _identity_gate(num_qubits: int, name: str) -> Any:
    """A gate with an empty definition (the even powers of an involution)."""
    return QuantumCircuit(num_qubits, name=name).to_gate()


class ThresholdOracleGate(Gate):  # type: ignore[misc]  # qiskit ships no type information
    r"""The threshold oracle ``O_y``: ``|x>|0>_val -> (-1)^[q(x) < q_y] |x>|0>_val``, as a gate.

    Acts on ``cost.layout.num_qubits`` index qubits (the layout's registers, least
    significant first) followed by ``cost.value_bits`` value qubits (the ancillas, which it
    returns to ``|0>``; the sign qubit is the last). ``params == [threshold]``: the integer
    ``q_y`` (in ``[q_lo - 1, q_hi]``) or a :class:`~qiskit.circuit.Parameter`, which
    :meth:`~qiskit.circuit.QuantumCircuit.assign_parameters` binds through any circuit
    holding the gate.

    The definition is built on first use, like the gates of :mod:`qiskit.circuit.library`:
    an ``encode`` gate (:func:`encoder`), ``Z`` on the sign qubit and the ``encode`` gate's
    inverse, the same gates :func:`threshold_oracle` always built. ``O_y = U Z U^dagger``
    is Hermitian, so :meth:`inverse` is the gate itself (exactly, global phase included)
    and :meth:`power` of an integer is the gate or the identity.
    """

    def __init__(self, cost: QuantizedCost, threshold: int | float | ParameterExpression,
                 label: str | None = None):
        q_y = _check_threshold(cost, threshold)
        super().__init__("threshold_oracle", cost.layout.num_qubits + cost.value_bits, [q_y], label=label)
        self.cost = cost

    @property
    def threshold(self) -> int | float | ParameterExpression:
        """``q_y``: the integer threshold, or the Parameter standing for it (while unbound)."""
        t: int | float | ParameterExpression = self.params[0]
        return t

    @property
    def num_index_qubits(self) -> int:
        """Index qubits: the gate's first qubits."""
        n: int = self.cost.layout.num_qubits
        return n

    @property
    def num_value_qubits(self) -> int:
        """Value qubits (ancillas): the gate's last qubits, the sign qubit last of all."""
        m: int = self.cost.value_bits
        return m

    def _define(self) -> None:
        self.definition = _oracle_definition(self.cost, self.params[0])

    def inverse(self, annotated: bool = False) -> ThresholdOracleGate:
        """``O_y^dagger = O_y`` exactly (``U Z U^dagger`` is Hermitian): a copy of the gate."""
        return ThresholdOracleGate(self.cost, self.params[0], label=self.label)

    def power(self, exponent: float, annotated: bool = False) -> Any:
        """``O_y^k``: the gate for odd integers ``k``, the identity for even ones (``O_y^2 = I``)."""
        if not annotated and float(exponent).is_integer():
            if int(exponent) % 2:
                return ThresholdOracleGate(self.cost, self.params[0], label=self.label)
            return _identity_gate(self.num_qubits, f"{self.name}^{int(exponent)}")
        return super().power(exponent, annotated)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, ThresholdOracleGate) and other.cost is self.cost:
            same: bool = self.params == other.params
            return same
        eq: bool = super().__eq__(other)
        return eq


def threshold_oracle(cost: QuantizedCost, threshold: int | float | Parameter | None = None, *,
                     from_cost: float | None = None) -> QuantumCircuit:
    """Phase oracle ``|x>|0> -> (-1)^[q(x) < q_y] |x>|0>`` on the index and value registers.

    Give the integer threshold ``q_y`` (or a :class:`~qiskit.circuit.Parameter`), or a cost
    with ``from_cost=y`` (quantized by :meth:`QuantizedCost.q_of_cost`). Ties, infeasible
    states and unused codes are never marked; the value register (the ancillas) returns
    to ``|0>``.

    The circuit holds one :class:`ThresholdOracleGate` on its registers (the layout's
    index registers, then ``val``); ``circuit.to_gate()`` or ``circuit.data[0].operation``
    gives it as a gate.
    """
    if (threshold is None) == (from_cost is None):
        raise ValueError("threshold_oracle: give exactly one of threshold (integer) or from_cost")
    if from_cost is not None:
        threshold = cost.q_of_cost(from_cost)
    assert threshold is not None  # exactly one of threshold and from_cost, checked above
    gate = ThresholdOracleGate(cost, threshold)
    q_y = gate.threshold
    idx, val = _registers(cost)
    qc = QuantumCircuit(*idx, val, name="oracle")
    qc.append(gate, qc.qubits)
    qc.metadata = {"threshold": q_y if not isinstance(q_y, ParameterExpression) else str(q_y),
                   "strategy": cost.kind, "resolution": cost.resolution, "value_bits": cost.value_bits}
    return qc
