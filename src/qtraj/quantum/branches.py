r"""An exact simulator of wide circuits whose state stays a superposition of few basis states.

Between its gates, Dürr–Høyer's search circuit with the arithmetic oracle holds a
superposition of at most ``N`` basis states of all its qubits (one *branch* per index state:
every gate of ``U``, the comparison and ``U^dagger`` is a permutation of basis states, the
kickback a phase, and the diffusion and the state preparation act on the index register
only). This simulator keeps exactly that: a list of basis states (each qubit's values over
the branches *bit-sliced* into one Python integer, so that a Toffoli over all branches is
one ``a & b`` and one ``^=``) and their complex amplitudes. It runs the same gate-level
circuit Aer runs, gate by gate, with no cap and no truncation beyond rounding:

* ``x``, ``cx``, ``ccx`` (and multi-controlled X): the bit-sliced columns, ``O(branches / 64)``
  word operations per gate;
* a diagonal gate (``z``, ``cz``, ``rz``, ``p``, ...): each amplitude times its phase;
* any other gate on ``k <= 3`` qubits (``h``, ``ry``, ``sx``, ``u`` of the diffusion and the
  state preparation): each branch split into ``2^k`` by the gate's matrix, equal basis states
  merged, amplitudes below ``1e-14`` of the norm dropped (the cancellations of ``H H``).

Its cost is ``gates x branches / 64`` word operations: seconds for a million-gate iterate on
16 branches, where a matrix product state pays an SVD per swap for every distant qubit
(:mod:`.arithmetic_aer`). It is a simulator of the circuit, not a shortcut around it: no
cost is tabulated, every iterate is run gate by gate, and after every iterate it checks that
each ancilla is back to ``|0>`` on every branch.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .arithmetic_aer import ArithmeticRounds

__all__ = ["BranchState", "BranchProgram", "compile_branches", "ZERO_TOLERANCE"]

#: amplitudes below this (relative to 1) are rounding: dropped after a branching gate
ZERO_TOLERANCE = 1e-14

_PERM = ("x", "cx", "ccx", "mcx")
_SKIP = frozenset({"barrier", "id", "delay"})


@dataclass
class BranchState:
    """``sum_j amp[j] |b_j>`` over ``num_qubits`` qubits: ``cols[q]`` holds bit ``j`` = qubit ``q`` of branch ``j``."""

    num_qubits: int
    cols: list[int]
    amp: npt.NDArray[np.complex128]

    @classmethod
    def zero(cls, num_qubits: int) -> BranchState:
        return cls(num_qubits, [0] * num_qubits, np.ones(1, dtype=complex))

    @property
    def branches(self) -> int:
        return int(self.amp.size)

    def rows(self) -> npt.NDArray[np.bool_]:
        """The branches as a boolean matrix ``(branches, num_qubits)``."""
        B = self.branches
        nb = (B + 7) // 8
        out = np.zeros((B, self.num_qubits), dtype=bool)
        for q, c in enumerate(self.cols):
            if c:
                out[:, q] = np.unpackbits(np.frombuffer(c.to_bytes(nb, "little"), dtype=np.uint8),
                                          bitorder="little")[:B].astype(bool)
        return out

    @classmethod
    def from_rows(cls, rows: npt.NDArray[np.bool_], amp: npt.NDArray[np.complex128]) -> BranchState:
        B, n = rows.shape
        cols = []
        for q in range(n):
            packed = np.packbits(rows[:, q], bitorder="little")
            cols.append(int.from_bytes(packed.tobytes(), "little"))
        return cls(n, cols, np.asarray(amp, dtype=complex))

    def probabilities(self, qubits: Sequence[int]) -> npt.NDArray[np.float64]:
        """The distribution of the little-endian integer on ``qubits`` (``2^len(qubits)`` entries)."""
        rows = self.rows()
        code = np.zeros(self.branches, dtype=np.int64)
        for i, q in enumerate(qubits):
            code |= rows[:, q].astype(np.int64) << i
        p = np.zeros(1 << len(qubits))
        np.add.at(p, code, np.abs(self.amp) ** 2)
        return p

    def nonzero_qubits(self, qubits: Sequence[int]) -> list[int]:
        """The qubits among ``qubits`` that are not ``|0>`` on every branch."""
        return [q for q in qubits if self.cols[q]]


@dataclass(frozen=True)
class _Perm:
    ops: tuple[tuple[tuple[int, ...], tuple[int, ...], int], ...]


@dataclass(frozen=True)
class _Diag:
    qubits: tuple[int, ...]
    phases: npt.NDArray[np.complex128]  # 2^k entries over the local little-endian index


@dataclass(frozen=True)
class _Dense:
    qubits: tuple[int, ...]
    matrix: npt.NDArray[np.complex128]  # 2^k x 2^k, local little-endian


@dataclass(frozen=True)
class BranchProgram:
    """A circuit compiled for :class:`BranchState`: runs of permutation gates, phases and small dense gates."""

    num_qubits: int
    steps: tuple[_Perm | _Diag | _Dense, ...]
    gates: int

    def run(self, state: BranchState) -> BranchState:
        if state.num_qubits != self.num_qubits:
            raise ValueError(f"state: has {state.num_qubits} qubits, the program {self.num_qubits}")
        for step in self.steps:
            if isinstance(step, _Perm):
                _run_perm(step, state)
            elif isinstance(step, _Diag):
                _run_diag(step, state)
            else:
                state = _run_dense(step, state)
        return state


def _run_perm(step: _Perm, state: BranchState) -> None:
    cols = state.cols
    full = (1 << state.branches) - 1
    for ctrls, vals, t in step.ops:
        if not ctrls:
            cols[t] ^= full
            continue
        m = full
        for c, v in zip(ctrls, vals, strict=True):
            m &= cols[c] if v else ~cols[c]
        cols[t] ^= m & full


def _local_index(state: BranchState, qubits: Sequence[int]) -> npt.NDArray[np.int64]:
    B = state.branches
    nb = (B + 7) // 8
    idx = np.zeros(B, dtype=np.int64)
    for i, q in enumerate(qubits):
        c = state.cols[q]
        if c:
            bits = np.unpackbits(np.frombuffer(c.to_bytes(nb, "little"), dtype=np.uint8), bitorder="little")[:B]
            idx |= bits.astype(np.int64) << i
    return idx


def _run_diag(step: _Diag, state: BranchState) -> None:
    state.amp = state.amp * step.phases[_local_index(state, step.qubits)]


def _run_dense(step: _Dense, state: BranchState) -> BranchState:
    rows = state.rows()
    k = len(step.qubits)
    local = np.zeros(rows.shape[0], dtype=np.int64)
    for i, q in enumerate(step.qubits):
        local |= rows[:, q].astype(np.int64) << i
    new_rows = np.repeat(rows, 1 << k, axis=0)
    outs = np.tile(np.arange(1 << k), rows.shape[0])
    for i, q in enumerate(step.qubits):
        new_rows[:, q] = (outs >> i) & 1
    new_amp = np.repeat(state.amp, 1 << k) * step.matrix[outs, np.repeat(local, 1 << k)]
    keep = np.abs(new_amp) > ZERO_TOLERANCE
    new_rows, new_amp = new_rows[keep], new_amp[keep]
    packed = np.packbits(new_rows, axis=1, bitorder="little")
    key = np.ascontiguousarray(packed).view(np.dtype((np.void, packed.shape[1]))).ravel()
    uniq, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    merged = np.zeros(uniq.size, dtype=complex)
    np.add.at(merged, inverse.ravel(), new_amp)
    keep = np.abs(merged) > ZERO_TOLERANCE
    return BranchState.from_rows(new_rows[first][keep], merged[keep])


def compile_branches(circuit: Any) -> BranchProgram:
    """``circuit`` (a flat ``QuantumCircuit``: x/cx/ccx/mcx, diagonal gates, and other gates on
    at most three qubits, no measurement) as a :class:`BranchProgram`."""
    from qiskit.quantum_info import Operator

    steps: list[_Perm | _Diag | _Dense] = []
    perm: list[tuple[tuple[int, ...], tuple[int, ...], int]] = []
    matrices: dict[tuple[str, tuple[float, ...]], npt.NDArray[np.complex128]] = {}
    gates = 0

    def flush() -> None:
        if perm:
            steps.append(_Perm(tuple(perm)))
            perm.clear()

    for inst in circuit.data:
        op = inst.operation
        name = op.name
        if name in _SKIP:
            continue
        if inst.clbits or name in ("measure", "reset") or not hasattr(op, "to_matrix") and op.definition is None:
            raise ValueError(f"circuit: {name!r} cannot be simulated on branches (measurements and resets are not)")
        qs = tuple(circuit.find_bit(q).index for q in inst.qubits)
        gates += 1
        base = getattr(op, "base_gate", None)
        if name in _PERM or (base is not None and base.name == "x"):
            k = len(qs) - 1
            state = int(getattr(op, "ctrl_state", (1 << k) - 1)) if k else 0
            perm.append((qs[:k], tuple((state >> j) & 1 for j in range(k)), qs[k]))
            continue
        if len(qs) > 3:
            raise ValueError(f"circuit: gate {name!r} on {len(qs)} qubits; flatten it to gates on at most 3 qubits")
        key = (name, tuple(float(p) for p in op.params))
        mat = matrices.get(key)
        if mat is None:
            mat = np.asarray(Operator(op).data, dtype=complex)
            matrices[key] = mat
        flush()
        if np.allclose(mat, np.diag(np.diag(mat)), atol=1e-15, rtol=0):
            steps.append(_Diag(qs, np.diag(mat).copy()))
        else:
            steps.append(_Dense(qs, mat))
    flush()
    return BranchProgram(circuit.num_qubits, tuple(steps), gates)


class ArithmeticBranchBackend(ArithmeticRounds):
    """Rounds of Dürr–Høyer with the arithmetic oracle on the branch simulator (module docstring).

    The same rounds as :class:`~qtraj.quantum.arithmetic_aer.ArithmeticAerBackend`: per
    threshold ``t`` the states ``A G^r |0>``, ``r = 0, 1, ...`` one iterate after the other,
    each simulated at most once, gate by gate, from the same flat iterate circuit that Aer
    runs; one shot drawn from the index register's distribution. After every iterate every
    qubit outside the index register must be ``|0>`` again on every branch except the
    threshold register, which holds ``t``: a violation raises ``RuntimeError``.
    """

    name = "branches"

    def __init__(self, rc: Any, layout: Any, *, cache_states: int = 4):
        import time

        from qiskit import QuantumCircuit, transpile

        from .arithmetic import ArithmeticIterateGate, product_layout_of
        from .grover import state_preparation

        super().__init__()
        t0 = time.perf_counter()
        self.rc = rc
        self.layout = product_layout_of(rc, layout)
        self.gate = ArithmeticIterateGate(rc, self.layout)
        self.lay = self.gate.oracle.arith_layout
        nq = self.lay.num_qubits
        self.num_qubits = nq
        self._iterate = iterate_program(self.gate)
        self.iterate_gates = self._iterate.gates
        n = self.lay.num_index_qubits
        prep = QuantumCircuit(nq)
        prep.compose(transpile(state_preparation(self.layout), basis_gates=["x", "cx", "h", "ry", "rz", "u", "p", "sx"],
                               optimization_level=1, seed_transpiler=0), list(range(n)), inplace=True)
        self._prep = compile_branches(prep)
        self._index = list(range(n))
        self._others = [q for q in range(nq) if q >= n and q not in set(self.lay.threshold)]
        self._cache: dict[int, tuple[list[npt.NDArray[np.float64]], BranchState]] = {}
        self._cache_states = int(cache_states)
        self.build_time_s = time.perf_counter() - t0
        self.iterates_simulated = 0
        self.simulate_time_s = 0.0
        self.max_branches = 0

    def _start(self, t: int) -> BranchState:
        st = self._prep.run(BranchState.zero(self.num_qubits))
        full = (1 << st.branches) - 1
        for i, q in enumerate(self.lay.threshold):
            if (t >> i) & 1:
                st.cols[q] ^= full
        return st

    def probabilities(self, t: int, rotations: int) -> npt.NDArray[np.float64]:
        import time

        entry = self._cache.get(t)
        if entry is None:
            if len(self._cache) >= self._cache_states:
                self._cache.pop(next(iter(self._cache)))
            st = self._start(t)
            entry = ([st.probabilities(self._index)], st)
            self._cache[t] = entry
        probs, st = entry
        t0 = time.perf_counter()
        while len(probs) <= rotations:
            st = self._iterate.run(st)
            self.max_branches = max(self.max_branches, st.branches)
            dirty = st.nonzero_qubits(self._others)
            if dirty:
                raise RuntimeError(f"arithmetic oracle: ancilla qubits {dirty[:8]} are not |0> after an iterate")
            probs.append(st.probabilities(self._index))
            self.iterates_simulated += 1
        self._cache[t] = (probs, st)
        self.simulate_time_s += time.perf_counter() - t0
        p = probs[rotations]
        return np.asarray(p / p.sum(), dtype=float)

    def info(self) -> dict[str, Any]:
        return {"backend": self.name, "simulator": "qtraj branch simulator (exact, gate by gate)",
                "qubits": self.num_qubits, "index_qubits": self.lay.num_index_qubits,
                "cost_word_bits": self.lay.word_bits, "iterate_gates": self.iterate_gates,
                "iterates_simulated": self.iterates_simulated, "max_branches": self.max_branches,
                "build_time_s": self.build_time_s, "simulate_time_s": self.simulate_time_s,
                "seconds_per_iterate": self.simulate_time_s / self.iterates_simulated if self.iterates_simulated else None,
                "ancillas_checked_clean": self.iterates_simulated}


def iterate_program(gate: Any) -> BranchProgram:
    """The arithmetic Grover iterate (an :class:`~qtraj.quantum.arithmetic.ArithmeticIterateGate`)
    as a :class:`BranchProgram`: the gates of :func:`~qtraj.quantum.arithmetic.flat_oracle` with the
    diffusion, in the same order (``U`` and ``U^dagger`` from the family's circuit flattened to X,
    CX, CCX once; the flags, comparison, kickback and diffusion transpiled), without first
    assembling them into a million-instruction ``QuantumCircuit``."""
    from qiskit import QuantumCircuit, transpile

    from ..reversible.permutation import compile_permutation
    from .arithmetic import oracle_parts
    from .arithmetic_aer import _AER_BASIS
    from .grover import DiffusionGate

    oracle = gate.oracle
    lay = oracle.arith_layout
    nq = lay.num_qubits
    prog = compile_permutation(oracle.compute_circuit)
    before, middle, after = oracle_parts(lay)
    diff = QuantumCircuit(nq)
    diff.append(DiffusionGate(gate.layout), diff.qubits[:lay.num_index_qubits])
    small = [compile_branches(transpile(c, basis_gates=list(_AER_BASIS), optimization_level=1, seed_transpiler=0))
             for c in (before, middle, after, diff)]
    u = _Perm(tuple(prog.ops))
    u_dg = _Perm(tuple(reversed(prog.ops)))  # every multi-controlled X is its own inverse
    steps = (*small[0].steps, u, *small[1].steps, u_dg, *small[2].steps, *small[3].steps)
    gates = sum(p.gates for p in small) + 2 * len(prog.ops)
    return BranchProgram(nq, tuple(steps), gates)
