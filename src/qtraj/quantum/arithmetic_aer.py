"""Dürr–Høyer's rounds with the arithmetic oracle on Aer: statevector, or matrix product state.

:class:`ArithmeticAerBackend` answers the sampler question of :mod:`qtraj.quantum.samplers`
(``sample(t, r, rng)``: one shot of ``A G^r |0>`` with threshold ``t``) for the gate-level
:class:`~qtraj.quantum.arithmetic.ArithmeticIterateGate`. The iterate is transpiled once
for every round: the threshold is the ``thr`` register, loaded by X gates after ``A`` in
each round's circuit.

**Simulation methods.** The circuit is wide (index, cost word, workspace, threshold and the
comparison's ancillas: about 30 qubits for two small variables, 100+ for the paper's
brachistochrone), but between gates its state is a superposition of at most ``N`` basis
states (one branch per index state: every gate is a permutation, the diffusion acts on
the index register only). Aer's ``matrix_product_state`` method therefore holds it with bond
dimension at most ``N``, however many qubits the arithmetic uses; ``statevector`` needs
``2^qubits`` amplitudes. ``method=None`` (auto) takes the statevector up to
:data:`STATEVECTOR_MAX_QUBITS` qubits (and the memory budget), MPS beyond. MPS runs are
exact: no bond dimension cap and Aer's truncation threshold at its floor (Schmidt values
below 1e-16 dropped, rounding noise only).

**Reuse.** As :class:`~qtraj.quantum.samplers.AerBackend` does for the table oracle: per
threshold the states ``A G^r |0>``, ``r = 0, 1, ...``, are computed one iterate after the
other, each at most once; ``save_probabilities`` records the index register's distribution
after each, and the last state is kept (``save_matrix_product_state`` /
``set_matrix_product_state``, or the statevector) so that a larger ``r`` extends it.

**Qubit order.** Aer's MPS keeps the qubits on a chain in circuit order and swaps distant
qubits together for each gate, so the order is part of the cost. ``order="natural"``
(default) keeps the gate's order: index registers, then the family's registers as its circuit
lays them out (a family that places each register beside the ones it talks to is simulated
faster), then the threshold and the comparison's ancillas. ``"spectral"`` (the Fiedler vector
of the interaction graph) and ``"centre"`` (each qubit at the mean position of its gates,
:func:`~qtraj.quantum.arithmetic.chain_order`) were slower on every instance measured here
(``benchmarks/bench_arithmetic_mps.py``: 16 states 0.27 against 0.15 CPU s per iterate,
64 states about four times slower): they cut registers apart, which lengthens the carry
chains of the adders. The order changes only which simulator qubit holds which logical
qubit; the circuit is the same.
"""

from __future__ import annotations

import math
import time
from collections import OrderedDict
from typing import Any

import numpy as np
from qiskit import transpile
from qiskit.circuit import QuantumCircuit

from .._limits import CircuitTooLarge, memory_budget
from ..reversible.cost import ReversibleCost
from .arithmetic import ArithmeticIterateGate, chain_order, load_threshold, product_layout_of
from .grover import resources, state_preparation
from .layout import IndexLayout
from .samplers import QuantumBackend, aer_device, statevector_bytes

__all__ = ["ArithmeticRounds", "ArithmeticAerBackend", "STATEVECTOR_MAX_QUBITS", "AER_METHODS", "MPS_DEFAULT_OPTIONS"]

#: the widest arithmetic circuit ``aer_method=None`` simulates as a statevector; wider ones go
#: to matrix_product_state. At 20+ qubits a statevector pass per gate (16 MiB+) costs more
#: than the MPS's gates on at most N branches for the instances measured here
#: (``benchmarks/bench_arithmetic_mps.py``).
STATEVECTOR_MAX_QUBITS = 20

AER_METHODS = ("statevector", "matrix_product_state")

#: Aer's MPS options qtraj sets (exact simulation; see the module docstring)
MPS_DEFAULT_OPTIONS: dict[str, Any] = {
    "matrix_product_state_max_bond_dimension": None,
    "matrix_product_state_truncation_threshold": 1e-16,
    "mps_sample_measure_algorithm": "mps_apply_measure",
    "mps_log_data": False,
    "mps_omp_threads": 1,
}

_ORDERS = ("spectral", "centre", "natural")


class ArithmeticRounds(QuantumBackend):
    """What every simulator of the arithmetic oracle's rounds shares: the threshold register's
    integer for a comparison value, and one shot drawn from :meth:`probabilities` (which the
    simulator defines, with ``layout`` and ``lay``, the oracle's :class:`ArithmeticLayout`)."""

    layout: Any
    lay: Any

    def probabilities(self, t: int, rotations: int) -> np.ndarray:
        raise NotImplementedError

    def threshold_of(self, q_y: float) -> int:
        """The integer loaded into ``thr`` for the comparison value ``q_y`` (``inf``: ``2^w``, every valid state)."""
        if not math.isfinite(q_y):
            return int(2**self.lay.word_bits)
        return int(q_y)

    def sample(self, q_y: float, rotations: int, rng: np.random.Generator) -> int:
        """One shot of ``A G^r |0>`` with threshold ``t`` (:meth:`threshold_of`): a state of the space."""
        self.shots += 1
        self.circuits_run += 1
        p = self.probabilities(self.threshold_of(q_y), rotations)
        code = int(rng.choice(p.size, p=p))
        # p is over the index qubits in the order given (qubit i of the index register = bit i)
        return int(self.layout.state_of_code(np.array([code]))[0])


class ArithmeticAerBackend(ArithmeticRounds):
    """Rounds of Dürr–Høyer on Aer with the arithmetic oracle (see the module docstring).

    ``rc``: the family's :class:`~qtraj.reversible.ReversibleCost`; ``layout``: the product
    layout of the whole space (its registers match ``rc``'s index bits). ``method``:
    ``statevector``, ``matrix_product_state`` or ``None`` (auto). ``order``: ``chain`` or
    ``natural``. ``max_parallel_threads``: Aer's threads (0: Aer's choice). ``mps_options``:
    further Aer MPS options (``mps_swap_direction``, ``mps_omp_threads``, ...), over
    :data:`MPS_DEFAULT_OPTIONS`.
    """

    name = "aer"

    def __init__(self, rc: ReversibleCost, layout: IndexLayout, method: str | None = None, *,
                 max_memory_bytes: int | None = None, order: str = "natural", max_parallel_threads: int = 0,
                 mps_options: dict[str, Any] | None = None, device: str = "CPU", cache_bytes: int = 2**28):
        super().__init__()
        if method is not None and method not in AER_METHODS:
            raise ValueError(f"aer_method: expected one of {', '.join(AER_METHODS)} (or None: automatic), got {method!r}")
        if order not in _ORDERS:
            raise ValueError(f"order: expected one of {', '.join(_ORDERS)}, got {order!r}")
        self.device = aer_device(device)
        self.rc = rc
        self.layout = product_layout_of(rc, layout)
        t0 = time.perf_counter()
        self.gate = ArithmeticIterateGate(rc, self.layout)
        self.lay = self.gate.oracle.arith_layout
        nq = self.lay.num_qubits
        limit = max_memory_bytes if max_memory_bytes is not None else memory_budget()
        sv_fits = statevector_bytes(nq) <= limit
        auto = method is None
        if method is None:
            method = "statevector" if nq <= STATEVECTOR_MAX_QUBITS and sv_fits else "matrix_product_state"
        if method == "statevector" and not sv_fits:
            raise CircuitTooLarge(
                f"the arithmetic circuit has {nq} qubits: a statevector of {statevector_bytes(nq) / 2**30:.3g} GiB, over "
                f"the {limit / 2**30:.3g} GiB allowed; use aer_method='matrix_product_state'")
        if self.device == "GPU" and method == "matrix_product_state":
            raise ValueError("device gpu: Aer's matrix_product_state method runs on the CPU only; use device='cpu'")
        self.method = method
        self.method_auto = auto
        self.num_qubits = nq
        self.order_kind = order
        from qiskit_aer import AerSimulator

        opts: dict[str, Any] = {}
        if method == "matrix_product_state":
            opts.update(MPS_DEFAULT_OPTIONS)
            opts.update(mps_options or {})
        elif mps_options:
            raise ValueError("mps_options: apply to aer_method='matrix_product_state' only")
        self.sim = AerSimulator(method=method, max_parallel_threads=max_parallel_threads, device=self.device, **opts)
        self.mps_options = {k: v for k, v in opts.items()}
        # the iterate once, unrolled to Aer's gates; then laid out on the simulator's chain
        flat = _flat_iterate(self.gate)
        self.order = chain_order(flat, order) if order != "natural" else list(range(nq))
        self._pos = [0] * nq  # logical qubit -> simulator qubit
        for chain_pos, q in enumerate(self.order):
            self._pos[q] = chain_pos
        self._iterate = QuantumCircuit(nq)
        self._iterate.compose(flat, [self._pos[i] for i in range(nq)], inplace=True)
        self._after_compute = int(flat.metadata["after_compute"])
        self.max_bond_after_compute: int | None = None  # measured on the first iterate simulated
        self._start = QuantumCircuit(nq)
        n = self.lay.num_index_qubits
        prep = transpile(state_preparation(self.layout), basis_gates=["x", "cx", "h", "ry", "rz", "u", "p", "sx"],
                         optimization_level=1, seed_transpiler=0)
        self._start.compose(prep, [self._pos[i] for i in range(n)], inplace=True)
        self._index_sim = [self._pos[i] for i in range(n)]
        self.build_time_s = time.perf_counter() - t0
        self._cache: OrderedDict[int, _States] = OrderedDict()
        self._cache_bytes = int(cache_bytes)
        self.iterates_simulated = 0
        self.aer_runs = 0
        self.simulate_time_s = 0.0
        self.simulate_cpu_s = 0.0  # CPU seconds of this process (Aer's threads included): the honest figure on a shared machine
        self.max_bond_dimension = 0
        self.iterate_gates = int(sum(1 for ci in self._iterate.data))

    # -- the rounds
    def probabilities(self, t: int, rotations: int) -> np.ndarray:
        st = self._cache.get(t)
        if st is None:
            st = _States()
            self._cache[t] = st
            while len(self._cache) > 1 and sum(s.nbytes() for s in self._cache.values()) > self._cache_bytes:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(t)
        if rotations >= len(st.probs):
            self._extend(st, t, rotations)
        return st.probs[rotations]

    def _extend(self, st: _States, t: int, rotations: int) -> None:
        nq = self.num_qubits
        qc = QuantumCircuit(nq)
        mps = self.method == "matrix_product_state"
        if st.state is None:
            qc.compose(self._start, inplace=True)
            load_threshold(qc, self.lay, t, [qc.qubits[self._pos[i]] for i in range(nq)])
            qc.save_probabilities(self._index_sim, label="p0")
            first = 1
        else:
            if mps:
                qc.set_matrix_product_state(st.state)
            else:
                qc.set_statevector(st.state)
            first = len(st.probs)
        probe = mps and self.max_bond_after_compute is None
        for k in range(first, rotations + 1):
            if probe and k == first:  # the bond dimension where the cost is computed (the widest point)
                for ci in self._iterate.data[:self._after_compute]:
                    qc._append(ci)
                qc.save_matrix_product_state(label="after_compute")
                for ci in self._iterate.data[self._after_compute:]:
                    qc._append(ci)
            else:
                qc.compose(self._iterate, inplace=True)
            qc.save_probabilities(self._index_sim, label=f"p{k}")
        if mps:
            qc.save_matrix_product_state(label="state")
        else:
            qc.save_statevector(label="state")
        t0, c0 = time.perf_counter(), time.process_time()
        data = self.sim.run(qc, shots=1).result().data(0)
        self.simulate_time_s += time.perf_counter() - t0
        self.simulate_cpu_s += time.process_time() - c0
        for k in range(0 if st.state is None else first, rotations + 1):
            p = np.asarray(data[f"p{k}"], dtype=float)
            st.probs.append(p / p.sum())
        state = data["state"]
        if mps and "after_compute" in data:
            self.max_bond_after_compute = max((len(v) for v in data["after_compute"][1]), default=1)
        if mps:
            self.max_bond_dimension = max(self.max_bond_dimension, max((len(v) for v in state[1]), default=1))
            st.state = state
        else:
            st.state = np.asarray(state)
        self.iterates_simulated += rotations + 1 - first
        self.aer_runs += 1

    def iterate_resources(self) -> dict[str, Any]:
        logical = QuantumCircuit(self.num_qubits)
        logical.append(self.gate, logical.qubits)
        return resources(logical, basis=("x", "cx", "ccx", "cz", "h", "rz", "sx")).to_dict()

    def info(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "backend": self.name, "aer_method": self.method, "aer_method_auto": self.method_auto,
            "qubits": self.num_qubits, "index_qubits": self.lay.num_index_qubits,
            "cost_word_bits": self.lay.word_bits, "threshold_qubits": len(self.lay.threshold),
            "qubit_order": self.order_kind, "iterate_gates": self.iterate_gates,
            "iterates_simulated": self.iterates_simulated, "aer_runs": self.aer_runs,
            "build_time_s": self.build_time_s, "simulate_time_s": self.simulate_time_s,
            "simulate_cpu_s": self.simulate_cpu_s,
            "seconds_per_iterate": self.simulate_time_s / self.iterates_simulated if self.iterates_simulated else None,
        }
        if self.method == "matrix_product_state":
            out["max_bond_dimension"] = self.max_bond_dimension
            out["max_bond_dimension_after_compute"] = self.max_bond_after_compute
            out["bond_dimension_note"] = ("max_bond_dimension: the largest bond of the states saved after whole "
                                          "iterates; after_compute: inside the first iterate, once U has computed the "
                                          "cost (at most N either way)")
            out["mps_options"] = {k: v for k, v in self.mps_options.items() if v is not None}
        return out


_AER_BASIS = ("x", "cx", "ccx", "cz", "h", "z", "ry", "rz", "sx", "u", "p")


def _flat_iterate(gate: ArithmeticIterateGate) -> QuantumCircuit:
    """The iterate flattened to Aer's gates (:func:`~qtraj.quantum.arithmetic.flat_oracle` with the diffusion)."""
    from .arithmetic import flat_oracle

    return flat_oracle(gate.oracle, _AER_BASIS, diffusion_layout=gate.layout)


class _States:
    __slots__ = ("probs", "state")

    def __init__(self) -> None:
        self.probs: list[np.ndarray] = []
        self.state: Any = None

    def nbytes(self) -> int:
        n = sum(p.nbytes for p in self.probs)
        if isinstance(self.state, np.ndarray):
            n += self.state.nbytes
        elif self.state is not None:
            n += sum(a.nbytes + b.nbytes for a, b in self.state[0]) + sum(np.asarray(v).nbytes for v in self.state[1])
        return n
