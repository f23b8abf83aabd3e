r"""What a quantum search costs end to end: logical resources per oracle call and per Dürr–Høyer run.

:func:`estimate_resources` prices Method IV (Dürr–Høyer over a whole grid) for any problem
whose space has a circuit layout, including the full-size grids that cannot be built as
circuits, with three oracle families:

``table``
    qtraj's threshold oracle on the cost of every state (:mod:`qtraj.quantum.oracles`).
    **It needs every one of the N costs, evaluated classically, before its first
    gate can be compiled** — that is the classical exhaustive search itself — and its parity
    ladder has ``m 2^n`` CNOTs per encoding.
``separable``
    the same oracle on the per-term parities of a separable cost (problems with
    :meth:`~qtraj.problems.base.Problem.separable_terms`: the piecewise-linear
    brachistochrone); ``n/a`` for the others.
``arithmetic``
    a cost model of the oracle a fault-tolerant machine would run: the cost evaluated
    reversibly from the node registers in ``b``-bit fixed point, no classical table
    (:func:`arithmetic_oracle`; the brachistochrone's quadrature and the isoperimetric
    problem's area; the moon landing has none, :data:`NO_ARITHMETIC` says why).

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

**Per run**: a Dürr–Høyer run of ``C`` oracle calls in ``R`` rounds costs ``C`` Grover
iterates and ``R`` state preparations, for ``C`` the measured mean calls *to find* the
minimum and the mean calls *spent* under the paper's stopping rule
(:func:`~qtraj.quantum.statistics.rank_model_statistics` unless measured statistics are
given). Depth per run: ``R`` state preparations plus ``C`` times the iterate's asymptotic
depth increment (the (max, +) iterate matrix applied until the increment is constant).

The run's **wall time** comes from :class:`~qtraj.quantum.ft_model.FaultTolerantModel`, beside
qtraj's classical exhaustive time on the same instance, measured here (or extrapolated from
a measured rate where the grid is too large to enumerate).
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from .._validation import check_float, check_int
from ..problems.base import Problem
from .constants import DEFAULT_MAX_VALUE_BITS
from .encoding import QuantizedCost, problem_cost
from .ft_model import T_PER_TOFFOLI, FaultTolerantModel, FTTime, rotation_class, t_per_rotation
from .layout import ProductLayout
from .oracles import parity_terms, walsh_coefficients

__all__ = [
    "ORACLE_FAMILIES", "MAX_TABLE_QUBITS", "NO_ARITHMETIC", "GateCounts", "OracleEstimate", "ResourceEstimate",
    "ArithmeticOracle", "CircuitModel", "ScanPoint", "TABLE_NOTE", "estimate_resources", "oracle_counts",
    "arithmetic_oracle", "measure_classical", "arithmetic_precision", "cost_against_n", "crossover",
]

#: the oracle families :func:`estimate_resources` prices
ORACLE_FAMILIES = ("table", "separable", "arithmetic")
#: the largest index register whose table oracle is tabulated for exact counts (2^24 codes)
MAX_TABLE_QUBITS = 24
#: why a family has no arithmetic oracle model (by problem class name)
NO_ARITHMETIC = {
    "MoonLanding": (
        "the moon landing's cost is the touchdown time tau, the root of a transcendental landing equation "
        "(exp and log1p of the burn) per control interval, found by a bracketed Newton iteration run to "
        "convergence, and its feasibility needs a bisection for interior minima of the height and a choice "
        "among the intervals; a reversible circuit must run a fixed worst-case number of every iteration for "
        "every state, which qtraj's solver does not bound, so no Toffoli count follows from the construction"),
}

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


# ====================================================================== the arithmetic oracle
def _toff_add(w: int) -> int:
    """An in-place ``w``-bit addition: ``w - 1`` Toffolis (temporary logical ANDs, uncomputed by
    measurement; Gidney, *Halving the cost of quantum addition*, Quantum 2, 74 (2018))."""
    return max(w - 1, 0)


def _toff_linear(n_bits: int, w: int) -> int:
    """``sum_k d_k c_k`` over the index register (classical ``c_k``): one controlled addition of the
    shifted constant per index bit, the constant loaded by CNOTs from the control (Clifford),
    then added: ``n (w - 1)`` (Gidney 2018)."""
    return n_bits * _toff_add(w)


def _toff_mult(a: int, b: int) -> int:
    """Schoolbook product of an ``a``- and a ``b``-bit register: ``b`` controlled additions of ``a``
    bits, each ``a`` ANDs to copy the addend under the control plus an ``a``-bit addition:
    ``b (2a - 1)`` (Gidney 2018; the ``~2n^2`` of schoolbook multiplication in Gidney, *Windowed
    quantum arithmetic*, arXiv:1905.07682 (2019))."""
    return b * (a + _toff_add(a))


def _toff_const_mult(w: int, constant_int: int) -> int:
    """A ``w``-bit register times a classical constant: one shifted addition per set bit of the
    constant beyond the first (the first is a copy, Clifford): ``(popcount - 1)(w - 1)``."""
    ones = bin(abs(int(constant_int))).count("1")
    return max(ones - 1, 0) * _toff_add(w)


def _toff_div(w: int) -> int:
    """A ``w``-bit quotient by non-restoring division: ``w`` add-or-subtract steps of ``w`` bits
    (the choice by CNOTs from the partial remainder's sign): ``w (w - 1)`` (Thapliyal,
    Muñoz-Coreas, Varun, Humble, *Quantum circuit designs of integer division optimizing
    T-count and T-depth*, IEEE TETC 9, 1045 (2021))."""
    return w * _toff_add(w)


def _toff_sqrt(w: int) -> int:
    """A ``w``-bit root of a ``2w``-bit radicand by the non-restoring algorithm: step ``i`` adds or
    subtracts on ``i + 2`` bits: ``sum_i (i + 1) = w (w + 3) / 2`` (Muñoz-Coreas & Thapliyal,
    *T-count and qubit optimized quantum circuit design of the non-restoring square root
    algorithm*, ACM JETC 14, 36 (2018))."""
    return w * (w + 3) // 2


def _toff_compare(w: int) -> int:
    """``x < c`` for a classical ``c``: the carry chain of ``x - c`` (Gidney 2018): ``w`` Toffolis."""
    return w


@dataclass(frozen=True)
class ArithmeticOracle:
    """A cost model of the reversible threshold oracle of one problem (:func:`arithmetic_oracle`).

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


def _fixed(x: float, f: int) -> int:
    return int(round(x * 2**f))


def _digits_box(problem: Problem) -> tuple[FloatArray, FloatArray, list[int]]:
    """Uniform grids only: per variable the first value, the step and the level count."""
    lo, step, L = [], [], []
    for v in problem.space.values:
        d = np.diff(v)
        if v.size > 1 and not np.allclose(d, d[0], rtol=1e-9, atol=1e-12):
            raise ValueError(f"arithmetic oracle: {problem.name}'s grid is not uniform (a register value must be "
                             "an affine function of its digits)")
        lo.append(float(v[0]))
        step.append(float(d[0]) if v.size > 1 else 0.0)
        L.append(int(v.size))
    return np.array(lo), np.array(step), L


def _linear_consts(base: FloatArray, basis: FloatArray, lo: FloatArray, step: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``base + sum_k v_k basis[k]`` with ``v_k = lo_k + step_k d_k`` as ``alpha + sum_k d_k beta[k]``."""
    alpha = base + lo @ basis
    beta = step[:, None] * basis
    return alpha, beta


def _box_max(alpha: FloatArray, beta: FloatArray, L: Sequence[int]) -> float:
    """The largest ``|alpha + sum_k d_k beta[k]|`` over the digit box (per column, then the max)."""
    span = np.asarray(L, dtype=float)[:, None] - 1
    hi = alpha + np.sum(np.maximum(beta, 0) * span, axis=0)
    lo = alpha + np.sum(np.minimum(beta, 0) * span, axis=0)
    return float(np.max(np.maximum(np.abs(hi), np.abs(lo))))


class _BrachistochroneArith:
    """The brachistochrone's batch quadrature, ``T = sum_q W_q sqrt((1 + D_q^2) / Q_q)``, reversibly.

    ``D_q = y'(x_q)`` and ``Q_q`` (the depth quotient ``(y0 - y)/(x - x0)``) are linear in the
    node values, hence in the digits of the index register: Lagrange (or coefficient) basis
    values at the quadrature points are classical constants.
    """

    family = "brachistochrone quadrature"

    def __init__(self, problem: Any):
        self.p = problem
        self.lo, self.step, self.L = _digits_box(problem)
        self.Q = int(problem.quad_points)
        self.aD, self.bD = _linear_consts(problem._cD, problem._BD, self.lo, self.step)
        self.aQ, self.bQ = _linear_consts(problem._cQ, problem._BQ, self.lo, self.step)  # Q + 1 columns (x0 last)
        self.W = np.asarray(problem._wq, dtype=float)

    def float_cost(self, digits: Sequence[int]) -> float:
        d = np.asarray(digits, dtype=float)
        D = self.aD + d @ self.bD
        Qv = self.aQ + d @ self.bQ
        if Qv.min() <= 0:
            return math.inf
        return float(np.sum(self.W * np.sqrt((1 + D * D) / Qv[:-1])))

    def fixed_cost(self, digits: Sequence[int], f: int, cap: int) -> float:
        """The cost as the circuit computes it at ``f`` fraction bits (every product, quotient and
        root truncated; intermediates saturating at ``cap``), in units of ``2^-f``."""
        one = 1 << f
        tot = 0
        dg = [int(x) for x in digits]
        for q in range(self.Q + 1):
            Qi = _fixed(self.aQ[q], f) + sum(di * _fixed(self.bQ[k, q], f) for k, di in enumerate(dg))
            if Qi <= 0:
                return math.inf
            if q == self.Q:
                break
            Di = _fixed(self.aD[q], f) + sum(di * _fixed(self.bD[k, q], f) for k, di in enumerate(dg))
            U = one + ((Di * Di) >> f)
            R = min((U << f) // Qi, cap)
            S = math.isqrt(R << f)
            tot += (_fixed(self.W[q], f) * S) >> f
        return float(tot)

    def ranges(self, best_cost: float) -> float:
        """The largest magnitude a register holds (states costing over ``2 x best`` saturate)."""
        Dmax = _box_max(self.aD, self.bD, self.L)
        Qmax = _box_max(self.aQ, self.bQ, self.L)
        rcap = (2 * best_cost / float(self.W.min())) ** 2
        return max(1 + Dmax * Dmax, Qmax, rcap, 2 * best_cost)

    def rcap(self, best_cost: float, f: int) -> int:
        return int((2 * best_cost / float(self.W.min())) ** 2 * 2**f) + 1

    def toffolis(self, w: int, f: int, n: int) -> tuple[int, dict[str, int], int]:
        Q = self.Q
        acc = w + max(1, math.ceil(math.log2(Q)))
        per = {"linear forms D_q, Q_q": 2 * _toff_linear(n, w), "square D_q^2": _toff_mult(w, w),
               "1 + D_q^2": _toff_add(w), "division (1 + D^2)/Q": _toff_div(w), "square root": _toff_sqrt(w)}
        weights = sum(_toff_const_mult(w, _fixed(x, f)) for x in self.W)
        accumulate = Q * _toff_add(acc)
        point_total = Q * sum(per.values()) + weights
        # per point: compute, add into the accumulator, uncompute; twice (the accumulator is uncomputed too)
        feas = _toff_linear(n, w) + (Q + 1)  # Q(x0) and the running AND of the Q + 1 sign bits
        breakdown = {k: 4 * Q * v for k, v in per.items()}
        breakdown["weights W_q x sqrt"] = 4 * weights
        breakdown["accumulate"] = 2 * accumulate
        breakdown["feasibility (Q_q > 0 at every point and x0)"] = 2 * feas
        breakdown["compare with the threshold"] = 2 * _toff_compare(acc)
        total = sum(breakdown.values())
        assert total == 4 * point_total + 2 * accumulate + 2 * feas + 2 * _toff_compare(acc)
        workspace = 9 * w + acc + (Q + 2) + 1  # 7 point registers, 2w scratch, accumulator, flags, result
        return total, breakdown, workspace

    construction = (
        "per quadrature point: D_q and Q_q as linear forms in the digits (controlled constant additions), "
        "D_q^2, 1 + D_q^2, the quotient by Q_q, its square root, times the weight W_q (a classical constant), "
        "added into the accumulator, then the point's registers uncomputed; the sign bits of Q_q (and Q at x0) "
        "ANDed into a feasibility flag; the accumulator compared with the threshold, the phase set by a CZ on "
        "(below, feasible), and everything uncomputed")


class _IsoperimetricArith:
    """The isoperimetric area's batch form ``A = (l^2/2) I / L^2``, ``I = d^T G d`` (exact Gram matrix),
    ``L = sum_q w_q sqrt(P_q^2 + P'_q^2)``; by scale invariance the digits stand for the node
    values (the grid must start at 0)."""

    family = "isoperimetric area"

    def __init__(self, problem: Any):
        self.p = problem
        self.lo, self.step, self.L = _digits_box(problem)
        if np.any(np.abs(self.lo) > 0):
            raise ValueError(f"arithmetic oracle: {problem.name}'s node values must start at 0 (the model uses "
                             "the area's scale invariance: digits stand for the values)")
        th = problem._thq
        self.Phi = np.array([b(th) for b in problem.basis])
        self.DPhi = np.array([b(th) for b in problem.dbasis])
        self.G = np.asarray(problem._gram, dtype=float)
        self.w = np.asarray(problem._w, dtype=float)
        self.Q = int(problem.quad_points)
        self.const = float(problem._const)

    def float_cost(self, digits: Sequence[int]) -> float:
        d = np.asarray(digits, dtype=float)
        Iv = float(d @ self.G @ d)
        P = d @ self.Phi
        dP = d @ self.DPhi
        Lv = float(np.sum(self.w * np.sqrt(P * P + dP * dP)))
        return -self.const * Iv / (Lv * Lv) if Lv > 0 else math.inf

    def fixed_ratio(self, digits: Sequence[int], f: int) -> tuple[int, int]:
        """``(I, L)`` as the circuit computes them at ``f`` fraction bits (units ``2^-f``)."""
        dg = [int(x) for x in digits]
        n = len(dg)
        Gi = [[_fixed(self.G[i, j], f) for j in range(n)] for i in range(n)]
        Iv = sum(dg[i] * sum(Gi[i][j] * dg[j] for j in range(n)) for i in range(n))
        Lv = 0
        for q in range(self.Q):
            P = sum(dg[k] * _fixed(self.Phi[k, q], f) for k in range(n))
            dP = sum(dg[k] * _fixed(self.DPhi[k, q], f) for k in range(n))
            S = (P * P + dP * dP) >> f
            Lv += (_fixed(self.w[q], f) * math.isqrt(S << f)) >> f
        return Iv, Lv

    def ranges(self, best_cost: float) -> float:
        Lm = np.asarray(self.L, dtype=float) - 1
        Pmax = float(np.max(np.abs(self.Phi).T @ Lm))
        dPmax = float(np.max(np.abs(self.DPhi).T @ Lm))
        Imax = float(Lm @ np.abs(self.G) @ Lm)
        Lmax = float(np.sum(self.w)) * math.hypot(Pmax, dPmax)
        return max(Pmax * Pmax + dPmax * dPmax, Imax, Lmax * Lmax)

    def toffolis(self, w: int, f: int, n: int) -> tuple[int, dict[str, int], int]:
        Q, nv = self.Q, len(self.L)
        acc = w + max(1, math.ceil(math.log2(Q)))
        nbits = [max(1, math.ceil(math.log2(L))) for L in self.L]
        per = {"linear forms P_q, P'_q": 2 * _toff_linear(n, w), "squares P^2, P'^2": 2 * _toff_mult(w, w),
               "P^2 + P'^2": _toff_add(w), "square root": _toff_sqrt(w)}
        weights = sum(_toff_const_mult(w, _fixed(x, f)) for x in self.w)
        length = 4 * (Q * sum(per.values()) + weights) + 2 * Q * _toff_add(acc)
        area = nv * (_toff_linear(n, w) + _toff_mult(w, max(nbits)) + _toff_add(acc))  # I = sum_i d_i (G d)_i
        compare = _toff_mult(acc, acc) + (w // 2) * _toff_add(2 * acc) + _toff_compare(2 * acc)  # L^2, y L^2, I > y L^2
        feas = nv * _toff_linear(n, w) + nv + (n - 1)  # Bernstein coefficients' signs, AND; not all zero
        breakdown = {k: 4 * Q * v for k, v in per.items()}
        breakdown["weights w_q x sqrt"] = 4 * weights
        breakdown["accumulate L"] = 2 * Q * _toff_add(acc)
        breakdown["I = d^T G d"] = 2 * area
        breakdown["L^2, y L^2, compare I > y L^2"] = 2 * compare
        breakdown["feasibility (Bernstein signs, not all zero)"] = 2 * feas
        total = sum(breakdown.values())
        assert total == length + 2 * area + 2 * compare + 2 * feas
        workspace = 8 * w + 4 * acc + nv + 3
        return total, breakdown, workspace

    construction = (
        "I = sum_i d_i (G d)_i (linear forms and digit products); per quadrature point: P_q and P'_q as linear "
        "forms, their squares, the sum, its square root, times w_q, added into L, the point uncomputed; then L^2, "
        "y L^2 for the round's threshold y (a classical constant), the comparison I > y L^2, the phase by a CZ with "
        "the feasibility flag (every Bernstein coefficient of q = p / (theta - pi/2) non-negative: the sufficient "
        "test qtraj applies first, its subdivision not modelled; the all-zero state excluded), and everything "
        "uncomputed")


def _arith_model(problem: Problem) -> _BrachistochroneArith | _IsoperimetricArith:
    from ..problems.brachistochrone.model import PolynomialBrachistochrone
    from ..problems.isoperimetric.model import IsoperimetricLagrange

    if isinstance(problem, PolynomialBrachistochrone):
        return _BrachistochroneArith(problem)
    if isinstance(problem, IsoperimetricLagrange):
        return _IsoperimetricArith(problem)
    why = NO_ARITHMETIC.get(type(problem).__name__)
    raise ValueError(f"arithmetic oracle: no model for {type(problem).__name__}"
                     + (f": {why}" if why else " (the polynomial brachistochrone and the isoperimetric problem have one)"))


def arithmetic_precision(problem: Problem, best_two: Sequence[Sequence[int]], *, max_fraction_bits: int = 64) -> dict[str, Any]:
    """The smallest fixed-point width at which the oracle's arithmetic ranks ``best_two`` apart.

    ``best_two``: the digits of the grid's best state and of its best state of a different
    cost. The arithmetic is emulated exactly in integers (every product, quotient and root
    truncated to ``f`` fraction bits); ``f`` is the smallest number from which on (up to
    ``max_fraction_bits``) the best state's emulated cost stays strictly below the second's.
    The integer bits hold the largest register value over the digit box (states costing over
    twice the best saturate, which cannot move a threshold below them).
    """
    model = _arith_model(problem)
    if len(best_two) != 2:
        raise ValueError("best_two: expected the digits of two states")
    c1, c2 = (model.float_cost(s) for s in best_two)
    if not c1 < c2:
        raise ValueError(f"best_two: the first state must cost strictly less (got {c1!r} and {c2!r})")
    ok = []
    for f in range(1, max_fraction_bits + 1):
        if isinstance(model, _BrachistochroneArith):
            cap = model.rcap(abs(c1), f)
            a, b = (model.fixed_cost(s, f, cap) for s in best_two)
            ok.append(a < b)
        else:
            (I1, L1), (I2, L2) = (model.fixed_ratio(s, f) for s in best_two)
            ok.append(L1 > 0 and L2 > 0 and I1 * L2 * L2 > I2 * L1 * L1)  # area 1 > area 2
    if not ok[-1]:
        raise ValueError(f"arithmetic precision: the best two states are not separated even at {max_fraction_bits} "
                         "fraction bits")
    f0 = max_fraction_bits
    while f0 > 1 and ok[f0 - 2]:
        f0 -= 1
    ibits = math.ceil(math.log2(model.ranges(abs(c1)) + 1)) + 1  # one sign bit
    return {"fraction_bits": f0, "integer_bits": ibits, "word_bits": f0 + ibits, "best": [int(x) for x in best_two[0]],
            "second": [int(x) for x in best_two[1]], "best_cost": c1, "second_cost": c2, "gap": c2 - c1,
            "relative_gap": (c2 - c1) / abs(c1) if c1 else math.inf}


def arithmetic_oracle(problem: Problem, best_two: Sequence[Sequence[int]] | None = None, *,
                      precision: Mapping[str, Any] | None = None) -> ArithmeticOracle:
    """The arithmetic oracle's cost model for ``problem`` at the precision that separates its best two states.

    ``best_two``: digits of the best state and the best of a different cost (default: found by
    :func:`_best_two`); or ``precision``: a result of :func:`arithmetic_precision`. Raises a
    ``ValueError`` saying why for families without a model (:data:`NO_ARITHMETIC`).
    """
    model = _arith_model(problem)
    if precision is None:
        pair = _best_two(problem)["digits"] if best_two is None else best_two
        precision = arithmetic_precision(problem, pair)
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


# ====================================================================== the classical side
def _distinct_two(cands: Sequence[tuple[float, Sequence[int]]]) -> list[list[int]] | None:
    """The first two candidates (sorted by batch cost) whose costs differ (relative > 1e-12)."""
    ordered = sorted(((c, tuple(int(x) for x in d)) for c, d in cands if math.isfinite(c)), key=lambda t: t[0])
    if not ordered:
        return None
    c0, d0 = ordered[0]
    for c, d in ordered[1:]:
        if c - c0 > 1e-12 * max(1.0, abs(c0)):
            return [list(d0), list(d)]
    return None


def _finalists(problem: Problem, res: Any) -> list[tuple[float, list[int]]]:
    top: list[dict[str, Any]] = next((h["top"] for h in reversed(res.history) if h.get("stage") == "finalists"), [])
    out = []
    for t in top:
        out.append((float(t["batch_fun"]), [int(x) for x in problem.space.digits(int(t["index"]))]))
    return out


def _window_two(problem: Problem, digits: Sequence[int], radius: int = 2) -> list[list[int]] | None:
    """The best two distinct costs among the states within ``radius`` grid steps of ``digits``."""
    from ..space import SearchSpace

    lows, vals = [], []
    for k, (v, dk) in enumerate(zip(problem.space.values, digits, strict=True)):
        lo, hi = max(0, int(dk) - radius), min(v.size - 1, int(dk) + radius)
        lows.append(lo)
        vals.append(v[lo:hi + 1])
        del k
    win = problem.with_space(SearchSpace(vals, names=problem.space.names), name=f"{problem.name}/window")
    costs = win.cost_range(0, win.space.size)
    order = np.argsort(costs)[:32]
    cands = [(float(costs[i]), [int(x) + lo for x, lo in zip(win.space.digits(int(i)), lows, strict=True)]) for i in order]
    return _distinct_two(cands)


def measure_classical(problem: Problem, *, max_seconds: float = 60.0, sample_states: int = 1 << 22) -> dict[str, Any]:
    """qtraj's classical exhaustive search (Method I) on ``problem``: measured, or extrapolated.

    When qtraj's own estimate (``N / problem.exhaustive_rate``) is within ``max_seconds`` the
    search is run and timed (``measured: True``; the result's finalists are kept). Otherwise
    the states per second of the same kernel (``range_topk``) are measured on the first
    ``sample_states`` states (at most about 2 s of them by qtraj's estimate) and ``N``
    divided by that rate (``measured: False``).
    """
    from ..classical import exhaustive

    N = problem.space.size
    if N / float(problem.exhaustive_rate) <= max_seconds:
        res = exhaustive(problem, progress=False, max_seconds=max(max_seconds * 10, 60.0))
        return {"time_s": float(res.wall_time_s), "measured": True, "method": "exhaustive (Method I), measured",
                "states_per_s": N / res.wall_time_s if res.wall_time_s > 0 else math.inf, "N": N, "result": res}
    n = min(N, int(sample_states), max(1 << 16, int(2.0 * float(problem.exhaustive_rate))))  # about 2 s
    problem.range_topk(0, min(N, 2), 2)  # compile outside the timing
    t0 = time.perf_counter()
    problem.range_topk(0, n, 16)
    dt = time.perf_counter() - t0
    rate = n / dt if dt > 0 else math.inf
    return {"time_s": N / rate, "measured": False,
            "method": f"extrapolated: N / the measured rate of Method I's kernel on {n:,} states", "states_per_s": rate,
            "N": N, "result": None}


def _best_two(problem: Problem, *, reference: Sequence[float] | None = None,
              classical: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The grid's best state and its best state of a different cost (digits), and how they were found.

    From the finalists of an exhaustive search where one ran or takes at most a minute by qtraj's
    estimate (exact); else from the ``+-2``-step
    window around ``reference`` (the best state's values) or around the best state of the
    problem's own exact search or branch and bound (or, failing those, a hybrid search): the
    second state is then the window's (its gap is an upper bound on the grid's, so the width
    derived from it is a lower bound).
    """
    res = None if classical is None else classical.get("result")
    if res is None and reference is None and problem.space.size / float(problem.exhaustive_rate) <= 60.0:
        from ..classical import exhaustive

        res = exhaustive(problem, progress=False)
    if res is not None:
        two = _distinct_two(_finalists(problem, res))
        if two is not None:
            return {"digits": two, "how": "the two best distinct costs of the exhaustive search (exact)", "exact": True}
    if reference is not None:
        center = [int(x) for x in problem.space.digits_of_values(np.asarray(reference, dtype=float))]
        how = "the reference state and the best other cost within 2 grid steps (a lower bound on the width)"
    else:
        from ..classical import hybrid

        if problem.supports("exact"):
            method, r = "exact", problem.exact_search(progress=False)
        elif problem.supports("branch-and-bound") and problem.space.size <= 10**11:
            method, r = "branch-and-bound", problem.branch_and_bound(progress=False)
        else:
            method, r = "hybrid", hybrid(problem, rng=0)
        # the nearest grid state (a hybrid search's refined grid lies between the grid's values)
        center = [int(np.argmin(np.abs(v - x))) for v, x in zip(problem.space.values, r.x, strict=True)]
        how = f"the {method} optimum and the best other cost within 2 grid steps (a lower bound on the width)"
    two = _window_two(problem, center)
    if two is None:
        raise ValueError(f"{problem.name}: no two distinct feasible costs near the best state")
    return {"digits": two, "how": how, "exact": False}


# ====================================================================== the estimate
#: what the table oracle costs before its first gate
TABLE_NOTE = ("the table oracle needs the cost of every one of the N states, evaluated classically, before its first "
              "gate can be compiled: that is the classical exhaustive search itself, so a quantum run with it can never "
              "finish before the classical search does")


@dataclass(frozen=True)
class OracleEstimate:
    """One oracle family's resources for a problem (``available: False`` with ``reason`` where it has none).

    ``per_call``: one Grover iterate (the oracle, then the diffusion); ``oracle``: the oracle
    alone; ``per_run``: ``{"to_find": ..., "spent": ...}`` for the mean calls to find the
    minimum and the stopping rule's spend; ``wall_time``: the fault-tolerant model's time of
    each (:class:`~qtraj.quantum.ft_model.FTTime` as a dict). ``precision``: the per-rotation
    synthesis error ``eps``; ``t_per_rotation``: T gates per arbitrary rotation at ``eps``.
    """

    family: str
    available: bool
    reason: str | None = None
    source: str | None = None
    qubits: dict[str, int] = field(default_factory=dict)
    per_call: dict[str, float] = field(default_factory=dict)
    oracle: dict[str, float] = field(default_factory=dict)
    per_run: dict[str, dict[str, float]] = field(default_factory=dict)
    precision: float | None = None
    t_per_rotation: float | None = None
    wall_time: dict[str, dict[str, Any]] = field(default_factory=dict)
    classical_first_s: float | None = None
    details: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class ResourceEstimate:
    """:func:`estimate_resources`'s answer: per oracle family, per call and per run, beside the classical time."""

    problem: str
    N: int
    levels: tuple[int, ...]
    index_qubits: int
    calls: dict[str, Any]
    classical: dict[str, Any]
    model: dict[str, Any]
    oracles: dict[str, OracleEstimate]
    notes: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """One JSON-ready dict (``qtraj resources PRESET --json`` prints it)."""
        return {"problem": self.problem, "N": self.N, "levels": list(self.levels), "index_qubits": self.index_qubits,
                "calls": dict(self.calls), "classical": dict(self.classical), "ft_model": dict(self.model),
                "oracles": {k: v.to_dict() for k, v in self.oracles.items()}, "notes": list(self.notes)}

    def lines(self) -> list[str]:
        """A readable summary (what ``qtraj resources PRESET`` prints)."""
        c = self.calls
        out = [f"{self.problem}: N = {self.N:,} states ({' x '.join(map(str, self.levels))}), "
               f"{self.index_qubits} index qubits",
               f"  Dürr–Høyer: {c['mean_calls_to_find']:,.0f} oracle calls to find the minimum, "
               f"{c['mean_calls_spent']:,.0f} spent by the stopping rule, {c['mean_rounds']:,.0f} rounds ({c['source']})",
               f"  classical exhaustive: {_fmt_s(self.classical['time_s'])} ({self.classical['method']})"]
        for name, o in self.oracles.items():
            if not o.available:
                out.append(f"  {name:<10} n/a: {o.reason}")
                continue
            pc, run = o.per_call, o.per_run["spent"]
            wt = o.wall_time["spent"]
            out.append(f"  {name:<10} {o.qubits['total']} logical qubits; per call {pc['cx']:.3g} CNOTs, "
                       f"{pc['rz_arbitrary']:.3g} rotations, {pc['toffolis']:.3g} Toffolis, T {pc['t_count']:.3g}, "
                       f"depth {pc['depth']:.3g}; per run (spent) T {run['t_count']:.3g}; "
                       f"wall time {_fmt_s(wt['wall_time_s'])} (d = {wt['code_distance']}, "
                       f"{wt['physical_qubits']:.3g} physical qubits, {wt['limited_by']}-limited)")
        out += [f"  note: {n}" for n in self.notes]
        return out


def _fmt_s(s: float) -> str:
    if not math.isfinite(s):
        return str(s)
    if s < 1e-3:
        return f"{s * 1e6:.3g} us"
    if s < 120:
        return f"{s:.3g} s"
    if s < 3 * 86400:
        return f"{s / 3600:.3g} h"
    return f"{s / 3.15576e7:.3g} years"


def _check_families(oracle: str | Sequence[str] | None) -> tuple[str, ...]:
    fams = ORACLE_FAMILIES if oracle is None else ((oracle,) if isinstance(oracle, str) else tuple(oracle))
    for f in fams:
        if f not in ORACLE_FAMILIES:
            raise ValueError(f"oracle: unknown family {f!r}; expected one of {', '.join(ORACLE_FAMILIES)}")
    if not fams:
        raise ValueError("oracle: give at least one family")
    return fams


def _calls(problem: Problem, calls: Mapping[str, Any] | Any | None, seeds: int) -> dict[str, Any]:
    if calls is None:
        from .statistics import rank_model_statistics

        s = rank_model_statistics(problem.space.size, seeds).summary()
        src = f"rank model, {seeds} seeds (exact for distinct costs)"
    else:
        s = dict(calls.summary()) if hasattr(calls, "summary") else dict(calls)
        src = str(s.get("source", f"measured ({s.get('backend', 'given')}, {s.get('seeds', '?')} seeds)"))
    out = {k: float(s[k]) for k in ("mean_calls_to_find", "mean_calls_spent", "mean_rounds")}
    for k, v in out.items():
        if not (math.isfinite(v) and v >= 0):
            raise ValueError(f"calls: {k} must be a finite number >= 0, got {v!r}")
    return {**out, "source": src}


def _run_counts(call: GateCounts, prep: GateCounts, calls: float, rounds: float, inc: Mapping[str, float],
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


def _per(c: GateCounts, t_rot: float) -> dict[str, float]:
    d: dict[str, float] = {k: float(v) for k, v in c.to_dict().items()}
    d["rz"] = float(c.rz)
    d["t_count"] = c.t_count(t_rot)
    d["nonclifford_depth"] = c.nonclifford_depth(t_rot)
    return d


def _finish(family: str, source: str, qubits: dict[str, int], call: GateCounts, oracle: GateCounts, prep: GateCounts,
            inc: Mapping[str, float], calls: Mapping[str, Any], model: FaultTolerantModel, precision: float | None,
            details: dict[str, Any], classical_first: float | None = None) -> OracleEstimate:
    rounds = float(calls["mean_rounds"])
    arb_run = float(calls["mean_calls_spent"]) * call.rz_arbitrary + rounds * prep.rz_arbitrary
    if precision is None:
        eps = model.synthesis_budget / arb_run if arb_run > 0 else None
    else:
        eps = float(precision)
    t_rot = 0.0 if eps is None else t_per_rotation(min(eps, 0.5))
    runs, walls = {}, {}
    for key, n_calls in (("to_find", calls["mean_calls_to_find"]), ("spent", calls["mean_calls_spent"])):
        r = _run_counts(call, prep, float(n_calls), rounds, inc, t_rot)
        runs[key] = r
        ft: FTTime = model.run_time(logical_qubits=qubits["total"], t_count=r["t_count"] - T_PER_TOFFOLI * r["toffolis"],
                                    toffolis=r["toffolis"], nonclifford_depth=r["nonclifford_depth"], depth=r["depth"])
        w = ft.to_dict()
        if classical_first is not None:
            w["wall_time_with_table_s"] = ft.wall_time_s + classical_first
        walls[key] = w
    return OracleEstimate(family=family, available=True, source=source, qubits=qubits, per_call=_per(call, t_rot),
                          oracle=_per(oracle, t_rot), per_run=runs, precision=eps, t_per_rotation=t_rot or None,
                          wall_time=walls, classical_first_s=classical_first, details=details)


def _circuit_estimate(problem: Problem, family: str, calls: Mapping[str, Any], model: FaultTolerantModel,
                      precision: float | None, classical: Mapping[str, Any], exact_table: bool,
                      max_table_qubits: int) -> OracleEstimate:
    if family == "separable" and problem.separable_terms() is None:
        return OracleEstimate(family=family, available=False,
                              reason=f"{type(problem).__name__} has no separable cost (separable_terms() is None)")
    cm = oracle_counts(problem, family, max_table_qubits=max_table_qubits if exact_table else 0)
    inc = cm.iterate_increment()
    n, m = cm.index_qubits, cm.value_qubits
    details = {"counts": ("exact: the parity terms of the quantized cost" if cm.source == "exact" else
                          "generic: every parity of the index register active, m = max_value_bits (an upper bound)"),
               "diffusion": cm.diffusion.counts.to_dict(), "state_preparation": cm.prep.counts.to_dict()}
    first = float(classical["time_s"]) if family == "table" else None
    if family == "table":
        details["note"] = TABLE_NOTE
    return _finish(family, cm.source, {"index": n, "value": m, "ancilla": 0, "total": n + m}, cm.iterate(), cm.oracle(),
                   cm.prep.counts, inc, calls, model, precision, details, first)


def _arith_estimate(problem: Problem, calls: Mapping[str, Any], model: FaultTolerantModel, precision: float | None,
                    classical: Mapping[str, Any], best_two: Sequence[Sequence[int]] | None,
                    reference: Sequence[float] | None) -> OracleEstimate:
    try:
        _arith_model(problem)
    except ValueError as exc:
        return OracleEstimate(family="arithmetic", available=False, reason=str(exc).split(": ", 1)[-1])
    if best_two is None:
        found = _best_two(problem, reference=reference, classical=classical)
        pair, how = found["digits"], found["how"]
    else:
        pair, how = [list(map(int, s)) for s in best_two], "given"
    ar = arithmetic_oracle(problem, precision=arithmetic_precision(problem, pair))
    layout = ProductLayout(problem.space)
    _, prep = _layout_blocks(layout, layout.num_qubits)
    call, prep_c, n = _arith_iterate(ar, prep.counts, layout.num_qubits)
    anc = max(ar.workspace_qubits, n - 2)
    inc = {"depth": float(call.depth), "rotation": float(call.rotation_depth), "t": float(call.t_depth),
           "toffoli": float(call.toffoli_depth)}
    details = {"word_bits": ar.word_bits, "fraction_bits": ar.fraction_bits, "integer_bits": ar.integer_bits,
               "precision_from": how, "best_two": ar.precision, "toffolis_by_operation": ar.breakdown,
               "construction": ar.construction, "cnots_and_depth": (
                   f"a model: {ArithmeticOracle.CX_PER_TOFFOLI} CNOTs and {ArithmeticOracle.LAYERS_PER_TOFFOLI} logical "
                   "layers per Toffoli of the ripple-carry steps"),
               "diffusion": "A^dagger, X, a multi-controlled Z from n - 2 temporary ANDs (Gidney 2018), X, A"}
    return _finish("arithmetic", "cost model", {"index": n, "value": 0, "ancilla": anc, "total": n + anc}, call,
                   ar.counts(), prep_c, inc, calls, model, precision, details)


def _arith_iterate(ar: ArithmeticOracle, prep: GateCounts, n: int) -> tuple[GateCounts, GateCounts, int]:
    """The arithmetic oracle's Grover iterate: the oracle, then A^dagger, X, MCZ (ANDs), X, A (sequential)."""
    xs = GateCounts(x=n, depth=1)
    diff = prep + xs + _mcz_counts(n) + xs + prep
    return ar.counts() + diff, prep, n


def estimate_resources(problem: Problem | str, oracle: str | Sequence[str] | None = None, *,
                       precision: float | None = None, model: FaultTolerantModel | None = None,
                       calls: Mapping[str, Any] | Any | None = None, classical: Mapping[str, Any] | float | None = None,
                       seeds: int = 100, exact_table: bool = True, max_table_qubits: int = MAX_TABLE_QUBITS,
                       best_two: Sequence[Sequence[int]] | None = None, reference: Sequence[float] | None = None,
                       max_classical_seconds: float = 60.0) -> ResourceEstimate:
    """Logical resources of Method IV on ``problem`` per oracle family, per call and per run, and the wall time.

    ``problem``: a :class:`~qtraj.problems.base.Problem` or a preset name. ``oracle``: a family
    (``table``, ``separable``, ``arithmetic``) or several (default all three). ``precision``:
    the synthesis error per arbitrary rotation (default: the model's synthesis budget over the
    run's rotations). ``model``: the :class:`~qtraj.quantum.ft_model.FaultTolerantModel`
    (default: the literature values). ``calls``: Dürr–Høyer statistics (a
    :class:`~qtraj.quantum.statistics.DHStatistics` or a mapping with ``mean_calls_to_find``,
    ``mean_calls_spent``, ``mean_rounds``; default: the rank model with ``seeds`` seeds).
    ``classical``: the classical exhaustive time in seconds, or a
    :func:`measure_classical` dict (default: measured now). ``exact_table=False`` counts the
    table oracle generically (fast; an upper bound). ``best_two`` / ``reference``: the digits of
    the grid's best two states, or the best state's values, for the arithmetic oracle's width
    (default: found, see :func:`_best_two`).
    """
    from ..problems.registry import get_problem

    if isinstance(problem, str):
        problem = get_problem(problem)
    if not isinstance(problem, Problem):
        raise TypeError(f"problem: expected a qtraj Problem or a preset name, got {type(problem).__name__}")
    fams = _check_families(oracle)
    if precision is not None:
        precision = check_float("precision", precision, minimum=0.0, maximum=1.0, open_minimum=True)
    model = FaultTolerantModel() if model is None else model
    if not isinstance(model, FaultTolerantModel):
        raise TypeError(f"model: expected a FaultTolerantModel, got {type(model).__name__}")
    seeds = check_int("seeds", seeds, 1)
    layout = ProductLayout(problem.space)
    cl: dict[str, Any]
    if classical is None:
        cl = measure_classical(problem, max_seconds=max_classical_seconds)
    elif isinstance(classical, Mapping):
        cl = dict(classical)
    else:
        t = check_float("classical", classical, minimum=0.0, open_minimum=True)
        cl = {"time_s": t, "measured": True, "method": "given", "states_per_s": problem.space.size / t, "N": problem.space.size}
    dh = _calls(problem, calls, seeds)
    out: dict[str, OracleEstimate] = {}
    for fam in fams:
        if fam == "arithmetic":
            out[fam] = _arith_estimate(problem, dh, model, precision, cl, best_two, reference)
        else:
            out[fam] = _circuit_estimate(problem, fam, dh, model, precision, cl, exact_table, max_table_qubits)
    notes = [TABLE_NOTE] if "table" in fams else []
    classical_json = {k: v for k, v in cl.items() if k != "result"}
    return ResourceEstimate(problem=problem.name, N=int(problem.space.size), levels=tuple(problem.space.levels),
                            index_qubits=layout.num_qubits, calls=dh, classical=classical_json, model=model.to_dict(),
                            oracles=out, notes=tuple(notes))


# ====================================================================== cost against N
def _prep_counts(levels: Sequence[int]) -> GateCounts:
    """The state preparation of a product layout with these levels, counted per register
    (each register's circuit transpiled once; registers run in parallel, so depths are maxima)."""
    from qiskit import QuantumCircuit
    from qiskit.circuit.library import UniformSuperpositionGate

    from .layout import bits_for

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


@dataclass(frozen=True)
class ScanPoint:
    """One grid size of :func:`cost_against_n`: seconds of the classical search and of each quantum run."""

    levels: int
    N: float
    classical_s: float
    quantum_s: dict[str, dict[str, float]]  # family -> {"to_find": s, "spent": s}
    word_bits: int | None = None


def _calls_at(N: float, ref: Mapping[str, Any], N_ref: float) -> dict[str, float]:
    """Dürr–Høyer's calls at ``N`` from a reference instance: to find ``~ sqrt(N)``, spent ``~`` the stopping
    rule, rounds ``~ log N`` (each scaled by its ratio at the reference)."""
    from .minimum_finding import dh_budget

    def budget(x: float) -> float:
        return 22.5 * math.sqrt(x) + 1.4 * math.log2(x) ** 2 if x > 1 else 0.0

    return {"mean_calls_to_find": float(ref["mean_calls_to_find"]) * math.sqrt(N / N_ref),
            "mean_calls_spent": float(ref["mean_calls_spent"]) * budget(N) / dh_budget(int(N_ref)),
            "mean_rounds": float(ref["mean_rounds"]) * math.log(N) / math.log(N_ref)}


def _ft_seconds(model: FaultTolerantModel, qubits: int, call: GateCounts, prep: GateCounts, inc: Mapping[str, float],
                calls: Mapping[str, float]) -> dict[str, float]:
    rounds = calls["mean_rounds"]
    arb = calls["mean_calls_spent"] * call.rz_arbitrary + rounds * prep.rz_arbitrary
    eps = model.synthesis_budget / arb if arb > 0 else 0.5
    from .ft_model import t_per_rotation_fit

    t_rot = t_per_rotation_fit(min(eps, 0.5))
    out = {}
    for key in ("to_find", "spent"):
        key_calls = calls["mean_calls_to_find" if key == "to_find" else "mean_calls_spent"]
        r = _run_counts(call, prep, key_calls, rounds, inc, t_rot)
        ft = model.run_time(logical_qubits=qubits, t_count=r["t_count"] - T_PER_TOFFOLI * r["toffolis"],
                            toffolis=r["toffolis"], nonclifford_depth=r["nonclifford_depth"], depth=r["depth"])
        out[key] = ft.wall_time_s
    return out


@functools.lru_cache(maxsize=32)
def _base_problem(preset: str) -> Problem:
    from ..problems.registry import get_problem

    return get_problem(preset)


def cost_against_n(preset: str, levels: Sequence[int], *, calls_ref: Mapping[str, Any], classical_rate: float,
                   families: Sequence[str] = ("table", "arithmetic"), model: FaultTolerantModel | None = None,
                   arith_ref: Mapping[str, Any] | None = None, max_table_states: float = 1e18) -> list[ScanPoint]:
    """Seconds of classical exhaustive search and of quantum runs on the preset's grid refined to ``levels``.

    Every variable takes ``L`` values for each ``L`` in ``levels`` (``N = L^D``). Classical:
    ``N / classical_rate`` (a rate measured on this machine). Quantum: the counts of each
    family at that grid (the table oracle generically, up to ``max_table_states``; the
    separable oracle exactly; the arithmetic model at the width ``arith_ref['word_bits'] +
    2 log2(L / L_ref)``: the gap between the best two states of a smooth minimum shrinks like
    the squared grid step) under ``model``, with Dürr–Høyer's calls scaled from ``calls_ref``
    (measured at the preset's N).
    """
    from ..problems.registry import get_problem

    model = FaultTolerantModel() if model is None else model
    base = _base_problem(preset)
    D = base.space.ndim
    N_ref = float(base.space.size)
    pts = []
    for L in levels:
        L = int(L)
        N = float(L) ** D
        q: dict[str, dict[str, float]] = {}
        wb = None
        calls = _calls_at(N, calls_ref, N_ref)
        for fam in families:
            if fam in ("table", "separable"):
                if fam == "table" and N > max_table_states:
                    continue
                p = get_problem(preset, levels=L)
                if fam == "separable" and p.separable_terms() is None:
                    continue
                cm = oracle_counts(p, fam, max_table_qubits=0)
                q[fam] = _ft_seconds(model, cm.qubits, cm.iterate(), cm.prep.counts, cm.iterate_increment(), calls)
            elif fam == "arithmetic" and arith_ref is not None:
                model_a = _arith_model(base)
                from .layout import bits_for

                n = D * bits_for(L)
                grow = max(0, math.ceil(2 * math.log2(L / float(arith_ref["levels"]))))
                w = int(arith_ref["word_bits"]) + grow
                f = int(arith_ref["fraction_bits"]) + grow
                wb = w
                tof, _, ws = model_a.toffolis(w, f, n)
                ar = ArithmeticOracle(family=model_a.family, word_bits=w, fraction_bits=f, integer_bits=w - f,
                                      index_qubits=n, workspace_qubits=ws, toffolis=tof, breakdown={}, precision={},
                                      construction="")
                prep = _prep_counts([L] * D)
                call, prep_c, _ = _arith_iterate(ar, prep, n)
                inc = {"depth": float(call.depth), "rotation": float(call.rotation_depth), "t": float(call.t_depth),
                       "toffoli": float(call.toffoli_depth)}
                q[fam] = _ft_seconds(model, n + max(ws, n - 2), call, prep_c, inc, calls)
        pts.append(ScanPoint(levels=L, N=N, classical_s=N / classical_rate, quantum_s=q, word_bits=wb))
    return pts


def crossover(preset: str, family: str, *, calls_ref: Mapping[str, Any], classical_rate: float,
              model: FaultTolerantModel | None = None, arith_ref: Mapping[str, Any] | None = None,
              key: str = "spent", max_N: float = 1e80) -> dict[str, Any]:
    """The smallest grid (``N = L^D``) on which the quantum run (``key``: ``spent`` or ``to_find``) of
    ``family`` takes less wall time than the classical exhaustive search, or why there is none.

    The table oracle has none by construction (:data:`TABLE_NOTE`; and its calls cost
    ``>= m 2^n >= m N`` rotations each). For the other families the grid is refined by
    factors of ``2^(1/2)`` in ``L`` up to ``max_N`` and the first crossing bisected on integer ``L``.
    """

    if family == "table":
        return {"family": family, "key": key, "N": None,
                "reason": "none: " + TABLE_NOTE + "; besides, each call costs at least m 2^n >= m N rotations, so the "
                          "run's cost grows like N^1.5 against the classical N"}
    base = _base_problem(preset)
    D = base.space.ndim
    L0 = max(2, int(round(base.space.size ** (1.0 / D))))

    def faster(L: int) -> tuple[bool, ScanPoint]:
        pt = cost_against_n(preset, [L], calls_ref=calls_ref, classical_rate=classical_rate, families=(family,),
                            model=model, arith_ref=arith_ref)[0]
        qs = pt.quantum_s.get(family)
        return (qs is not None and qs[key] < pt.classical_s), pt

    Lmax = max_N ** (1.0 / D)
    prev = L0
    ok, pt = faster(L0)
    if ok:
        return {"family": family, "key": key, "N": pt.N, "levels": L0, "quantum_s": pt.quantum_s[family][key],
                "classical_s": pt.classical_s, "reason": "already faster at the preset's grid"}
    k = 1
    while True:
        L = int(math.ceil(L0 * 2 ** (k / 2)))
        if L > Lmax:
            return {"family": family, "key": key, "N": None,
                    "reason": f"none up to N = {max_N:.0e}: the quantum run stays slower on every grid up to there"}
        ok, pt = faster(L)
        if ok:
            break
        prev, k = L, k + 1
    lo, hi = prev, L
    best = pt
    while hi - lo > 1 and hi > 1.02 * lo:
        mid = (lo + hi) // 2
        ok_m, pt_m = faster(mid)
        if ok_m:
            hi, best = mid, pt_m
        else:
            lo = mid
    return {"family": family, "key": key, "N": best.N, "levels": best.levels, "quantum_s": best.quantum_s[family][key],
            "classical_s": best.classical_s,
            "reason": "the quantum run's sqrt(N) polylog(N) wall time falls below the classical N / rate"}
