"""Backends for Dürr–Høyer: one small interface, gate-level or exact.

A backend answers one question per round: *prepare ``A G_y^r |0>`` and measure the
index register once* -- which code comes out?

* :class:`AerBackend` builds the real circuits (state preparation, threshold oracle,
  diffusion) and runs them on ``qiskit_aer.AerSimulator`` with one seeded shot. The
  Grover iterate is built once with a :class:`~qiskit.circuit.Parameter` threshold and
  transpiled once; each round binds the threshold (cached per threshold) and repeats it.
* :class:`QiskitBackend` runs the same circuits on any user-supplied Qiskit
  ``BackendV2`` or ``SamplerV2``.
* :class:`IdealBackend` samples the noiseless measurement distribution exactly: with
  ``t`` of the ``N`` valid codes marked, ``A G^r |0>`` measures a marked code with
  probability ``sin^2((2r + 1) theta)``, ``sin^2 theta = t/N``, uniformly among the marked
  (and uniformly among the unmarked otherwise) -- Grover's rotation in the plane of the
  marked and unmarked superpositions (Boyer, Brassard, Høyer, Tapp 1998). It makes the
  paper's full-size spaces (N = 2,825,761 and 85,562,001) searchable.

Every backend refuses up front, with the memory estimate, a circuit too large for its
simulation method.
"""

from __future__ import annotations

import math
import warnings
from collections import OrderedDict
from typing import Any

import numpy as np
from qiskit import transpile
from qiskit.circuit import (
    CircuitInstruction,
    ClassicalRegister,
    Parameter,
    ParameterExpression,
    QuantumCircuit,
)

from .._limits import CircuitTooLarge, memory_budget
from .._validation import ArgumentTypeError
from .aer_forms import DIAGONAL_MAX_QUBITS, diagonal_iterate
from .encoding import QuantizedCost
from .grover import BASIS_GATES, grover_iterate, resources, search_circuit, state_preparation

__all__ = ["QuantumBackend", "IdealBackend", "RankBackend", "AerBackend", "QiskitBackend", "statevector_bytes"]


def statevector_bytes(num_qubits: int) -> int:
    """Memory of a complex128 statevector on ``num_qubits`` qubits."""
    nbytes: int = 16 * 2**num_qubits
    return nbytes


class QuantumBackend:
    """Interface: ``sample(q_y, rotations, rng) -> state`` (a space index; -1 for an unused code);
    counts circuits and shots."""

    name = "backend"

    def __init__(self) -> None:
        self.circuits_run = 0
        self.shots = 0

    def sample(self, q_y: float, rotations: int, rng: np.random.Generator) -> int:
        raise NotImplementedError

    def info(self) -> dict[str, Any]:
        return {"backend": self.name}


class IdealBackend(QuantumBackend):
    """Exact noiseless statistics from the comparison values of the searched states.

    ``states[i]`` is a state and ``values[i]`` the value the oracle compares with the
    threshold (the quantized cost, or the exact cost in the limit of fine resolution).
    ``sample`` returns a state.
    """

    name = "ideal"

    def __init__(self, states: np.ndarray, values: np.ndarray):
        super().__init__()
        codes = np.asarray(states)
        values = np.asarray(values, dtype=float)
        if codes.shape != values.shape:
            raise ValueError("codes and values must have the same shape")
        order = np.argsort(values, kind="stable")
        self._codes = codes[order]
        self._sorted = values[order]
        self.N = int(codes.size)

    def marked_count(self, q_y: float) -> int:
        return int(np.searchsorted(self._sorted, q_y, side="left"))

    def success_probability(self, q_y: float, rotations: int) -> float:
        t = self.marked_count(q_y)
        if t == 0:
            return 0.0
        theta = math.asin(math.sqrt(t / self.N))
        return math.sin((2 * rotations + 1) * theta) ** 2

    def sample(self, q_y: float, rotations: int, rng: np.random.Generator) -> int:
        t = self.marked_count(q_y)
        self.circuits_run += 1
        self.shots += 1
        p = self.success_probability(q_y, rotations)
        if t > 0 and rng.random() < p:
            return int(self._codes[rng.integers(0, t)])
        if t == self.N:  # everything marked: p == 1 up to rounding
            return int(self._codes[rng.integers(0, t)])
        return int(self._codes[rng.integers(t, self.N)])


class RankBackend(QuantumBackend):
    """Exact noiseless statistics of a search space of ``N`` states with distinct costs.

    States are identified with their cost ranks ``0 .. N-1`` (rank 0 the minimum), so
    nothing is evaluated: Dürr–Høyer's oracle-call statistics depend only on ``N`` when
    costs are distinct. This is the ideal backend with ``values = arange(N)``, for spaces
    too large to hold every cost (``paper-H``: 1.05e10 states).
    """

    name = "ideal-rank-model"

    def __init__(self, N: int):
        super().__init__()
        self.N = int(N)
        if self.N < 1:
            raise ValueError(f"N: need at least one state, got {N}")

    def marked_count(self, q_y: float) -> int:
        return int(min(max(math.ceil(q_y), 0), self.N))

    def success_probability(self, q_y: float, rotations: int) -> float:
        t = self.marked_count(q_y)
        if t == 0:
            return 0.0
        return math.sin((2 * rotations + 1) * math.asin(math.sqrt(t / self.N))) ** 2

    def sample(self, q_y: float, rotations: int, rng: np.random.Generator) -> int:
        t = self.marked_count(q_y)
        self.circuits_run += 1
        self.shots += 1
        if t > 0 and (t == self.N or rng.random() < self.success_probability(q_y, rotations)):
            return int(rng.integers(0, t))
        return int(rng.integers(t, self.N))


class _CircuitBackend(QuantumBackend):
    """Shared circuit construction for gate-level backends."""

    #: qubit limit for statevector simulation; beyond it the memory estimate decides
    def __init__(self, cost: QuantizedCost, max_memory_bytes: int | None = None):
        super().__init__()
        self.cost = cost
        nq = cost.layout.num_qubits + cost.value_bits
        need = statevector_bytes(nq)
        limit = max_memory_bytes if max_memory_bytes is not None else memory_budget()
        if need > limit:
            raise CircuitTooLarge(
                f"circuit needs {nq} qubits ({cost.layout.num_qubits} index + {cost.value_bits} value): a statevector of "
                f"{need / 2**30:.3g} GiB, over the {limit / 2**30:.3g} GiB allowed; use backend='ideal', "
                "a smaller instance (levels=...), or fewer value bits (resolution=...)"
            )
        self.num_qubits = nq
        self.y = Parameter("y")
        self.prep = state_preparation(cost.layout)
        self.iterate = grover_iterate(cost, self.y, self.prep)
        self._bound: dict[float, QuantumCircuit] = {}

    def _transpiled(self) -> tuple[QuantumCircuit, QuantumCircuit]:
        raise NotImplementedError

    def circuit(self, q_y: float, rotations: int) -> QuantumCircuit:
        """The transpiled search circuit ``measure(G_y^r A |0>)`` (iterate reused per threshold)."""
        prep_t, it_t = self._transpiled()
        key = float(q_y)
        if key not in self._bound:
            if len(self._bound) > 64:
                self._bound.clear()
            self._bound[key] = it_t.assign_parameters({it_t.parameters[0]: q_y}) if it_t.parameters else it_t
        G = self._bound[key]
        n = self.cost.layout.num_qubits
        meas = ClassicalRegister(n, "meas")
        qc = QuantumCircuit(*G.qregs, meas)
        qc.compose(prep_t, qc.qubits[:n], inplace=True)
        for _ in range(rotations):
            qc.compose(G, qc.qubits, inplace=True)
        qc.measure(qc.qubits[:n], meas)
        return qc

    def _state(self, code: int) -> int:
        """The measured code's state (-1 for an unused code, which a noiseless run never yields)."""
        return int(self.cost.layout.state_of_code(np.array([code]))[0])

    def iterate_resources(self) -> dict[str, Any]:
        return resources(self.iterate.assign_parameters({self.y: self.cost.q_lo})).to_dict()

    def info(self) -> dict[str, Any]:
        return {"backend": self.name, "qubits": self.num_qubits, "index_qubits": self.cost.layout.num_qubits,
                "value_qubits": self.cost.value_bits}


#: Aer's OpenMP threads by circuit size, measured on the 2-core machine here
#: (benchmarks/bench_grover_optimizer.py, section E): below this many qubits one thread is
#: faster (OpenMP start-up dominates, and on a loaded machine threads slow Aer several-fold)
AER_PARALLEL_MIN_QUBITS = 20


GPU_MISSING = "device gpu: needs an NVIDIA GPU and the qiskit-aer-gpu package (pip install qiskit-aer-gpu)"


def aer_device(device: str | None) -> str:
    """Aer's device name for ``device`` (``cpu``/``gpu``, any case; None: CPU); a GPU that is
    missing (no NVIDIA GPU, or no ``qiskit-aer-gpu``) raises a one-line ``ValueError``."""
    d = "cpu" if device is None else str(device).lower()
    if d not in ("cpu", "gpu"):
        raise ValueError(f"device: expected 'cpu' or 'gpu', got {device!r}")
    if d == "gpu":
        from qiskit_aer import AerSimulator

        if "GPU" not in AerSimulator().available_devices():
            raise ValueError(GPU_MISSING)
    return d.upper()


class AerBackend(_CircuitBackend):
    """Gate-level circuits on ``AerSimulator``; a round is one shot of ``A G_y^r |0>``.

    **How a round is computed** (``reuse=True``, the default): for each threshold the
    states ``A G_y^r |0>``, ``r = 0, 1, ...``, are computed by Aer from the circuit, one
    iterate after the other, each simulated at most once per threshold; after each,
    Aer's ``save_probabilities`` records the index register's distribution, and a round
    with ``r`` rotations draws its one shot from the distribution of exactly that state
    (with the run's ``rng``). The last state is kept so that a larger ``r`` extends it
    (Aer's ``set_statevector`` / ``set_density_matrix``); thresholds recently seen keep
    their distributions (across the seeds of :func:`~qtraj.quantum.dh_statistics` too).
    ``reuse=False`` builds and runs ``measure(G^r A|0>)`` with one seeded shot every round
    (the reference path; slower).

    **What the iterate is**: ``form="diagonal"`` (default) hands Aer the oracle's phase
    block as one diagonal (:mod:`qtraj.quantum.aer_forms`; the same unitary as the
    gate-level iterate, tested on every basis state); ``form="gates"`` runs the gate-level
    iterate transpiled for Aer. With a ``noise_model`` the form is ``gates`` (the noise
    acts on the transpiled gates, ``cx, rz, sx, x``) and the method ``density_matrix``,
    which keeps the reuse exact (the noisy state after ``r`` iterates is a deterministic
    density matrix).

    ``max_parallel_threads``: Aer's OpenMP threads (default 1 below
    :data:`AER_PARALLEL_MIN_QUBITS` qubits, else Aer's own choice). ``device``: ``"CPU"``
    or ``"GPU"`` (Aer's ``device``; see :func:`aer_device`).
    """

    name = "aer"

    def __init__(self, cost: QuantizedCost, method: str | None = None, max_memory_bytes: int | None = None, *,
                 form: str = "diagonal", reuse: bool = True, noise_model: Any = None,
                 max_parallel_threads: int | None = None, cache_bytes: int = 2**28, device: str = "CPU",
                 **options: Any):
        self.device = aer_device(device)
        if form not in ("diagonal", "gates"):
            raise ValueError(f"form: expected 'diagonal' or 'gates', got {form!r}")
        noisy = noise_model is not None
        if method is None:
            method = "density_matrix" if noisy else "statevector"
        if method not in ("statevector", "density_matrix"):
            raise ValueError(f"method: expected 'statevector' or 'density_matrix', got {method!r}")
        nq = cost.layout.num_qubits + cost.value_bits
        if method == "density_matrix":  # 4^nq complex entries
            limit = max_memory_bytes if max_memory_bytes is not None else memory_budget()
            if 16 * 4**nq > limit:
                raise CircuitTooLarge(
                    f"a density matrix on {nq} qubits needs {16 * 4**nq / 2**30:.3g} GiB, over the "
                    f"{limit / 2**30:.3g} GiB allowed; noisy runs need a smaller instance (levels=...) "
                    "or fewer value bits (resolution=...)")
        super().__init__(cost, max_memory_bytes)
        from qiskit_aer import AerSimulator

        if form == "diagonal" and (noisy or nq > DIAGONAL_MAX_QUBITS):
            form = "gates"
        self.form = form
        self.reuse = bool(reuse)
        self.method = method
        self.noise_model = noise_model
        width = 2 * nq if method == "density_matrix" else nq  # a density matrix is a 2 nq-qubit vector
        threads = max_parallel_threads if max_parallel_threads is not None else (1 if width < AER_PARALLEL_MIN_QUBITS else 0)
        self.sim = AerSimulator(method=method, noise_model=noise_model, max_parallel_threads=threads,
                                device=self.device, **options)
        self._t: tuple[QuantumCircuit, QuantumCircuit] | None = None
        self._cache: OrderedDict[float, _ThresholdStates] = OrderedDict()
        self._cache_bytes = int(cache_bytes)
        #: iterates Aer simulated (each at most once per threshold with ``reuse``) and Aer executions
        self.iterates_simulated = 0
        self.aer_runs = 0

    def _transpiled(self) -> tuple[QuantumCircuit, QuantumCircuit]:
        if self._t is None:
            it = diagonal_iterate(self.cost, self.y, self.prep) if self.form == "diagonal" else self.iterate
            self._t = (
                transpile(self.prep, self.sim, optimization_level=1, seed_transpiler=0),
                transpile(it, self.sim, optimization_level=1 if self.form == "gates" else 0, seed_transpiler=0),
            )
        return self._t

    def _bound_ops(self, q_y: float) -> list[CircuitInstruction]:
        """The transpiled iterate's instructions with the threshold bound: only the few
        parametrized gates are copied, every other operation (the diagonal's 2^k phases
        included) is shared, so binding and appending cost no copy of the circuit."""
        _, it_t = self._transpiled()
        ops = []
        for ci in it_t.data:
            op = ci.operation
            if getattr(op, "is_parameterized", lambda: False)():
                op = op.copy()
                op.params = [float(v.assign(self.y, q_y)) if isinstance(v, ParameterExpression) else v for v in op.params]
            ops.append(ci if op is ci.operation else ci.replace(operation=op))
        return ops

    def probabilities(self, q_y: float, rotations: int) -> np.ndarray:
        """The index register's distribution after ``A G_y^r |0>``, as Aer computes it
        (length ``2^n``, code order; extends the threshold's cached states as needed)."""
        key = float(q_y)
        st = self._cache.get(key)
        if st is None:
            st = _ThresholdStates()
            self._cache[key] = st
            self._evict()
        else:
            self._cache.move_to_end(key)
        if rotations >= len(st.probs):
            self._extend(st, q_y, rotations)
        return st.probs[rotations]

    def _evict(self) -> None:
        while len(self._cache) > 1 and sum(s.nbytes() for s in self._cache.values()) > self._cache_bytes:
            self._cache.popitem(last=False)

    def _extend(self, st: _ThresholdStates, q_y: float, rotations: int) -> None:
        from qiskit_aer.library import SetStatevector

        prep_t, it_t = self._transpiled()
        ops = self._bound_ops(q_y)
        n = self.cost.layout.num_qubits
        qc = QuantumCircuit(*it_t.qregs)
        index = list(range(n))
        if st.state is None:
            qc.compose(prep_t, qc.qubits[:n], inplace=True)
            qc.save_probabilities(index, label="p0")
            first = 1
        else:
            qc.append(_set_density_matrix(st.state) if self.method == "density_matrix" else SetStatevector(st.state),
                      qc.qubits)
            first = len(st.probs)
        for k in range(first, rotations + 1):
            for ci in ops:  # the fast path: operations and qubits are already valid for this circuit
                qc._append(ci)
            qc.save_probabilities(index, label=f"p{k}")
        if self.method == "density_matrix":
            qc.save_density_matrix(label="state")
        else:
            qc.save_statevector(label="state")
        data = self.sim.run(qc, shots=1).result().data(0)
        start = 0 if st.state is None else first
        for k in range(start, rotations + 1):
            p = np.asarray(data[f"p{k}"], dtype=float)
            st.probs.append(p / p.sum())
        st.state = np.asarray(data["state"])
        self.iterates_simulated += rotations + 1 - first
        self.aer_runs += 1

    def sample(self, q_y: float, rotations: int, rng: np.random.Generator) -> int:
        """One shot of ``A G_y^r |0>``; ``circuits_run`` and ``shots`` count rounds (one circuit
        and one shot each, as on a device), ``aer_runs`` the simulator's executions."""
        self.shots += 1
        self.circuits_run += 1
        if not self.reuse:
            qc = self.circuit(q_y, rotations)
            seed = int(rng.integers(0, 2**31 - 1))
            res = self.sim.run(qc, shots=1, seed_simulator=seed).result()
            self.aer_runs += 1
            self.iterates_simulated += rotations
            (bits,) = res.get_counts().keys()
            return self._state(int(bits.replace(" ", ""), 2))
        p = self.probabilities(q_y, rotations)
        code = int(rng.choice(p.size, p=p))
        return self._state(code)

    def info(self) -> dict[str, Any]:
        return {**super().info(), "aer_form": self.form, "aer_method": self.method, "reuse": self.reuse,
                "iterates_simulated": self.iterates_simulated, "aer_runs": self.aer_runs, "noisy": self.noise_model is not None}


def _set_density_matrix(rho: np.ndarray) -> Any:
    """Aer's ``set_density_matrix`` for a state Aer itself produced. Aer's constructor checks
    that the matrix is positive semidefinite by a full eigendecomposition (minutes at 12
    qubits); a density matrix that Aer returned one step earlier needs no such check."""
    from qiskit.circuit import Instruction
    from qiskit_aer.library import SetDensityMatrix

    inst = SetDensityMatrix.__new__(SetDensityMatrix)
    Instruction.__init__(inst, "set_density_matrix", int(round(math.log2(rho.shape[0]))), 0, [rho])
    return inst


class _ThresholdStates:
    """Per threshold: the index distributions after ``r = 0, 1, ..`` iterates and the last state."""

    __slots__ = ("probs", "state")

    def __init__(self) -> None:
        self.probs: list[np.ndarray] = []
        self.state: np.ndarray | None = None

    def nbytes(self) -> int:
        return sum(p.nbytes for p in self.probs) + (0 if self.state is None else self.state.nbytes)


class QiskitBackend(_CircuitBackend):
    """The same circuits on any Qiskit ``BackendV2`` or ``BaseSamplerV2`` (primitives).

    Circuits are compiled by ``pass_manager`` (default:
    ``generate_preset_pass_manager(optimization_level=1, backend=...)`` for a backend, so the
    circuits are ISA circuits of its ``Target`` (basis, coupling map, routing); for a sampler,
    the basis ``cx, rz, sx, x`` with no coupling map). On a target with a coupling map the
    whole search circuit ``measure(G^r A|0>)`` is compiled once per ``r`` (routing permutes
    qubits, so separately compiled blocks cannot be chained) and the threshold bound per
    round; without one, the compiled iterate is chained ``r`` times. Every round is one
    circuit and one shot. Seeds: a backend whose options have ``seed_simulator`` gets a seed
    drawn from the run's ``rng`` every round; a ``StatevectorSampler`` or Aer ``SamplerV2``
    is copied with such a seed (their seeds cannot be changed in place); other samplers run
    as they are (their runs are reproducible only if they are seeded themselves).
    """

    def __init__(self, cost: QuantizedCost, target: Any, max_memory_bytes: int | None = None, *,
                 pass_manager: Any = None):
        from qiskit.primitives import BaseSamplerV2
        from qiskit.providers import BackendV2
        from qiskit.transpiler import generate_preset_pass_manager

        if isinstance(target, BaseSamplerV2):
            self.kind = "sampler"
        elif isinstance(target, BackendV2):
            self.kind = "backend"
        else:
            raise ArgumentTypeError(
                f"backend: expected 'aer', 'ideal', 'auto', a qiskit BackendV2 or a BaseSamplerV2, got {type(target).__name__}")
        super().__init__(cost, max_memory_bytes=max_memory_bytes if max_memory_bytes is not None else 2**62)
        self.target = target
        self.name = str(getattr(target, "name", None) or type(target).__name__)
        if pass_manager is None:
            if self.kind == "backend":
                pass_manager = generate_preset_pass_manager(optimization_level=1, backend=target, seed_transpiler=0)
            else:
                pass_manager = generate_preset_pass_manager(optimization_level=1, basis_gates=list(BASIS_GATES),
                                                            seed_transpiler=0)
            coupled = self.kind == "backend" and target.target.build_coupling_map() is not None
        else:
            coupled = True  # a user's pass manager may route: compile whole circuits
        self.pass_manager = pass_manager
        self.routed = bool(coupled)
        self._t: tuple[QuantumCircuit, QuantumCircuit] | None = None
        self._per_r: dict[int, QuantumCircuit] = {}
        self._seeds_backend = self.kind == "backend" and hasattr(getattr(target, "options", None), "seed_simulator")

    def _transpiled(self) -> tuple[QuantumCircuit, QuantumCircuit]:
        if self._t is None:
            self._t = (self.pass_manager.run(self.prep), self.pass_manager.run(self.iterate))
        return self._t

    def circuit(self, q_y: float, rotations: int) -> QuantumCircuit:
        """The compiled search circuit ``measure(G_y^r A |0>)`` (see the class docstring)."""
        if not self.routed:
            return super().circuit(q_y, rotations)
        if rotations not in self._per_r:
            if len(self._per_r) > 64:
                self._per_r.clear()
            self._per_r[rotations] = self.pass_manager.run(
                search_circuit(self.cost, self.y, rotations, self.prep, self.iterate))
        qc = self._per_r[rotations]
        return qc.assign_parameters({self.y: q_y}) if qc.parameters else qc

    def _sampler(self, rng: np.random.Generator) -> Any:
        from qiskit.primitives import StatevectorSampler
        from qiskit_aer.primitives import SamplerV2 as AerSamplerV2

        s = self.target
        seed = int(rng.integers(0, 2**31 - 1))
        if type(s) is StatevectorSampler:
            return StatevectorSampler(default_shots=s.default_shots, seed=seed)
        if type(s) is AerSamplerV2:
            return AerSamplerV2(default_shots=s.default_shots, seed=seed, options=s.options.__dict__)
        return s

    def sample(self, q_y: float, rotations: int, rng: np.random.Generator) -> int:
        qc = self.circuit(q_y, rotations)
        self.circuits_run += 1
        self.shots += 1
        if self.kind == "sampler":
            res = self._sampler(rng).run([qc], shots=1).result()[0]
            bits = res.data.meas.get_bitstrings()[0]
            return self._state(int(bits, 2))
        opts = {"seed_simulator": int(rng.integers(0, 2**31 - 1))} if self._seeds_backend else {}
        with warnings.catch_warnings():  # GenericBackendV2 without calibration: Aer's note that it adds no T1/T2 noise
            warnings.filterwarnings("ignore", message=".*has no QubitProperties.*", category=UserWarning)
            counts = self.target.run(qc, shots=1, **opts).result().get_counts()
        (bits,) = counts.keys()
        return self._state(int(bits.replace(" ", ""), 2))

    def iterate_resources(self) -> dict[str, Any]:
        """The iterate's resources; on a backend, after compiling (and routing) to its target."""
        if self.kind != "backend":
            return super().iterate_resources()
        it = self.pass_manager.run(self.iterate.assign_parameters({self.y: self.cost.q_lo}))
        two = sum(1 for ci in it.data if len(ci.qubits) == 2)
        ops = {str(k): int(v) for k, v in it.count_ops().items()}
        return {"qubits": int(it.num_qubits), "depth": int(it.depth()), "two_qubit_gates": two,
                "one_qubit_gates": sum(1 for ci in it.data if len(ci.qubits) == 1 and ci.operation.name != "barrier"),
                "ops": ops, "target": self.name}


