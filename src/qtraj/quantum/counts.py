r"""Logical gate counts of the threshold oracles, the diffusion and the state preparation, without building them.

The oracle families the resource estimate (:mod:`qtraj.estimation`) prices, counted here:

``table`` and ``separable``
    qtraj's threshold oracle (:mod:`qtraj.quantum.oracles`) on the table of every cost, or on
    the per-term parities of a separable cost: :func:`oracle_counts` gives a
    :class:`CircuitModel` (exact formulas of the construction, below);
``arithmetic``
    a cost model of the oracle a fault-tolerant machine would run, the cost evaluated
    reversibly from the node registers in ``b``-bit fixed point, no classical table:
    :func:`arithmetic_counts` turns the family's declared model
    (:meth:`~qtraj.problems.base.Problem.arithmetic_model`, capability ``"arithmetic"``) into
    an :class:`ArithmeticOracle`. This module never names a family.

**Counts of the table and separable oracles are exact formulas of the construction**,
never estimates: the circuit of :func:`~qtraj.quantum.oracles.threshold_oracle` is
``H`` on the ``m`` value qubits, per value qubit ``b`` a constant ``RZ`` and a chain of
``CNOT``/``RZ`` along the parity terms, the inverse QFT, ``Z`` on the sign qubit, and the
mirror image. Translated to the basis ``cx, rz, sx, x`` without optimization (Qiskit's
``transpile(optimization_level=0)``), per encoding:

* ``H`` layer: ``2m`` ``rz`` (``pi/2``, Clifford) and ``m`` ``sx``;
* per value qubit ``b`` the chain over the *active* parity terms ``S_1 .. S_K`` (those whose
  angle ``theta_b w_S`` is not a multiple of ``2 pi``; the construction drops the others):
  ``1 + K`` ``rz`` and ``sum_j |S_{j-1} xor S_j| + |S_K|`` CNOTs (``S_0 = {}``). For the
  table oracle with every parity active this is ``2^n`` CNOTs and ``2^n`` ``rz``: **``m 2^n``
  CNOTs per encoding**; for the separable oracle the masks are the union of the terms' own
  subsets;
* inverse QFT: ``m(m-1) + 3 floor(m/2)`` CNOTs, ``3m(m-1)/2 + 2m`` ``rz`` (``3(m-1)`` of them
  ``+-pi/4``: T gates; ``3(m-1)(m-2)/2`` arbitrary; ``2m`` Clifford) and ``m`` ``sx``;

and the oracle is two encodings and one ``rz(pi)``. The active terms come from
:func:`~qtraj.quantum.oracles.parity_terms` of the quantized cost where it can be tabulated
(``exact``: the table oracle up to :data:`MAX_TABLE_QUBITS` index qubits, every separable
oracle); beyond, every parity is counted active (``generic``: an upper bound that is exact
unless a Walsh coefficient vanishes, and ``m = max_value_bits``, the saturated width the
table oracle always reaches on these grids). The **depth** is the longest path of the same
gate sequence, computed without building it: the chains are composed in the (max, +)
algebra (each block a matrix of longest paths between its wires), the QFT blocks and the
diffusion from their own transpiled DAGs (they depend on ``m`` and the layout only and are
small for every preset). The **diffusion** and the state preparation are counted from their
transpiled circuits (:class:`~qtraj.quantum.grover.DiffusionGate`), buildable for every
preset. ``tests/test_estimate.py`` checks every count and the depth against the transpiled
circuits of small instances of each family.

**T count**: ``rz`` by a multiple of ``pi/2`` is Clifford, by an odd multiple of ``pi/4`` one
T gate, any other angle :func:`~qtraj.quantum.ft_model.t_per_rotation` T gates at the stated
precision ``eps`` (Qiskit's ``gridsynth_rz``); a Toffoli is 4 T
(:data:`~qtraj.quantum.ft_model.T_PER_TOFFOLI`). ``eps`` defaults to the synthesis share of
the error budget divided by the arbitrary rotations of the whole run.

A run's counts (:func:`run_counts`) are ``C`` Grover iterates and ``R`` state preparations,
with the depth ``R`` preparations plus ``C`` times the iterate's asymptotic depth increment
(the (max, +) iterate matrix applied until the increment is constant).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from ..problems.base import Problem
from .constants import DEFAULT_MAX_VALUE_BITS
from .encoding import QuantizedCost, problem_cost
from .ft_model import T_PER_TOFFOLI, rotation_class
from .layout import ProductLayout, bits_for
from .oracles import parity_terms, walsh_coefficients

__all__ = [
    "MAX_TABLE_QUBITS", "GateCounts", "CircuitModel", "ArithmeticOracle", "oracle_counts", "arithmetic_model",
    "arithmetic_precision", "arithmetic_counts", "prep_counts", "layout_prep_counts", "run_counts", "counts_dict",
    "arithmetic_oracle_circuit", "with_diffusion", "circuit_gate_counts", "T_PER_CCX", "ARITHMETIC_COUNT_BASIS",
]

#: the largest index register whose table oracle is tabulated for exact counts (2^24 codes)
MAX_TABLE_QUBITS = 24

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
_NEG = -np.inf


# ====================================================================== counts
@dataclass(frozen=True)
class GateCounts:
    """Logical gate counts of a circuit in the basis ``cx, rz, sx, x`` plus Toffolis.

    ``rz_arbitrary`` need rotation synthesis; ``rz_t`` are odd multiples of ``pi/4`` (one T
    each); ``rz_clifford`` multiples of ``pi/2``. ``depth`` counts every gate as one layer
    (Qiskit's ``depth()``); ``rotation_depth``, ``t_depth`` and ``toffoli_depth`` are the most
    arbitrary rotations, T-type ``rz`` and Toffolis on one path.
    """

    cx: int = 0
    rz_arbitrary: int = 0
    rz_t: int = 0
    rz_clifford: int = 0
    sx: int = 0
    x: int = 0
    toffolis: int = 0
    depth: int = 0
    rotation_depth: int = 0
    t_depth: int = 0
    toffoli_depth: int = 0

    @property
    def rz(self) -> int:
        return self.rz_arbitrary + self.rz_t + self.rz_clifford

    def ops(self) -> dict[str, int]:
        """The transpiled circuit's ``count_ops()`` these counts stand for (zero entries left out)."""
        d = {"cx": self.cx, "rz": self.rz, "sx": self.sx, "x": self.x}
        return {k: v for k, v in d.items() if v}

    def t_count(self, t_rot: float) -> float:
        """T gates: ``rz_t`` + ``rz_arbitrary x t_rot`` + 4 per Toffoli."""
        return self.rz_t + self.rz_arbitrary * t_rot + T_PER_TOFFOLI * self.toffolis

    def nonclifford_depth(self, t_rot: float) -> float:
        """Non-Clifford critical path (bounded above by the per-kind paths added): ``rotation_depth x t_rot + t_depth + toffoli_depth``."""
        return self.rotation_depth * t_rot + self.t_depth + self.toffoli_depth

    def __add__(self, other: GateCounts) -> GateCounts:
        """Counts of two circuits side by side (depths add: one after the other)."""
        return GateCounts(**{k: getattr(self, k) + getattr(other, k) for k in _FIELDS})

    def scaled(self, k: float) -> dict[str, float]:
        """Every count times ``k`` (a mean number of repetitions), as floats."""
        return {f: getattr(self, f) * k for f in _FIELDS}

    def to_dict(self) -> dict[str, int]:
        return asdict(self)


_FIELDS = tuple(f for f in GateCounts.__dataclass_fields__)
#: longest-path weights of the passes: all gates (depth), arbitrary rz, T-type rz
_PASSES = ("depth", "rotation", "t")


def _weight(name: str, cls: str, pass_: str) -> int:
    if pass_ == "depth":
        return 1
    if name != "rz":
        return 0
    return 1 if (pass_ == "rotation" and cls == "arbitrary") or (pass_ == "t" and cls == "t") else 0


# ====================================================================== (max, +) blocks
@dataclass(frozen=True)
class _Block:
    """A block of a circuit: its wires and, per weight pass, the longest-path matrix between them.

    ``D[p][i, j]``: the largest total weight on a path from wire ``wires[i]`` entering the block
    to wire ``wires[j]`` leaving it (``-inf``: none; an untouched wire is ``0`` to itself).
    """

    wires: tuple[int, ...]
    D: dict[str, FloatArray]
    counts: GateCounts

    def transpose(self) -> _Block:
        """The mirror-image block (gates in reverse order: longest paths run backwards)."""
        return _Block(self.wires, {p: m.T.copy() for p, m in self.D.items()}, self.counts)


def _apply(clock: dict[str, FloatArray], block: _Block) -> None:
    w = np.asarray(block.wires)
    for p, D in block.D.items():
        c = clock[p]
        c[w] = np.max(c[w][:, None] + D, axis=0)


def _circuit_block(circ: Any, wires: Sequence[int]) -> _Block:
    """A transpiled circuit (basis ``cx, rz, sx, x``) as a block on ``wires`` (its qubits in order).

    The longest paths are propagated layer by layer (ASAP layers: gates of one layer act on
    disjoint qubits), all three weight passes at once.
    """
    k = circ.num_qubits
    index = {q: i for i, q in enumerate(circ.qubits)}
    n = {"cx": 0, "sx": 0, "x": 0, "arbitrary": 0, "t": 0, "clifford": 0}
    level = [0] * k
    layers: list[list[tuple[tuple[int, ...], tuple[int, int, int]]]] = []
    for inst in circ.data:
        op = inst.operation
        name = op.name
        if name in ("barrier", "delay"):
            continue
        qs = tuple(index[q] for q in inst.qubits)
        cls = ""
        if name == "rz":
            cls = rotation_class(float(op.params[0]))
            n[cls] += 1
        elif name in n:
            n[name] += 1
        else:  # pragma: no cover - the basis is fixed
            raise ValueError(f"unexpected gate {name!r} in a circuit transpiled to cx, rz, sx, x")
        lv = max(level[q] for q in qs)
        for q in qs:
            level[q] = lv + 1
        if lv == len(layers):
            layers.append([])
        layers[lv].append((qs, (_weight(name, cls, "depth"), _weight(name, cls, "rotation"), _weight(name, cls, "t"))))
    M = np.where(np.eye(k, dtype=bool), 0.0, _NEG)[None, :, :].repeat(len(_PASSES), axis=0)  # (pass, from, to)
    for layer in layers:
        one = [(qs[0], w) for qs, w in layer if len(qs) == 1]
        two = [(qs, w) for qs, w in layer if len(qs) == 2]
        if one:
            q1 = np.array([q for q, _ in one])
            w1 = np.array([w for _, w in one], dtype=float).T  # (pass, gates)
            M[:, :, q1] += w1[:, None, :]
        if two:
            a = np.array([qs[0] for qs, _ in two])
            b = np.array([qs[1] for qs, _ in two])
            w2 = np.array([w for _, w in two], dtype=float).T
            best = np.maximum(M[:, :, a], M[:, :, b]) + w2[:, None, :]
            M[:, :, a] = best
            M[:, :, b] = best
        if any(len(qs) > 2 for qs, _ in layer):  # pragma: no cover - the basis is fixed
            raise ValueError("a gate on more than two qubits in a circuit transpiled to cx, rz, sx, x")
    D = {p: M[i] for i, p in enumerate(_PASSES)}
    gc = GateCounts(cx=n["cx"], rz_arbitrary=n["arbitrary"], rz_t=n["t"], rz_clifford=n["clifford"], sx=n["sx"],
                    x=n["x"], depth=int(D["depth"].max()), rotation_depth=int(D["rotation"].max()),
                    t_depth=int(D["t"].max()))
    return _Block(tuple(wires), D, gc)


def _transpile0(circ: Any) -> Any:
    from qiskit import transpile

    from .grover import BASIS_GATES

    return transpile(circ, basis_gates=list(BASIS_GATES), optimization_level=0)


def _qft_blocks(m: int, val_wires: Sequence[int]) -> tuple[_Block, _Block]:
    """The inverse QFT (in the encoding) and its inverse (in the uncompute), transpiled."""
    from qiskit import QuantumCircuit
    from qiskit.circuit.library import QFTGate

    inv = QFTGate(m).inverse()
    out = []
    for g in (inv, inv.inverse()):
        qc = QuantumCircuit(m)
        qc.append(g, range(m))
        out.append(_circuit_block(_transpile0(qc), val_wires))
    return out[0], out[1]


# ====================================================================== the parity chains
_CLS = {"clifford": 0, "t": 1, "arbitrary": 2}


@dataclass(frozen=True)
class _Touch:
    """Where a chain's CNOTs use one index qubit: gate positions and the gates before them.

    ``gate_*``: the position in the ladder (0-based, head excluded) of the first / last CNOT
    with this control; ``cx_*`` and ``rz_*`` (per class: clifford, t, arbitrary): the ladder's
    CNOTs and ``rz`` before the first (``_first``) and up to and including the last (``_last``).
    """

    gate_first: int
    gate_last: int
    cx_first: int
    cx_last: int
    rz_first: tuple[int, int, int]
    rz_last: tuple[int, int, int]


@dataclass(frozen=True)
class _Chain:
    """One value qubit's chain in the encoding: ``H``, the constant ``rz``, the parity ladder.

    The ladder is ``X_0, rz_0, X_1, rz_1, ..., rz_{K-1}, X_K``: ``X_j`` a run of CNOTs (controls
    in ascending order) folding the next active parity into the value qubit, ``X_K`` the way
    back to the bare value qubit. ``touches[i]`` is ``None`` for an index qubit no CNOT uses.
    """

    n: int
    K: int
    cx: int
    rz_classes: tuple[int, int, int]  # the ladder's rz per class (clifford, t, arbitrary)
    const_class: int  # the constant rz's class (arbitrary unless the threshold is given)
    touches: tuple[_Touch | None, ...]

    def counts(self) -> GateCounts:
        """``H`` (2 Clifford ``rz``, 1 ``sx``), the constant ``rz``, the ladder."""
        cl, t, arb = self.rz_classes
        extra = [0, 0, 0]
        extra[self.const_class] = 1
        return GateCounts(cx=self.cx, rz_clifford=2 + cl + extra[0], rz_t=t + extra[1], rz_arbitrary=arb + extra[2],
                          sx=1)

    def block(self, val_wire: int) -> _Block:
        """The chain as a (max, +) block on the index wires and its value qubit (wire ``n``)."""
        n = self.n
        D: dict[str, FloatArray] = {}
        cwt = {"depth": (1, 1, 1), "rotation": (0, 0, 1), "t": (0, 1, 0)}
        for p in _PASSES:
            w_cx = 1 if p == "depth" else 0
            w_rz = cwt[p]
            head = 3 * (p == "depth") + (1 if p == "depth" else w_rz[self.const_class])
            total = head + self.cx * w_cx + sum(c * w for c, w in zip(self.rz_classes, w_rz, strict=True))
            m = np.full((n + 1, n + 1), _NEG)
            m[n, n] = total
            before = np.full(n, np.nan)
            through = np.full(n, np.nan)
            gf = np.full(n, np.iinfo(np.int64).max)
            gl = np.full(n, -1)
            for i, tch in enumerate(self.touches):
                if tch is None:
                    m[i, i] = 0.0
                    continue
                before[i] = head + tch.cx_first * w_cx + sum(c * w for c, w in zip(tch.rz_first, w_rz, strict=True))
                through[i] = head + tch.cx_last * w_cx + sum(c * w for c, w in zip(tch.rz_last, w_rz, strict=True))
                gf[i], gl[i] = tch.gate_first, tch.gate_last
                m[i, n] = total - before[i]
                m[n, i] = through[i]
            for i in range(n):
                if self.touches[i] is None:
                    continue
                ok = np.flatnonzero(gf <= gl[i])  # j's first CNOT comes no later than i's last
                m[ok, i] = through[i] - before[ok]
            D[p] = m
        return _Block((*range(n), val_wire), D, self.counts())


def _touches_of(X: IntArray, cls: npt.NDArray[np.int8], n: int) -> tuple[_Touch | None, ...]:
    """First and last use of every index qubit in a ladder ``X_0, rz_0, ..., X_K`` (``cls``: the rz classes)."""
    cx_before = np.concatenate([[0], np.cumsum(np.bitwise_count(X), dtype=np.int64)])  # CNOTs before X_j
    special = [np.flatnonzero(cls == c) for c in (0, 1)]  # the few Clifford and T-type rz

    def rz_before(j: int) -> tuple[int, int, int]:
        c0, c1 = (int(np.searchsorted(s, j)) for s in special)
        return c0, c1, j - c0 - c1

    out: list[_Touch | None] = []
    for i in range(n):
        bit = np.int64(1) << np.int64(i)
        jf = _first_set(X, bit)
        if jf < 0:
            out.append(None)
            continue
        jl = _last_set(X, bit)
        below = bit - 1
        rf = int(np.bitwise_count(X[jf] & below))
        rl = int(np.bitwise_count(X[jl] & below))
        out.append(_Touch(
            gate_first=int(cx_before[jf] + jf + rf), gate_last=int(cx_before[jl] + jl + rl),
            cx_first=int(cx_before[jf] + rf), cx_last=int(cx_before[jl] + rl + 1),
            rz_first=rz_before(jf), rz_last=rz_before(jl)))
    return tuple(out)


def _first_set(X: IntArray, bit: np.int64) -> int:
    """The first index whose entry has ``bit`` set (-1: none), searching doubling prefixes."""
    size = 1024
    while True:
        hit = np.flatnonzero(X[:size] & bit)
        if hit.size:
            return int(hit[0])
        if size >= X.size:
            return -1
        size *= 4


def _last_set(X: IntArray, bit: np.int64) -> int:
    size = 1024
    while True:
        lo = max(0, X.size - size)
        hit = np.flatnonzero(X[lo:] & bit)
        if hit.size:
            return int(lo + hit[-1])
        if lo == 0:
            return -1
        size *= 4


def _exact_chain(masks: IntArray, cls: npt.NDArray[np.int8], n: int, const_class: int) -> _Chain:
    """The chain of one value qubit from its active parity masks (in walk order) and their rz classes."""
    X = np.empty(masks.size + 1, dtype=np.int64)
    X[0] = masks[0] if masks.size else 0
    if masks.size:
        np.bitwise_xor(masks[:-1], masks[1:], out=X[1:-1])
        X[-1] = masks[-1]
    counts = np.bincount(cls, minlength=3)
    return _Chain(n=n, K=int(masks.size), cx=int(np.bitwise_count(X).sum()),
                  rz_classes=(int(counts[0]), int(counts[1]), int(counts[2])), const_class=const_class,
                  touches=_touches_of(X, cls, n))


def _classes(angles: FloatArray) -> npt.NDArray[np.int8]:
    """Rotation class per angle (vectorized :func:`~qtraj.quantum.ft_model.rotation_class`)."""
    k = angles * (4 / math.pi)
    out = np.full(angles.shape, 2, dtype=np.int8)
    near = np.flatnonzero(np.abs(k - np.rint(k)) <= 1e-9)
    if near.size:
        r = np.rint(k[near]).astype(np.int64)
        out[near] = np.where(r % 2 == 0, 0, 1).astype(np.int8)
    return out


def _generic_chain(n: int) -> _Chain:
    """Every non-empty parity of ``n`` index qubits in Gray order, every rz arbitrary (closed form).

    ``X_j = {ctz(j + 1)}`` for ``j < K = 2^n - 1`` and ``X_K = {n - 1}``: qubit ``i`` is first used
    at ``j = 2^i - 1`` and last at ``j = 2^n - 2^i - 1`` (``i < n - 1``) or ``j = K`` (``i = n - 1``);
    the ladder has ``2^n`` CNOTs and ``2^n - 1`` rz, gate ``j``'s CNOT at position ``2j``.
    """
    K = 2**n - 1
    touches = []
    for i in range(n):
        jf = 2**i - 1
        jl = K if i == n - 1 else 2**n - 2**i - 1
        touches.append(_Touch(gate_first=2 * jf, gate_last=2 * jl, cx_first=jf, cx_last=jl + 1,
                              rz_first=(0, 0, jf), rz_last=(0, 0, jl)))
    return _Chain(n=n, K=K, cx=2**n, rz_classes=(0, 0, K), const_class=2, touches=tuple(touches))


def _wrap(theta: float, w: FloatArray) -> FloatArray:
    """The construction's angle ``theta w`` wrapped to ``[-pi, pi)`` (exactly as :func:`~qtraj.quantum.oracles.phase_encoding`)."""
    a: FloatArray = (theta * w + np.pi) % (2 * np.pi) - np.pi
    return a


def _const_class(theta: float, w0: float, threshold: float | None) -> int:
    return 2 if threshold is None else int(_classes(np.array([theta * (w0 - threshold)]))[0])


def _separable_chains(cost: QuantizedCost, threshold: float | None) -> list[_Chain]:
    """The ``m`` chains of a separable encoding from :func:`~qtraj.quantum.oracles.parity_terms`."""
    terms = parity_terms(cost)
    masks = np.array([t[0] for t in terms[1:]], dtype=np.int64)
    weights = np.array([t[1] for t in terms[1:]], dtype=float)
    n, m, w0 = cost.layout.num_qubits, cost.value_bits, float(terms[0][1])
    out = []
    for b in range(m):
        theta = 2 * np.pi * 2**b / 2**m
        ang = _wrap(theta, weights)
        keep = np.abs(ang) >= 1e-12  # the construction skips these rz (and their CNOTs)
        out.append(_exact_chain(masks[keep], _classes(ang[keep]), n, _const_class(theta, w0, threshold)))
    return out


def _table_chains(cost: QuantizedCost, threshold: float | None) -> list[_Chain]:
    """The ``m`` chains of a table encoding, in exact integer arithmetic.

    The table's Walsh coefficients are ``w_S = W_S / 2^n`` with integer ``W_S``; the angle
    ``2 pi 2^b w_S / 2^m`` is a multiple of ``2 pi`` (the construction drops it: its float
    test ``|angle| < 1e-12`` agrees, the smallest non-zero angle being ``2 pi / 2^(n+m)``),
    of ``pi/2`` or of ``pi/4`` iff ``W_S`` is divisible by ``2^(n+m-b)``, ``2^(n+m-b-2)``,
    ``2^(n+m-b-3)``.
    """
    assert cost.table is not None
    n, m = cost.layout.num_qubits, cost.value_bits
    if n + m > 40:  # pragma: no cover - tables are tabulated up to MAX_TABLE_QUBITS
        raise ValueError("table chains: too many qubits for exact integer Walsh coefficients")
    w = walsh_coefficients(cost.table.astype(float))
    w0 = float(w[0])
    i = np.arange(1, 2**n, dtype=np.int64)
    g = i ^ (i >> 1)
    W = np.rint(w[g] * 2**n).astype(np.int64)
    del w
    nz = W != 0
    g, W = g[nz], W[nz]
    out = []
    for b in range(m):
        theta = 2 * np.pi * 2**b / 2**m
        s0 = n + m - b
        keep = (W & ((1 << s0) - 1)) != 0
        Wk = W[keep]
        cls = np.full(Wk.shape, 2, dtype=np.int8)
        for s, c in ((s0 - 3, 1), (s0 - 2, 0)):
            if s <= 0:
                cls[:] = c
            else:
                cls[(Wk & ((1 << s) - 1)) == 0] = c
        out.append(_exact_chain(g[keep], cls, n, _const_class(theta, w0, threshold)))
    return out


# ====================================================================== oracle, diffusion, iterate
@dataclass(frozen=True)
class CircuitModel:
    """A Grover iterate (oracle, then diffusion) and the state preparation, as counted blocks.

    ``source``: ``exact`` (the parity terms of the quantized cost) or ``generic`` (every
    parity active); ``index_qubits``, ``value_qubits``: the registers (no other ancillas).
    """

    family: str
    source: str
    index_qubits: int
    value_qubits: int
    oracle_blocks: tuple[_Block, ...]
    diffusion: _Block
    prep: _Block

    @property
    def qubits(self) -> int:
        return self.index_qubits + self.value_qubits

    def oracle(self) -> GateCounts:
        """The oracle's counts; depths are the longest paths through the whole block sequence."""
        return self._sum(self.oracle_blocks)

    def iterate(self) -> GateCounts:
        return self._sum((*self.oracle_blocks, self.diffusion))

    def _sum(self, blocks: Sequence[_Block]) -> GateCounts:
        tot = GateCounts()
        for b in blocks:
            tot = tot + replace(b.counts, depth=0, rotation_depth=0, t_depth=0, toffoli_depth=0)
        clock = _run(blocks, self.qubits)
        return replace(tot, depth=int(clock["depth"].max()), rotation_depth=int(clock["rotation"].max()),
                       t_depth=int(clock["t"].max()))

    def iterate_increment(self, repeats: int = 40) -> dict[str, float]:
        """Per pass: the asymptotic growth of the longest path per Grover iterate in ``G^r``."""
        blocks = (*self.oracle_blocks, self.diffusion)
        k = self.qubits
        # the iterate's own matrix: propagate each wire's unit clock
        M = {p: np.full((k, k), _NEG) for p in _PASSES}
        for w in range(k):
            clock = {p: np.where(np.arange(k) == w, 0.0, _NEG) for p in _PASSES}
            for b in blocks:
                _apply(clock, b)
            for p in _PASSES:
                M[p][w] = clock[p]
        out = {}
        for p in _PASSES:
            c = np.zeros(k)
            prev = 0.0
            inc = 0.0
            for _ in range(repeats):
                c = np.max(c[:, None] + M[p], axis=0)
                top = float(c.max())
                inc, prev = top - prev, top
            out[p] = inc
        return out


def _run(blocks: Sequence[_Block], k: int) -> dict[str, FloatArray]:
    clock = {p: np.zeros(k) for p in _PASSES}
    for b in blocks:
        _apply(clock, b)
    return clock


def _layout_blocks(layout: ProductLayout, k: int) -> tuple[_Block, _Block]:
    """The diffusion and the state preparation of ``layout``, transpiled (index wires ``0..n-1``)."""
    from qiskit import QuantumCircuit

    from .grover import DiffusionGate, state_preparation

    n = layout.num_qubits
    qc = QuantumCircuit(n)
    qc.append(DiffusionGate(layout), range(n))
    diff = _circuit_block(_transpile0(qc), range(n))
    prep = _circuit_block(_transpile0(state_preparation(layout)), range(n))
    return diff, prep


def layout_prep_counts(layout: ProductLayout) -> GateCounts:
    """The state preparation of ``layout`` (index wires ``0..n-1``), counted from its transpiled circuit."""
    return _layout_blocks(layout, layout.num_qubits)[1].counts


def _oracle_blocks(chains: Sequence[_Chain], n: int, m: int) -> tuple[_Block, ...]:
    val = list(range(n, n + m))
    qft_inv, qft = _qft_blocks(m, val)
    z = _Block((n + m - 1,), {p: np.array([[1.0 if p == "depth" else 0.0]]) for p in _PASSES},
               GateCounts(rz_clifford=1, depth=1))
    enc = [c.block(n + b) for b, c in enumerate(chains)]
    unc = [blk.transpose() for blk in reversed(enc)]
    return (*enc, qft_inv, z, qft, *unc)


def oracle_counts(problem: Problem, family: str, *, max_value_bits: int = DEFAULT_MAX_VALUE_BITS, threshold: float | None = None,
                  cost: QuantizedCost | None = None, max_table_qubits: int = MAX_TABLE_QUBITS) -> CircuitModel:
    """The table or separable oracle's :class:`CircuitModel` for ``problem`` (default product layout).

    ``cost``: a quantized cost to count (default :func:`~qtraj.quantum.encoding.problem_cost`
    with ``strategy=family``); ``threshold``: the integer ``q_y`` when the constant ``rz``
    angles should be classified exactly (default: counted arbitrary, as they change per
    round). The table oracle of a register above ``max_table_qubits`` qubits is counted
    generically (every parity active, ``m = max_value_bits``).
    """
    if family not in ("table", "separable"):
        raise ValueError(f"oracle: expected 'table' or 'separable' for a circuit model, got {family!r}")
    layout = cost.layout if cost is not None else ProductLayout(problem.space)
    if not isinstance(layout, ProductLayout):
        raise ValueError("oracle_counts: the estimate needs a product layout (one register per variable)")
    n = layout.num_qubits
    if n == 0:
        raise ValueError("oracle_counts: the layout has no qubits (a single state)")
    if cost is None and family == "table" and n > max_table_qubits:
        m = max_value_bits
        chains = [_generic_chain(n)] * m
        source = "generic"
    else:
        if cost is None:
            cost = problem_cost(problem, layout, strategy=family, max_value_bits=max_value_bits)
        m = cost.value_bits
        chains = _table_chains(cost, threshold) if cost.kind == "table" else _separable_chains(cost, threshold)
        source = "exact"
    diff, prep = _layout_blocks(layout, n + m)
    return CircuitModel(family=family, source=source, index_qubits=n, value_qubits=m,
                        oracle_blocks=_oracle_blocks(chains, n, m), diffusion=diff, prep=prep)



# ====================================================================== the arithmetic oracle (a cost model)
@dataclass(frozen=True)
class ArithmeticOracle:
    """A cost model of the reversible threshold oracle of one problem (:func:`arithmetic_counts`).

    ``word_bits``: ``b``, the fixed-point width (``integer_bits + fraction_bits``), the
    smallest at which the emulated arithmetic still ranks the grid's best two states apart
    (``precision``); ``toffolis`` per oracle call (compute, compare, uncompute), by operation
    in ``breakdown``; ``workspace_qubits``: the ancillas beside the index register.
    """

    family: str
    word_bits: int
    fraction_bits: int
    integer_bits: int
    index_qubits: int
    workspace_qubits: int
    toffolis: int
    breakdown: dict[str, int]
    precision: dict[str, Any]
    construction: str

    #: CNOTs and logical layers per Toffoli of the ripple-carry steps (two CNOTs into the AND's
    #: inputs, one out, two for the sum bit; the AND and three CNOT layers in sequence): a model
    CX_PER_TOFFOLI = 5
    LAYERS_PER_TOFFOLI = 4

    def counts(self) -> GateCounts:
        """Per oracle call: Toffolis (in sequence: one workspace), CNOTs and depth by the model above."""
        return GateCounts(cx=self.CX_PER_TOFFOLI * self.toffolis, toffolis=self.toffolis,
                          toffoli_depth=self.toffolis, depth=self.LAYERS_PER_TOFFOLI * self.toffolis)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        return d


def arithmetic_model(problem: Problem) -> Any:
    """The problem's declared cost model of its arithmetic oracle (capability ``"arithmetic"``).

    Reached only through the declaration: :meth:`~qtraj.problems.base.Problem.arithmetic_model`
    of a problem that declares ``"arithmetic"``; a problem that does not is asked for its
    reason (its ``arithmetic_model`` raises one), and either way a ``ValueError`` starting
    ``arithmetic oracle:`` says why there is none.
    """
    if problem.supports("arithmetic"):
        try:
            return problem.arithmetic_model()
        except ValueError as exc:
            raise ValueError(f"arithmetic oracle: {exc}") from None
    try:
        problem.arithmetic_model()
    except ValueError as exc:
        raise ValueError(f"arithmetic oracle: {exc}") from None
    raise ValueError(f"arithmetic oracle: {type(problem).__name__} does not declare the capability 'arithmetic'")


def arithmetic_precision(problem: Problem, best_two: Sequence[Sequence[int]], *, max_fraction_bits: int = 64) -> dict[str, Any]:
    """The smallest fixed-point width at which the oracle's arithmetic ranks ``best_two`` apart.

    ``best_two``: the digits of the grid's best state and of its best state of a different
    cost. The arithmetic is emulated exactly in integers (every product, quotient and root
    truncated to ``f`` fraction bits); ``f`` is the smallest number from which on (up to
    ``max_fraction_bits``) the best state's emulated cost stays strictly below the second's.
    The integer bits hold the largest register value over the digit box (states costing over
    twice the best saturate, which cannot move a threshold below them). The family's
    :meth:`~qtraj.reversible.model.ArithmeticModel.precision` does the work.
    """
    return dict(arithmetic_model(problem).precision(best_two, max_fraction_bits=max_fraction_bits))


def arithmetic_counts(problem: Problem, precision: Mapping[str, Any]) -> ArithmeticOracle:
    """The arithmetic oracle's cost model for ``problem`` at ``precision`` (a result of :func:`arithmetic_precision`).

    Raises a ``ValueError`` saying why for families without a model.
    """
    model = arithmetic_model(problem)
    w, f = int(precision["word_bits"]), int(precision["fraction_bits"])
    n = ProductLayout(problem.space).num_qubits
    tof, breakdown, ws = model.toffolis(w, f, n)
    return ArithmeticOracle(family=model.family, word_bits=w, fraction_bits=f, integer_bits=int(precision["integer_bits"]),
                            index_qubits=n, workspace_qubits=ws, toffolis=tof, breakdown=breakdown,
                            precision=dict(precision), construction=model.construction)


def _mcz_counts(n: int) -> GateCounts:
    """A multi-controlled Z on ``n`` qubits from temporary ANDs: ``n - 2`` Toffolis computed and
    uncomputed by measurement (Gidney 2018), a CZ in the middle; ``n - 2`` ancillas."""
    t = max(n - 2, 0)
    return GateCounts(cx=1 + 4 * t, toffolis=t, toffoli_depth=t, depth=2 * (t + 1) + 1)


def with_diffusion(oracle: GateCounts, prep: GateCounts, n: int) -> GateCounts:
    """A Grover iterate from an oracle's counts on ``n`` index qubits: the oracle, then A^dagger, X, a
    multi-controlled Z from ``n - 2`` temporary ANDs, X, A (in sequence)."""
    xs = GateCounts(x=n, depth=1)
    return oracle + prep + xs + _mcz_counts(n) + xs + prep


# ====================================================================== per run, and the preparation alone
def run_counts(call: GateCounts, prep: GateCounts, calls: float, rounds: float, inc: Mapping[str, float],
                t_rot: float) -> dict[str, float]:
    """Counts of a run of ``calls`` iterates in ``rounds`` rounds (each round: the preparation, iterates, a measurement)."""
    c = call.scaled(calls)
    p = prep.scaled(rounds)
    out = {k: c[k] + p[k] for k in _FIELDS}
    out["depth"] = calls * inc["depth"] + rounds * (prep.depth + 1)
    out["rotation_depth"] = calls * inc["rotation"] + rounds * prep.rotation_depth
    out["t_depth"] = calls * inc["t"] + rounds * prep.t_depth
    out["toffoli_depth"] = calls * inc.get("toffoli", 0.0) + rounds * prep.toffoli_depth
    out["t_count"] = calls * call.t_count(t_rot) + rounds * prep.t_count(t_rot)
    out["nonclifford_depth"] = out["rotation_depth"] * t_rot + out["t_depth"] + out["toffoli_depth"]
    out["calls"] = calls
    out["rounds"] = rounds
    return out


def counts_dict(c: GateCounts, t_rot: float) -> dict[str, float]:
    """``c`` as a JSON-ready dict with the total ``rz``, the T count and the non-Clifford depth at ``t_rot`` T per rotation."""
    d: dict[str, float] = {k: float(v) for k, v in c.to_dict().items()}
    d["rz"] = float(c.rz)
    d["t_count"] = c.t_count(t_rot)
    d["nonclifford_depth"] = c.nonclifford_depth(t_rot)
    return d


def prep_counts(levels: Sequence[int]) -> GateCounts:
    """The state preparation of a product layout with these levels, counted per register
    (each register's circuit transpiled once; registers run in parallel, so depths are maxima)."""
    from qiskit import QuantumCircuit
    from qiskit.circuit.library import UniformSuperpositionGate

    tot = GateCounts()
    depth = {p: 0 for p in _PASSES}
    for L in levels:
        k = bits_for(int(L))
        if k == 0:
            continue
        qc = QuantumCircuit(k)
        if L == 2**k:
            qc.h(range(k))
        else:
            qc.append(UniformSuperpositionGate(int(L), k), range(k))
        b = _usp_block(qc, (int(L), k))
        tot = tot + replace(b, depth=0, rotation_depth=0, t_depth=0)
        depth = {"depth": max(depth["depth"], b.depth), "rotation": max(depth["rotation"], b.rotation_depth),
                 "t": max(depth["t"], b.t_depth)}
    return replace(tot, depth=depth["depth"], rotation_depth=depth["rotation"], t_depth=depth["t"])


def _usp_block(qc: Any, key: tuple[int, int]) -> GateCounts:
    if key not in _USP_CACHE:
        _USP_CACHE[key] = _circuit_block(_transpile0(qc), range(qc.num_qubits)).counts
    return _USP_CACHE[key]


_USP_CACHE: dict[tuple[int, int], GateCounts] = {}



# ====================================================================== the arithmetic oracle as built
#: T gates per CCX of a circuit as exported: a Toffoli written out, no measurement-based
#: uncomputation (Amy, Maslov, Mosca, Roetteler, IEEE TCAD 32, 818 (2013): 7 T, T-depth 3).
#: The fault-tolerant estimate prices a Toffoli as one CCZ state instead (``T_PER_TOFFOLI``
#: T where it is made of T states).
T_PER_CCX = 7

#: the basis the arithmetic oracle is counted (and exported) in: X, CX, CCX and the kickback's CZ
ARITHMETIC_COUNT_BASIS = ("x", "cx", "ccx", "cz")


def arithmetic_oracle_circuit(rc: Any) -> Any:
    """The arithmetic threshold oracle built from a :class:`~qtraj.reversible.ReversibleCost`, as each
    Grover iterate applies it (the threshold in its own register, loaded once per round).

    The generic builder :class:`qtraj.quantum.arithmetic.ArithmeticOracleGate` is used where
    it exists; until then ``U = rc.compute()``, the comparison ``[c < t]`` as the carry of
    ``t + ~c`` (Qiskit's ripple-carry adder :func:`qiskit.synthesis.adder_ripple_c04`, the
    threshold register one bit wider than the cost), a CZ on ``(valid, below)``, the comparison
    undone and ``U^dagger`` (this stand-in does not flag unused codes: levels that are not a
    power of two add the generic builder's flags).
    """
    try:
        from .arithmetic import arithmetic_oracle as _generic  # type: ignore[import-not-found,unused-ignore]
    except ImportError:
        return _oracle_from_compute(rc)
    return _generic(rc)


def _oracle_from_compute(rc: Any) -> Any:
    from qiskit import QuantumCircuit
    from qiskit.synthesis import adder_ripple_c04

    U = rc.compute()
    n, w = sum(int(b) for b in rc.index_bits), int(rc.word_bits)
    k = U.num_qubits
    if k < n + w + 1:
        raise ValueError(f"reversible cost: compute() has {k} qubits, fewer than the {n} index + {w} cost + 1 valid "
                         "its widths declare")
    qc = QuantumCircuit(k + w + 3, name="arithmetic_oracle")
    q = qc.qubits
    cost, valid = q[n:n + w], q[n + w]
    thr, carry, helper = q[k:k + w + 1], q[k + w + 1], q[k + w + 2]
    u = U.to_gate(label="U")
    qc.append(u, q[:k])
    adder = adder_ripple_c04(w, kind="half").to_gate(label="t+=~c")
    qc.x(cost)
    qc.append(adder, [*cost, *thr[:-1], carry, helper])
    qc.cx(thr[-1], carry)  # t = 2^w: every valid state below
    qc.cz(valid, carry)
    qc.cx(thr[-1], carry)
    qc.append(adder.inverse(), [*cost, *thr[:-1], carry, helper])
    qc.x(cost)
    qc.append(u.inverse(), q[:k])
    return qc


def circuit_gate_counts(circuit: Any) -> tuple[GateCounts, dict[str, Any]]:
    """Counts of ``circuit`` transpiled as the export writes it (basis :data:`ARITHMETIC_COUNT_BASIS`,
    ``optimization_level=1``, ``seed_transpiler=0``): ``(GateCounts, details)``.

    ``GateCounts``: ``cx`` (CX and CZ: two-qubit Cliffords), ``x``, ``toffolis`` (CCX),
    ``depth``, ``toffoli_depth`` (the most CCX on one path). ``details``: the qubits, the ops
    as Qiskit counts them, multi-controlled X gates before translation, and the T count of the
    circuit as written (:data:`T_PER_CCX` per CCX).
    """
    from qiskit import transpile

    mcx = sum(v for k, v in circuit.decompose(reps=8).count_ops().items() if str(k).startswith("mcx"))
    t = transpile(circuit, basis_gates=list(ARITHMETIC_COUNT_BASIS), optimization_level=1, seed_transpiler=0)
    ops = {str(k): int(v) for k, v in t.count_ops().items()}
    bad = set(ops) - set(ARITHMETIC_COUNT_BASIS)
    if bad:  # pragma: no cover - the basis is fixed
        raise ValueError(f"arithmetic oracle: gates {sorted(bad)} outside X, CX, CCX, CZ")
    ccx = ops.get("ccx", 0)
    depth = int(t.depth())
    tdepth = int(t.depth(filter_function=lambda inst: inst.operation.name == "ccx"))
    gc = GateCounts(cx=ops.get("cx", 0) + ops.get("cz", 0), x=ops.get("x", 0), toffolis=ccx, depth=depth,
                    toffoli_depth=tdepth)
    return gc, {"qubits": int(t.num_qubits), "ops": ops, "ccx": ccx, "cx": ops.get("cx", 0), "cz": ops.get("cz", 0),
                "x": ops.get("x", 0), "mcx_before_translation": int(mcx), "depth": depth, "toffoli_depth": tdepth,
                "t_count_as_written": T_PER_CCX * ccx, "t_per_ccx": T_PER_CCX,
                "basis": list(ARITHMETIC_COUNT_BASIS), "transpile": "optimization_level=1, seed_transpiler=0"}
