"""A classical simulator of permutation circuits: X, CX, CCX, MCX (and SWAP) on basis states.

A reversible circuit maps every basis state to one basis state, so it can be checked on
*every* basis state by bit arithmetic instead of a statevector: :func:`simulate` follows one
integer through the circuit, :func:`simulate_many` a whole batch at once (one boolean column
per qubit, vectorized over the batch), fast enough for circuits of hundreds of qubits and
10^5 gates. Integers are little-endian over the circuit's qubits (qubit ``i`` is bit ``i``,
Qiskit's convention).

Gates with a ``definition`` are expanded recursively; anything that is not a permutation
of basis states (a Hadamard, a phase) raises ``ValueError`` naming it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["PermutationProgram", "compile_permutation", "simulate", "simulate_many"]

_SKIP = frozenset({"barrier", "id", "delay", "global_phase"})
_NOT_PERMUTATIONS = frozenset({"h", "u", "u1", "u2", "u3", "p", "rx", "ry", "rz", "s", "sdg", "t", "tdg", "sx", "sxdg",
                               "y", "z", "cz", "cp", "crz", "ch", "cy", "rzz", "rxx", "ryy", "r"})


@dataclass(frozen=True)
class PermutationProgram:
    """A circuit flattened to multi-controlled NOTs: ``ops[i] = (controls, values, target)``
    flips ``target`` where every control qubit ``controls[j]`` holds ``values[j]``."""

    num_qubits: int
    ops: tuple[tuple[tuple[int, ...], tuple[int, ...], int], ...]

    def counts(self) -> dict[str, int]:
        """Gates by number of controls: ``x``, ``cx``, ``ccx``, ``mcx`` (3 or more controls)."""
        out = {"x": 0, "cx": 0, "ccx": 0, "mcx": 0}
        for c, _, _ in self.ops:
            out[("x", "cx", "ccx")[len(c)] if len(c) < 3 else "mcx"] += 1
        return out

    def run(self, bits: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
        """Apply to a boolean matrix ``(batch, num_qubits)`` in place; returns it."""
        if bits.ndim != 2 or bits.shape[1] != self.num_qubits:
            raise ValueError(f"bits: expected shape (batch, {self.num_qubits}), got {bits.shape}")
        cols = [bits[:, q] for q in range(self.num_qubits)]
        for ctrls, vals, t in self.ops:
            if not ctrls:
                np.logical_not(cols[t], out=cols[t])
                continue
            m = cols[ctrls[0]] if vals[0] else ~cols[ctrls[0]]
            for c, v in zip(ctrls[1:], vals[1:], strict=True):
                m = m & (cols[c] if v else ~cols[c])
            np.logical_xor(cols[t], m, out=cols[t])
        return bits


def _flatten(circuit: Any, wires: Sequence[int], out: list[tuple[tuple[int, ...], tuple[int, ...], int]],
             top: str | None = None) -> None:
    for inst in circuit.data:
        op = inst.operation
        qs = [wires[circuit.find_bit(q).index] for q in inst.qubits]
        name = op.name
        if name in _SKIP:
            continue
        outer = top or name
        if getattr(inst, "clbits", ()) or name in ("measure", "reset"):
            raise ValueError(f"circuit: {outer!r} is not a permutation of basis states")
        base = getattr(op, "base_gate", None)
        if name == "x" or (base is not None and base.name == "x" and getattr(op, "num_ctrl_qubits", 0) > 0):
            k = len(qs) - 1
            state = int(getattr(op, "ctrl_state", (1 << k) - 1)) if k else 0
            out.append((tuple(qs[:k]), tuple((state >> j) & 1 for j in range(k)), qs[k]))
            continue
        if name == "swap":
            a, b = qs
            out.extend([((a,), (1,), b), ((b,), (1,), a), ((a,), (1,), b)])
            continue
        definition = op.definition
        if definition is None or name in _NOT_PERMUTATIONS:
            raise ValueError(f"circuit: gate {outer!r} is not a permutation of basis states (X, CX, CCX, MCX, SWAP)")
        _flatten(definition, qs, out, outer)


def compile_permutation(circuit: Any) -> PermutationProgram:
    """``circuit`` (a ``QuantumCircuit`` of X, CX, CCX, MCX, SWAP and gates defined by them)
    as a :class:`PermutationProgram`."""
    ops: list[tuple[tuple[int, ...], tuple[int, ...], int]] = []
    _flatten(circuit, list(range(circuit.num_qubits)), ops)
    return PermutationProgram(circuit.num_qubits, tuple(ops))


def _as_program(circuit: Any) -> PermutationProgram:
    return circuit if isinstance(circuit, PermutationProgram) else compile_permutation(circuit)


def simulate_many(circuit: Any, states: Iterable[int]) -> list[int]:
    """The basis states (little-endian integers) that ``circuit`` maps ``states`` to.

    ``circuit``: a ``QuantumCircuit`` or a :class:`PermutationProgram` (compile once with
    :func:`compile_permutation` to run many batches)."""
    prog = _as_program(circuit)
    xs = [int(s) for s in states]
    n = prog.num_qubits
    for s in xs:
        if s < 0 or s >> n:
            raise ValueError(f"states: expected integers in [0, 2^{n}), got {s}")
    if not xs:
        return []
    nbytes = (n + 7) // 8
    raw = np.frombuffer(b"".join(s.to_bytes(nbytes, "little") for s in xs), dtype=np.uint8).reshape(len(xs), nbytes)
    bits = np.unpackbits(raw, axis=1, bitorder="little")[:, :n].astype(bool)
    prog.run(bits)
    packed = np.packbits(bits, axis=1, bitorder="little")
    return [int.from_bytes(row.tobytes(), "little") for row in packed]


def simulate(circuit: Any, state: int) -> int:
    """The basis state (a little-endian integer) that ``circuit`` maps ``state`` to."""
    return simulate_many(circuit, [state])[0]
