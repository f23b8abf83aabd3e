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

__all__ = ["PermutationProgram", "chain_order", "compile_permutation", "simulate", "simulate_many"]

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

    def to_circuit(self) -> Any:
        """The program as a flat ``QuantumCircuit`` of ``x``, ``cx``, ``ccx`` and ``mcx`` (open
        controls as X gates around), no composite gates: what a simulator runs without transpiling."""
        from qiskit import QuantumCircuit
        from qiskit.circuit.library import MCXGate

        qc = QuantumCircuit(self.num_qubits)
        for ctrls, vals, t in self.ops:
            opened = [c for c, v in zip(ctrls, vals, strict=True) if not v]
            for c in opened:
                qc.x(c)
            if not ctrls:
                qc.x(t)
            elif len(ctrls) == 1:
                qc.cx(ctrls[0], t)
            elif len(ctrls) == 2:
                qc.ccx(ctrls[0], ctrls[1], t)
            else:
                qc.append(MCXGate(len(ctrls)), [*ctrls, t])
            for c in opened:
                qc.x(c)
        return qc

    def inverse(self) -> PermutationProgram:
        """The inverse permutation (the gates in reverse order: each is its own inverse)."""
        return PermutationProgram(self.num_qubits, tuple(reversed(self.ops)))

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


_Op = tuple[tuple[int, ...], tuple[int, ...], int]


def _cache_key(op: Any) -> tuple[Any, ...] | None:
    """Gates of :mod:`.gates` (and their inverses) are fixed by name and parameters: flatten each once."""
    from .gates import GATE_NAMES

    name = op.name[:-3] if op.name.endswith("_dg") else op.name
    if name not in GATE_NAMES:
        return None
    return (op.name, op.num_qubits, tuple(int(p) for p in op.params))


def _flatten(circuit: Any, wires: Sequence[int], out: list[_Op], top: str | None = None,
             cache: dict[tuple[Any, ...], list[_Op]] | None = None) -> None:
    if cache is None:
        cache = {}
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
        key = _cache_key(op)
        if key is not None and key in cache:
            out.extend((tuple(qs[c] for c in cs), vs, qs[t]) for cs, vs, t in cache[key])
            continue
        definition = op.definition
        if definition is None or name in _NOT_PERMUTATIONS:
            raise ValueError(f"circuit: gate {outer!r} is not a permutation of basis states (X, CX, CCX, MCX, SWAP)")
        if key is None:
            _flatten(definition, qs, out, outer, cache)
        else:
            local: list[tuple[tuple[int, ...], tuple[int, ...], int]] = []
            _flatten(definition, list(range(op.num_qubits)), local, outer, cache)
            cache[key] = local
            out.extend((tuple(qs[c] for c in cs), vs, qs[t]) for cs, vs, t in local)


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


def _span_cost(tuples: npt.NDArray[np.int64], weights: npt.NDArray[np.float64], pos: npt.NDArray[np.int64]) -> float:
    p = pos[tuples]
    return float(weights @ (p.max(axis=1) - p.min(axis=1)))


def chain_order(circuit: Any, *, fixed_prefix: int = 0, sweeps: int = 3, window: int | None = None) -> list[int]:
    """A qubit order for a matrix-product-state simulator: ``order[i]`` is the circuit qubit to
    place at chain position ``i``, chosen to make the summed span of the gates small (a
    non-adjacent gate costs the simulator swaps along the chain, each an SVD at the bond
    dimension there).

    Spectral ordering (the Fiedler vector of the weighted qubit-interaction graph), then
    ``sweeps`` passes that move each qubit to the position within ``window`` places of its own
    (``None``: anywhere) that lowers the summed span most (on paper-A L4 nodes 2 with 4 points,
    6 fraction bits, 119 qubits: mean span 30.1 in register order, 14.9 with ``window=None``
    in 17 s here, 15.7 with ``window=32`` in 9 s).
    ``fixed_prefix``: that many leading qubits keep their positions (e.g. an index register
    a caller wants first). Deterministic. ``circuit``: a ``QuantumCircuit`` or a
    :class:`PermutationProgram`.
    """
    prog = _as_program(circuit)
    n = prog.num_qubits
    if n <= 2:
        return list(range(n))
    rows: dict[tuple[int, ...], int] = {}
    for c, _, t in prog.ops:
        qs = tuple(sorted((*c, t)))
        if len(qs) > 1:
            rows[qs] = rows.get(qs, 0) + 1
    if not rows:
        return list(range(n))
    width = max(len(k) for k in rows)
    tuples = np.array([list(k) + [k[0]] * (width - len(k)) for k in rows], dtype=np.int64)
    weights = np.array(list(rows.values()), dtype=float)
    A = np.zeros((n, n))
    for k, w in rows.items():
        for i in range(len(k)):
            for j in range(i + 1, len(k)):
                A[k[i], k[j]] += w
                A[k[j], k[i]] += w
    free = list(range(fixed_prefix, n))
    sub = A[np.ix_(free, free)]
    lap = np.diag(sub.sum(axis=1)) - sub
    _, vecs = np.linalg.eigh(lap + 1e-9 * np.eye(len(free)))
    fiedler = vecs[:, 1] if len(free) > 1 else np.zeros(len(free))
    # pull toward the fixed prefix: the end of the Fiedler ordering that talks to it more goes first
    order_free = [free[i] for i in np.lexsort((np.arange(len(free)), fiedler))]
    if fixed_prefix:
        pull = A[:fixed_prefix].sum(axis=0)
        half = len(order_free) // 2
        if pull[order_free[half:]].sum() > pull[order_free[:half]].sum():
            order_free.reverse()
    order = list(range(fixed_prefix)) + order_free
    pos = np.empty(n, dtype=np.int64)
    pos[order] = np.arange(n)
    best = _span_cost(tuples, weights, pos)
    for _ in range(sweeps):
        improved = False
        for q in order_free:
            cur = order.index(q)
            rest = order[:cur] + order[cur + 1 :]
            best_here, best_at = best, cur
            lo_at, hi_at = (fixed_prefix, n) if window is None else (max(fixed_prefix, cur - window), min(n, cur + window + 1))
            for at in range(lo_at, hi_at):
                trial = rest[:at] + [q] + rest[at:]
                pos[trial] = np.arange(n)
                cost = _span_cost(tuples, weights, pos)
                if cost < best_here - 1e-9:
                    best_here, best_at = cost, at
            order = rest[:best_at] + [q] + rest[best_at:]
            pos[order] = np.arange(n)
            if best_here < best - 1e-9:
                best, improved = best_here, True
        if not improved:
            break
    return order
