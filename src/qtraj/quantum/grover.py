"""State preparation, diffusion, Grover iterate and search circuits; resource counts.

Sources: Grover, *A fast quantum mechanical algorithm for database search* (1996);
Boyer, Brassard, Høyer, Tapp, *Tight bounds on quantum searching* (1998); the paper's
Section 5 and Eq. (5.3).

The diffusion and the iterate are Qiskit gates (:class:`DiffusionGate`,
:class:`GroverIterateGate`, with :class:`~qtraj.quantum.oracles.ThresholdOracleGate`),
defined on first use like the gates of :mod:`qiskit.circuit.library`, so ``control``,
``inverse``, ``power`` and ``to_gate`` work; :func:`diffusion` and :func:`grover_iterate`
return circuits holding one gate on the named registers. The iterate equals
``qiskit.circuit.library.grover_operator(oracle, A, reflection_qubits=index qubits)``
as an operator, global phase included.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from qiskit import transpile
from qiskit.circuit import (
    ClassicalRegister,
    Gate,
    Parameter,
    ParameterExpression,
    QuantumCircuit,
    QuantumRegister,
)
from qiskit.circuit.library import MCPhaseGate, UniformSuperpositionGate

from .encoding import QuantizedCost
from .layout import IndexLayout
from .oracles import ThresholdOracleGate, _check_threshold, _identity_gate

#: the fixed basis in which resources are counted and QASM is exported
BASIS_GATES = ("cx", "rz", "sx", "x")


def _index_registers(layout: IndexLayout) -> list[QuantumRegister]:
    return [QuantumRegister(r.size, r.name) for r in layout.registers if r.size > 0]


def state_preparation(layout: IndexLayout) -> QuantumCircuit:
    """``A|0> = N^{-1/2} sum over the N valid codes |x>``; unused codes get amplitude 0.

    One :class:`~qiskit.circuit.library.UniformSuperpositionGate` per register (Hadamards
    where the register's levels are a power of two).
    """
    regs = _index_registers(layout)
    qc = QuantumCircuit(*regs, name="A")
    it = iter(regs)
    for r in layout.registers:
        if r.size == 0:
            continue
        qr = next(it)
        if r.levels == 2**r.size:
            qc.h(qr)
        else:
            qc.append(UniformSuperpositionGate(r.levels, r.size), qr)
    return qc


def _prep_gate(prep: QuantumCircuit | Gate) -> Any:
    """The state preparation as a gate labelled ``A``."""
    if isinstance(prep, QuantumCircuit):
        return prep.to_gate(label="A")
    return prep


class DiffusionGate(Gate):  # type: ignore[misc]  # qiskit ships no type information
    r"""The diffusion ``D = 2|psi><psi| - I``, ``|psi> = A|0>``, on the index qubits, as a gate.

    ``prep`` is the state preparation ``A`` (a circuit or a gate on the layout's
    ``num_qubits`` qubits; default :func:`state_preparation`). The definition, built on
    first use, is ``A (2|0><0| - I) A^dagger``: ``A^dagger``, an ``X`` layer, a
    multi-controlled ``Z``, an ``X`` layer, ``A``, with a global phase of ``pi`` (``X MCZ X``
    is ``I - 2|0><0|``). ``D`` is Hermitian: :meth:`inverse` is the gate itself, exactly,
    and :meth:`power` of an integer is the gate or the identity.
    """

    def __init__(self, layout: IndexLayout, prep: QuantumCircuit | Gate | None = None,
                 label: str | None = None):
        n = layout.num_qubits
        if n == 0:
            raise ValueError("diffusion: the layout has no qubits (a single state)")
        if prep is not None and prep.num_qubits != n:
            raise ValueError(f"prep: expected {n} qubits (the index register), got {prep.num_qubits}")
        super().__init__("diffusion", n, [], label=label)
        self.layout = layout
        self.prep = prep

    def _define(self) -> None:
        prep = state_preparation(self.layout) if self.prep is None else self.prep
        regs = _index_registers(self.layout)
        qc = QuantumCircuit(*regs, name="diffusion")
        qs = qc.qubits
        a = _prep_gate(prep)
        a_dg = a.inverse()
        a_dg.label = "A†"
        qc.append(a_dg, qs)
        qc.x(qs)
        if len(qs) == 1:
            qc.z(qs[0])
        else:
            qc.append(MCPhaseGate(math.pi, len(qs) - 1), qs)  # multi-controlled Z
        qc.x(qs)
        qc.append(a, qs)
        qc.global_phase += math.pi
        self.definition = qc

    def inverse(self, annotated: bool = False) -> DiffusionGate:
        """``D^dagger = D`` exactly (a reflection): a copy of the gate."""
        return DiffusionGate(self.layout, self.prep, label=self.label)

    def power(self, exponent: float, annotated: bool = False) -> Any:
        """``D^k``: the gate for odd integers ``k``, the identity for even ones (``D^2 = I``)."""
        if not annotated and float(exponent).is_integer():
            if int(exponent) % 2:
                return DiffusionGate(self.layout, self.prep, label=self.label)
            return _identity_gate(self.num_qubits, f"{self.name}^{int(exponent)}")
        return super().power(exponent, annotated)


class GroverIterateGate(Gate):  # type: ignore[misc]  # qiskit ships no type information
    r"""The Grover iterate ``G_y = D O_y`` on the index and value qubits, as a gate.

    A :class:`~qtraj.quantum.oracles.ThresholdOracleGate` on all qubits, then a
    :class:`DiffusionGate` on the index qubits (the first ``cost.layout.num_qubits``).
    ``params == [threshold]`` like the oracle's (an integer ``q_y`` or a Parameter, bound
    through any circuit holding the gate). As an operator it equals
    ``qiskit.circuit.library.grover_operator(oracle, A, reflection_qubits=index qubits)``,
    global phase included. :meth:`inverse` is ``O_y D`` (both factors are reflections);
    :meth:`power` of an integer ``k`` repeats the iterate (or its inverse) ``|k|`` times.
    """

    def __init__(self, cost: QuantizedCost, threshold: int | float | ParameterExpression,
                 prep: QuantumCircuit | Gate | None = None, label: str | None = None):
        q_y = _check_threshold(cost, threshold)
        n = cost.layout.num_qubits
        if n == 0:
            raise ValueError("diffusion: the layout has no qubits (a single state)")
        if prep is not None and prep.num_qubits != n:
            raise ValueError(f"prep: expected {n} qubits (the index register), got {prep.num_qubits}")
        super().__init__("grover_iterate", n + cost.value_bits, [q_y], label=label)
        self.cost = cost
        self.prep = prep

    @property
    def threshold(self) -> int | float | ParameterExpression:
        """``q_y``: the integer threshold, or the Parameter standing for it (while unbound)."""
        t: int | float | ParameterExpression = self.params[0]
        return t

    @property
    def reflection_qubits(self) -> list[int]:
        """The qubits the diffusion reflects: the index qubits ``0 .. n-1`` (never the value qubits).

        The name and meaning of :class:`qiskit.circuit.library.GroverOperator`'s property,
        which ``qiskit_algorithms.Grover`` reads to cap the power at ``ceil(2**(n/2))``.
        """
        return list(range(self.cost.layout.num_qubits))

    def _registers(self) -> list[QuantumRegister]:
        return [*_index_registers(self.cost.layout), QuantumRegister(self.cost.value_bits, "val")]

    def _define(self) -> None:
        qc = QuantumCircuit(*self._registers(), name="G")
        qc.append(ThresholdOracleGate(self.cost, self.params[0], label="O_y"), qc.qubits)
        n = self.cost.layout.num_qubits
        qc.append(DiffusionGate(self.cost.layout, self.prep, label="D"), qc.qubits[:n])
        self.definition = qc

    def power(self, exponent: float, annotated: bool = False) -> Any:
        """``G_y^k`` for an integer ``k``: ``|k|`` iterates (``k < 0``: inverses) in one gate."""
        if not annotated and float(exponent).is_integer():
            k = int(exponent)
            qc = QuantumCircuit(*self._registers(), name=f"{self.name}^{k}")
            step = self if k >= 0 else self.inverse()
            for _ in range(abs(k)):
                qc.append(step, qc.qubits)
            power = Gate(qc.name, self.num_qubits, list(qc.parameters), label=self.label)
            power.definition = qc  # keeps the named registers (to_gate() would not)
            return power
        return super().power(exponent, annotated)


def diffusion(layout: IndexLayout, prep: QuantumCircuit | None = None) -> QuantumCircuit:
    """``2|psi><psi| - I`` with ``|psi> = A|0>``, built explicitly as
    ``A (2|0><0| - I) A^dagger`` = A^dagger, X layer, multi-controlled Z, X layer, A
    (and a global phase of pi, since X-MCZ-X is ``I - 2|0><0|``). Index register only.

    The circuit holds one :class:`DiffusionGate` on the index registers."""
    gate = DiffusionGate(layout, state_preparation(layout) if prep is None else prep)
    qc = QuantumCircuit(*_index_registers(layout), name="diffusion")
    qc.append(gate, qc.qubits)
    return qc


def grover_iterate(cost: QuantizedCost, threshold: int | float | Parameter, prep: QuantumCircuit | None = None) -> QuantumCircuit:
    """``G = D O_y``: the threshold oracle, then the diffusion (index register).

    The circuit holds one :class:`GroverIterateGate` on the index registers and ``val``. Its
    attribute ``reflection_qubits`` (the index qubits ``0 .. n-1``) is what
    ``qiskit_algorithms.Grover`` reads from an ``AmplificationProblem(grover_operator=...)``
    with its default iterations, an iterator or a growth rate (it caps the power at
    ``ceil(2**(n/2))``); :func:`qtraj.quantum.amplification.amplification_problem` builds the
    whole problem."""
    gate = GroverIterateGate(cost, threshold, prep)
    qc = QuantumCircuit(*gate._registers(), name="G")
    qc.append(gate, qc.qubits)
    qc.reflection_qubits = gate.reflection_qubits  # as on qiskit's GroverOperator (kept by copy())
    return qc


def search_circuit(cost: QuantizedCost, threshold: int | float | Parameter, rotations: int, prep: QuantumCircuit | None = None,
                   iterate: QuantumCircuit | None = None) -> QuantumCircuit:
    """``A``, then ``rotations`` Grover iterates, then measure the index register into ``meas``."""
    if rotations < 0:
        raise ValueError(f"rotations: must be >= 0, got {rotations}")
    prep = state_preparation(cost.layout) if prep is None else prep
    G = grover_iterate(cost, threshold, prep) if iterate is None else iterate
    n = cost.layout.num_qubits
    meas = ClassicalRegister(n, "meas")
    qc = QuantumCircuit(*G.qregs, meas, name=f"search(r={rotations})")
    qc.compose(prep, qc.qubits[:n], inplace=True)
    for _ in range(rotations):
        qc.compose(G, qc.qubits, inplace=True)
    qc.measure(qc.qubits[:n], meas)
    return qc


@dataclass(frozen=True)
class Resources:
    """Qubits, depth and gate counts after transpiling to ``basis`` (default cx, rz, sx, x), or
    after compiling and routing to a device ``target`` (then ``target`` names it and
    ``two_qubit_depth`` is the depth counting two-qubit gates only)."""

    qubits: int
    depth: int
    one_qubit_gates: int
    two_qubit_gates: int
    ops: dict[str, int]
    basis: tuple[str, ...]
    target: str | None = None
    two_qubit_depth: int | None = None

    def to_dict(self) -> dict[str, Any]:
        d = {"qubits": self.qubits, "depth": self.depth, "one_qubit_gates": self.one_qubit_gates,
             "two_qubit_gates": self.two_qubit_gates, "ops": dict(self.ops), "basis": list(self.basis)}
        if self.target is not None:
            d.update(target=self.target, two_qubit_depth=self.two_qubit_depth)
        return d


_NOT_GATES = frozenset({"measure", "barrier", "reset", "delay"})


def _count(t: QuantumCircuit) -> tuple[int, int]:
    one = two = 0
    for ci in t.data:
        if ci.operation.name in _NOT_GATES:
            continue
        if ci.operation.num_qubits >= 2:
            two += 1
        else:
            one += 1
    return one, two


def resources(circuit: QuantumCircuit, basis: Sequence[str] = BASIS_GATES, optimization_level: int = 1, *,
              target: Any = None, seed_transpiler: int = 0) -> Resources:
    """Transpile ``circuit`` and count what it needs.

    Without ``target``: to the fixed ``basis``, all-to-all (no coupling map): the logical cost.
    With ``target`` (a ``BackendV2`` such as ``GenericBackendV2`` or a fake device, or a
    ``qiskit.transpiler.Target``): Qiskit's preset pass manager at ``optimization_level``
    lays the circuit out, routes it on the coupling map and translates it to the device's
    gates, so the counts are what the device would run (an ISA circuit). A circuit wider than
    the target raises ``ValueError``. ``qubits`` is then the number of device qubits the
    compiled circuit touches (routing may bring in ancillas of the coupling map).
    ``two_qubit_gates`` counts every gate on two or more qubits (cx, cz, ecr, rzz, ...);
    ``seed_transpiler`` makes the routing reproducible.
    """
    if not isinstance(circuit, QuantumCircuit):
        raise TypeError(f"circuit: expected a QuantumCircuit, got {type(circuit).__name__}")
    if target is None:
        t = transpile(circuit, basis_gates=list(basis), optimization_level=optimization_level,
                      seed_transpiler=seed_transpiler)
        one, two = _count(t)
        return Resources(t.num_qubits, t.depth(), one, two, dict(t.count_ops()), tuple(basis))
    from qiskit.transpiler import Target, generate_preset_pass_manager

    tgt = target if isinstance(target, Target) else getattr(target, "target", None)
    if not isinstance(tgt, Target):
        raise TypeError(f"target: expected a Qiskit BackendV2 or Target, got {type(target).__name__}")
    if circuit.num_qubits > tgt.num_qubits:
        raise ValueError(f"target: the circuit has {circuit.num_qubits} qubits, the target only {tgt.num_qubits}")
    pm = generate_preset_pass_manager(optimization_level=optimization_level, target=tgt,
                                      seed_transpiler=seed_transpiler)
    t = pm.run(circuit)
    one, two = _count(t)
    name = str(getattr(target, "name", None) or f"Target({tgt.num_qubits} qubits)")
    depth2 = t.depth(lambda ci: ci.operation.num_qubits >= 2 and ci.operation.name not in _NOT_GATES)
    active = len({t.find_bit(q).index for ci in t.data if ci.operation.name not in _NOT_GATES for q in ci.qubits})
    return Resources(active, t.depth(), one, two, dict(t.count_ops()),
                     tuple(sorted(tgt.operation_names)), target=name, two_qubit_depth=int(depth2))
