"""OpenQASM 2 / 3 (and qpy) export of qtraj's circuits, with a JSON layout beside each file.

``export(problem, part, ...)`` builds the oracle, the diffusion, the Grover iterate or
the whole search circuit, transpiles it to a fixed standard basis -- ``cx, rz, sx, x``
(``stdgates.inc``) for OpenQASM 3, ``cx, u3`` (``qelib1.inc``, which has no ``sx``) for
OpenQASM 2 -- so that any OpenQASM toolchain reads it, and
returns the QASM text and a layout that decodes measured bitstrings into trajectories:
for each free variable its qubits (least significant first, numbered in the QASM file's
qubit order) and the value each code stands for (``null`` for unused codes), the value
register and its sign qubit, the ancillas, the threshold and the quantization, and how
many states the oracle marks.

Dialects (OpenQASM 3 only; the JSON layout is the same for every dialect but for its file_sha256, the seal of its own file):

* ``standard``: ``include "stdgates.inc"`` and its gate names (Qiskit, the OpenQASM 3
  reference parser, any toolchain that ships the specification's ``stdgates.inc``);
* ``braket``: Amazon Braket's built-in gate names (``cnot, v, rz, x``) and no include.
  Braket ships no ``stdgates.inc``; with the specification's copy beside the file its
  simulator runs it but measures a wrong distribution (its built-in ``U`` drops the
  global phase the include's ``ctrl @`` definitions rely on), so ``cx`` is not a CNOT there.

``input_threshold=True`` leaves the threshold open: the file declares
``input float[64] q_y;`` and one file serves every round of a search (give ``q_y`` when
running it: an integer, see :data:`THRESHOLD_RULE`). :func:`export_qpy` writes the
untranspiled circuit as qpy with the threshold as an unbound ``Parameter`` ``q_y``.

Files are deterministic: exporting the same thing twice gives byte-identical files. A file
and its layout are written as a pair, atomically (both or neither, through
:func:`qtraj._io.write_files`); an existing file at the layout's path is replaced only when it
is a qtraj layout (:func:`is_layout`: the key ``qtraj_layout``, or a layout written before it).
OpenQASM 2 has no global phase, so a file is equivalent to its circuit up to one.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from qiskit import qasm2, qasm3, qpy, transpile
from qiskit.circuit import Gate, Parameter, QuantumCircuit

from .._io import OutputPathError, check_output_file, sha256_hex, write_files
from ..problems.base import Problem
from .constants import DEFAULT_MAX_VALUE_BITS
from .encoding import QuantizedCost, check_problem_circuit, check_quantized_circuit, problem_cost
from .grover import (
    BASIS_GATES,
    diffusion,
    grover_iterate,
    search_circuit,
    state_preparation,
)
from .layout import ProductLayout
from .oracles import threshold_oracle

PARTS = ("oracle", "diffusion", "iterate", "search")
#: qelib1.inc has no sx: OpenQASM 2 files use its cx and u3 instead
QASM2_BASIS = ["cx", "u3"]
FORMATS = ("qasm2", "qasm3")
#: OpenQASM 3 dialects: the stack each is for (see the module docstring)
DIALECTS = ("standard", "braket")
#: Amazon Braket's built-in names for the OpenQASM 3 basis (same matrices, no include)
BRAKET_GATES = {"cx": "cnot", "sx": "v", "rz": "rz", "x": "x"}
#: the name of the threshold parameter (qpy ``Parameter``, OpenQASM 3 ``input float[64]``)
THRESHOLD_PARAMETER = "q_y"
#: the key that marks a JSON file as a qtraj layout (its value: the layout format's version)
LAYOUT_MARKER = "qtraj_layout"
LAYOUT_VERSION = 1
#: the keys every layout written before :data:`LAYOUT_MARKER` existed carries
_LEGACY_KEYS = frozenset({"problem", "part", "format", "qubit_order", "variables", "value_register", "counts"})
#: how many index qubits the layout's marked count is computed up to (2^n codes listed)
_COUNT_QUBITS = 22
#: how many states the layout's count of states cheaper than the threshold is computed up to
_COUNT_STATES = 2**20

#: What ``threshold`` (``qtraj export --threshold Y``) marks; the help text, the README and
#: :func:`export` state this rule, and the tests check it on every basis state.
THRESHOLD_RULE = (
    "The oracle marks exactly the feasible states x with q(x) < q_Y, where q(x) is the state's integer "
    "cost (cost(x) ~= offset + resolution * q(x)) and q_Y = floor((Y - offset) / resolution + 1/2), "
    "clamped to [q_lo - 1, q_hi] (Y = inf: q_hi, every feasible state): the states whose quantized "
    "cost is below Y rounded to the nearest step. With the table strategy q(x) = "
    "floor((cost(x) - offset) / resolution + 1/2) (costs above saturated_above, when the quantization sets it, "
    "share its top step), so that is cost(x) < offset + (q_Y - 1/2) * resolution, within half a step of Y; with the separable strategy each term is rounded on its own, so q(x) may "
    "be off by up to half a step per term. Ties, infeasible states and unused codes are never marked."
)


def build_part(cost: QuantizedCost, part: str, q_y: int | Parameter | None, rotations: int = 1) -> QuantumCircuit:
    if part not in PARTS:
        raise ValueError(f"part: expected one of {', '.join(PARTS)}, got {part!r}")
    if part != "diffusion" and q_y is None:
        raise ValueError(f"part {part!r} needs a threshold")
    if part == "oracle":
        return threshold_oracle(cost, q_y)
    if part == "diffusion":
        return diffusion(cost.layout, state_preparation(cost.layout))
    if part == "iterate":
        return grover_iterate(cost, q_y)
    return search_circuit(cost, q_y, rotations)


def _check_dialect(fmt: str, dialect: str) -> None:
    if fmt not in FORMATS:
        raise ValueError(f"format: expected qasm2 or qasm3, got {fmt!r}")
    if dialect not in DIALECTS:
        raise ValueError(f"dialect: expected one of {', '.join(DIALECTS)}, got {dialect!r}")
    if dialect != "standard" and fmt != "qasm3":
        raise ValueError(f"dialect {dialect!r} is an OpenQASM 3 dialect: use format qasm3")


def _renamed(circuit: QuantumCircuit, names: Mapping[str, str]) -> QuantumCircuit:
    """``circuit`` with the gates in ``names`` replaced by opaque gates of the new names."""
    out = circuit.copy_empty_like()
    for ins in circuit.data:
        op = ins.operation
        if op.name in names and op.name != names[op.name]:
            op = Gate(names[op.name], op.num_qubits, list(op.params))
        out.append(op, ins.qubits, ins.clbits, copy=False)
    return out


def to_qasm(circuit: QuantumCircuit, fmt: str, dialect: str = "standard") -> tuple[str, QuantumCircuit]:
    """Transpile to the fixed basis and dump as OpenQASM in ``dialect`` (deterministic).

    Returns the text and the transpiled circuit (standard gate names in every dialect).
    """
    _check_dialect(fmt, dialect)
    basis = QASM2_BASIS if fmt == "qasm2" else list(BASIS_GATES)
    t = transpile(circuit, basis_gates=basis, optimization_level=1, seed_transpiler=0)
    if fmt == "qasm2":
        text = qasm2.dumps(t)
    elif dialect == "standard":
        text = qasm3.dumps(t)
    else:  # braket: its built-in gates, declared as such, and no include
        text = qasm3.dumps(_renamed(t, BRAKET_GATES), includes=(), basis_gates=tuple(BRAKET_GATES.values()))
    return text + ("" if text.endswith("\n") else "\n"), t


#: definitions that let Qiskit read a Braket-dialect file (Braket's names as stdgates.inc gates)
_BRAKET_PRELUDE = 'include "stdgates.inc";\ngate cnot a, b { cx a, b; }\ngate v a { sx a; }\n'


def load_qasm(text: str, fmt: str, dialect: str = "standard") -> QuantumCircuit:
    """Load an exported file back into Qiskit (any of the dialects of :func:`to_qasm`)."""
    _check_dialect(fmt, dialect)
    if fmt == "qasm2":
        return qasm2.loads(text)
    if dialect == "braket":
        head, _, rest = text.partition("\n")
        text = head + "\n" + _BRAKET_PRELUDE + rest
    return qasm3.loads(text)


def _marked_summary(problem: Problem, cost: QuantizedCost, threshold: float | None, q_y: int) -> dict[str, Any]:
    """How many states threshold ``q_y`` marks, against how many cost less than ``threshold``."""
    lay = cost.layout
    out: dict[str, Any] = {
        "rule": "q(x) < threshold_integer",
        "quantized_threshold": cost.offset + cost.resolution * q_y,
        "cost_threshold": cost.offset + (q_y - 0.5) * cost.resolution if cost.kind == "table" else None,
        "states": int(lay.num_states),
        "count": None,
        "cost_below_threshold": None,
    }
    if lay.num_qubits <= _COUNT_QUBITS:
        out["count"] = int(cost.marked(q_y).sum())
    if threshold is not None and lay.num_states <= _COUNT_STATES:
        c = np.asarray(problem.cost(lay.state_of_code(lay.valid_codes())), dtype=float)
        out["cost_below_threshold"] = int(np.sum(np.isfinite(c) & (c < threshold)))
    return out


def layout_record(problem: Problem, cost: QuantizedCost, circuit: QuantumCircuit, part: str,
                  threshold: float | None, q_y: int | None, fmt: str, rotations: int, *,
                  source: Mapping[str, Any] | None = None, input_threshold: bool = False) -> dict[str, Any]:
    """The JSON layout of an exported ``circuit`` (the same for every dialect).

    ``source``: how to rebuild the problem and its quantization (``preset``, ``overrides``,
    ``strategy``, ``resolution``, ``max_value_bits``), which :func:`~qtraj.quantum.decode.decode_counts`
    uses to put costs beside decoded states.
    """
    lay = cost.layout
    space = problem.space
    pos = {q: i for i, q in enumerate(circuit.qubits)}
    variables = []
    if isinstance(lay, ProductLayout):
        for k, (reg, vals) in enumerate(zip(lay.registers, space.values, strict=True)):
            qreg = next((r for r in circuit.qregs if r.name == reg.name), None)
            qubits = [pos[q] for q in qreg] if qreg is not None else []
            codes = [float(vals[c]) if c < reg.levels else None for c in range(2**reg.size)] if reg.size else [float(vals[0])]
            variables.append({"name": space.names[k], "register": reg.name, "qubits": qubits, "values": codes,
                              "stride": int(space.strides[k])})
    else:
        reg = lay.registers[0]
        qreg = next(r for r in circuit.qregs if r.name == reg.name)
        states = [int(s) if s >= 0 else None for s in lay.state_of_code(np.arange(2**reg.size))]
        variables.append({"name": "subset index", "register": reg.name, "qubits": [pos[q] for q in qreg],
                          "states": states, "values": [space.to_values(np.array([s]))[0].tolist() if s is not None else None for s in states]})
    val = next((r for r in circuit.qregs if r.name == "val"), None)
    val_qubits = [pos[q] for q in val] if val is not None else []
    n_index = lay.num_qubits
    rec: dict[str, Any] = {
        LAYOUT_MARKER: LAYOUT_VERSION,
        "problem": problem.name,
        "part": part,
        "format": fmt,
        "num_qubits": circuit.num_qubits,
        "num_states": int(lay.num_states),
        "qubit_order": "qubit i of the file is index i below (registers in the order the file declares them); "
                       "within a register, least significant first",
        "variables": variables,
        "value_register": {"qubits": val_qubits, "sign_qubit": val_qubits[-1] if val_qubits else None,
                           "encoding": "two's complement of q(x) - q_y after the encoding step"},
        "ancillas": val_qubits,
        "threshold": threshold,
        "threshold_integer": q_y,
        "quantization": cost.describe(),
        "marks": "phase -1 on index states with q(x) < q_y, where cost ~= offset + resolution * q. " + THRESHOLD_RULE,
        "marked": _marked_summary(problem, cost, threshold, q_y) if q_y is not None else None,
        "counts": {
            "keys": (f"one bit per index qubit 0..{n_index - 1} (meas[i] holds index qubit i)" if part == "search" else
                     f"one bit per measured qubit: index qubits 0..{n_index - 1} first, optionally the value register after them"),
            "bit_order": "msb-first",
            "meaning": "msb-first: a key is written bit n-1 ... bit 0 left to right (Qiskit's order; spaces ignored); "
                       "lsb-first: bit 0 first (Braket's measurement_counts). Integer keys: bit i = (key >> i) & 1",
        },
    }
    if input_threshold:
        rec["threshold_input"] = {
            "name": THRESHOLD_PARAMETER, "declaration": f"input float[64] {THRESHOLD_PARAMETER};",
            "value": "an integer in threshold_range (quantization) widened by one below: "
                     f"[{cost.q_lo - 1}, {cost.q_hi}]; for a cost threshold Y, q_y = floor((Y - offset) / resolution + 1/2). "
                     "A non-integer q_y gives no valid oracle",
        }
    if source is not None:
        rec["source"] = dict(source)
    if part == "search":
        rec["rotations"] = rotations
        rec["measured"] = {"register": "meas", "bits": "meas[i] holds index qubit i"}
    return rec


def layout_path(path: str | Path) -> Path:
    """The JSON layout written beside ``path`` (its suffix replaced by ``.json``)."""
    p = Path(path)
    if p.name.lower() in (".qasm", ".qpy", ".json"):
        raise OutputPathError(f"path: {str(path)!r} has no file name before {p.name}")
    return p.with_suffix(".json")


def is_layout(record: Any) -> bool:
    """Whether ``record`` (parsed JSON) is a layout :func:`export` wrote: it carries the key
    :data:`LAYOUT_MARKER`, or (files written before the marker) every key of :data:`_LEGACY_KEYS`."""
    if not isinstance(record, Mapping):
        return False
    marker = record.get(LAYOUT_MARKER)
    if isinstance(marker, int) and not isinstance(marker, bool):
        return True
    return _LEGACY_KEYS <= set(record)


def _is_layout_file(path: Path) -> bool:
    try:
        return is_layout(json.loads(path.read_text(encoding="utf-8")))
    except (OSError, ValueError):
        return False


def check_export_path(path: str | Path, what: str = "path", suffix: str | None = None) -> tuple[Path, Path]:
    """``(file, layout)`` for an export to ``path``, checked before anything is computed.

    Refused (:class:`~qtraj._io.OutputPathError`, a ``ValueError``): a path that cannot be
    written as a file (see :func:`~qtraj._io.check_output_file`; ``suffix``: the name must
    end with it), a layout path that is a folder, and an existing file at the layout path
    that is not a qtraj layout (an earlier export's layout is replaced; nothing else is).
    A folder that is not writable raises :class:`~qtraj._io.WriteError` (an ``OSError``).
    """
    p = check_output_file(path, what, suffix)
    j = layout_path(p)
    if j == p:
        raise OutputPathError(f"{what}: the file and its layout would both be {j}; give a .qasm or .qpy path")
    if j.is_dir():
        raise OutputPathError(f"{what}: cannot write the layout {j}: it is a folder")
    if os.path.lexists(j) and not _is_layout_file(j):
        raise OutputPathError(f"{what}: {j} exists and is not a qtraj layout; not replacing it "
                              f"(move it away, or choose another {what})")
    return p, j


def _write(path: str | Path, data: str | bytes, rec: dict[str, Any]) -> tuple[Path, Path]:
    """Write ``path`` and its layout as a pair (both or neither; see :func:`qtraj._io.write_files`)."""
    p, j = check_export_path(path)
    write_files([(p, data), (j, json.dumps(rec, indent=2, sort_keys=True) + "\n")])
    return p, j


def _prepare(problem: Problem, part: str, threshold: float | None, strategy: str, resolution: float | None,
             max_value_bits: int, input_threshold: bool,
             preset: Mapping[str, Any] | None) -> tuple[QuantizedCost, int | Parameter | None, dict[str, Any]]:
    if input_threshold:
        if threshold is not None:
            raise ValueError("input_threshold: give no threshold (the file declares it as an input)")
        if part == "diffusion":
            raise ValueError("input_threshold: the diffusion has no threshold")
    elif part != "diffusion" and threshold is None:
        raise ValueError(f"part {part!r} needs a threshold")
    check_problem_circuit(problem, None, strategy, resolution, max_value_bits)  # before tabulating a cost
    cost = problem_cost(problem, None, strategy, resolution, max_value_bits)
    check_quantized_circuit(cost)
    q_y: int | Parameter | None
    if input_threshold:
        q_y = Parameter(THRESHOLD_PARAMETER)
    else:
        q_y = cost.q_of_cost(float(threshold)) if threshold is not None and part != "diffusion" else None
    source = {"preset": None if preset is None else preset.get("name"),
              "overrides": {} if preset is None else dict(preset.get("overrides") or {}),
              "strategy": cost.kind, "resolution": resolution, "max_value_bits": max_value_bits}
    return cost, q_y, source


#: the arithmetic oracle's export bases: X, CX, CCX and the kickback's CZ; the parts with the
#: state preparation and the diffusion add the format's one-qubit basis
ARITHMETIC_QASM_BASIS = {"oracle": ["x", "cx", "ccx", "cz"], "qasm2": ["x", "cx", "ccx", "cz", "u3"],
                         "qasm3": ["x", "cx", "ccx", "cz", "rz", "sx"]}

#: what the arithmetic oracle's threshold marks (layout ``marks``; tested on every basis state)
ARITHMETIC_RULE = (
    "The oracle marks exactly the index states d whose digits are used codes (d_k < levels_k), whose "
    "reversible cost circuit sets valid = 1 and whose fixed-point cost c(d) (the integer in the cost register, "
    "cost ~= cost_of_int(c)) is below the integer threshold t in the thr register: c(d) < t, t = "
    "threshold_int(Y) of the family's ReversibleCost. The file loads t into thr with X gates before the "
    "oracle and unloads it after, so every ancilla and thr start and end in |0>."
)


def _export_arithmetic(problem: Problem, part: str, threshold: float | None, fmt: str, dialect: str,
                       rotations: int, input_threshold: bool, preset: Mapping[str, Any] | None,
                       arithmetic_options: Mapping[str, Any] | None) -> tuple[str, dict[str, Any]]:
    """The arithmetic oracle's parts as OpenQASM (see :func:`export`, ``oracle="arithmetic"``)."""
    from .arithmetic import (
        ArithmeticIterateGate,
        ArithmeticOracleGate,
        _registers,
        arithmetic_cost,
        arithmetic_search_circuit,
        check_threshold_int,
        flat_oracle,
        load_threshold,
    )

    if input_threshold:
        raise ValueError("input_threshold: the arithmetic oracle's threshold is a register loaded by X gates; "
                         "export one file per threshold")
    if part != "diffusion" and threshold is None:
        raise ValueError(f"part {part!r} needs a threshold")
    rc = arithmetic_cost(problem, arithmetic_options)
    layout = ProductLayout(problem.space)
    gate = ArithmeticOracleGate(rc)
    lay = gate.arith_layout
    t = None
    if part != "diffusion":
        assert threshold is not None  # checked above
        t = check_threshold_int(lay, int(rc.threshold_int(float(threshold))))
    _check_dialect(fmt, dialect)
    if part == "oracle":  # flattened (U may hold a million gates: no transpile of it)
        circ = flat_oracle(gate, ARITHMETIC_QASM_BASIS["oracle"], threshold=t, registers=_registers(lay, layout))
    elif part == "diffusion":
        circ = diffusion(layout, state_preparation(layout))
    elif part == "iterate":
        circ = QuantumCircuit(*_registers(lay, layout), name="G")
        assert t is not None
        load_threshold(circ, lay, t)
        circ.append(ArithmeticIterateGate(rc, layout, oracle=gate), circ.qubits)
        load_threshold(circ, lay, t)
    elif part == "search":
        assert t is not None
        circ = arithmetic_search_circuit(rc, layout, t, rotations, ArithmeticIterateGate(rc, layout, oracle=gate))
    else:
        raise ValueError(f"part: expected one of {', '.join(PARTS)}, got {part!r}")
    basis = ARITHMETIC_QASM_BASIS["oracle" if part == "oracle" else fmt]
    tc = circ if part == "oracle" else transpile(circ, basis_gates=basis, optimization_level=1, seed_transpiler=0)
    if fmt == "qasm2":
        text = qasm2.dumps(tc)
    elif dialect == "standard":
        text = qasm3.dumps(tc)
    else:
        raise ValueError("dialect 'braket': the arithmetic oracle is exported in the standard dialect only (ccx, cz)")
    text += "" if text.endswith("\n") else "\n"
    rec = _arithmetic_record(problem, rc, lay, layout, tc, part, threshold, t, fmt, rotations, preset,
                             arithmetic_options)
    return text, rec


def _arithmetic_record(problem: Problem, rc: Any, lay: Any, layout: ProductLayout, circuit: QuantumCircuit, part: str,
                       threshold: float | None, t: int | None, fmt: str, rotations: int,
                       preset: Mapping[str, Any] | None, arithmetic_options: Mapping[str, Any] | None) -> dict[str, Any]:
    """The JSON layout of an exported arithmetic part (the keys of :func:`layout_record`, where they apply)."""
    space = problem.space
    variables = []
    for k, (reg, vals) in enumerate(zip(layout.registers, space.values, strict=True)):
        qubits = list(lay.index_register(k))
        codes = [float(vals[c]) if c < reg.levels else None for c in range(2**reg.size)] if reg.size else [float(vals[0])]
        variables.append({"name": space.names[k], "register": reg.name, "qubits": qubits, "values": codes,
                          "stride": int(space.strides[k])})
    marked = None
    if t is not None and space.size <= _COUNT_STATES:
        states = np.arange(space.size, dtype=np.int64)
        digits = space.digits(states)
        fixed = [rc.emulate([int(d) for d in row]) for row in digits]
        count = sum(1 for c in fixed if c is not None and c < t)
        below = None
        if threshold is not None:
            c = np.asarray(problem.cost(states), dtype=float)
            below = int(np.sum(np.isfinite(c) & (c < threshold)))
        marked = {"rule": "valid and used and c(d) < threshold_integer", "states": int(space.size), "count": int(count),
                  "cost_below_threshold": below, "quantized_threshold": float(rc.cost_of_int(t)),
                  "cost_threshold": None,
                  "note": "counted for this report from the family's exact emulation; the circuit builds no table"}
    n_index = lay.num_index_qubits
    rec: dict[str, Any] = {
        LAYOUT_MARKER: LAYOUT_VERSION,
        "problem": problem.name, "part": part, "format": fmt, "oracle": "arithmetic",
        "num_qubits": circuit.num_qubits, "num_states": int(space.size),
        "qubit_order": "qubit i of the file is index i below (registers in the order the file declares them); "
                       "within a register, least significant first",
        "variables": variables,
        "threshold_register": {"qubits": list(lay.threshold), "bits": len(lay.threshold),
                               "encoding": "unsigned, least significant first; loaded with X gates before the oracle "
                                           "and unloaded after it (0 outside)"},
        "cost_register": {"qubits": list(lay.cost), "word_bits": lay.word_bits, "fraction_bits": int(rc.fraction_bits)},
        "valid_qubit": lay.valid,
        "ancillas": list(lay.ancillas()),
        "value_register": {"qubits": [], "sign_qubit": None, "encoding": "none: the arithmetic oracle compares registers"},
        "threshold": threshold, "threshold_integer": t,
        "quantization": None,
        "reversible_cost": dict(rc.info()),
        "gates": {str(k): int(v) for k, v in circuit.count_ops().items()},
        "marks": ARITHMETIC_RULE,
        "marked": marked,
        "counts": {
            "keys": (f"one bit per index qubit 0..{n_index - 1} (meas[i] holds index qubit i)" if part == "search" else
                     f"one bit per measured qubit: index qubits 0..{n_index - 1} first"),
            "bit_order": "msb-first",
            "meaning": "msb-first: a key is written bit n-1 ... bit 0 left to right (Qiskit's order; spaces ignored); "
                       "lsb-first: bit 0 first (Braket's measurement_counts). Integer keys: bit i = (key >> i) & 1",
        },
        "source": {"preset": None if preset is None else preset.get("name"),
                   "overrides": {} if preset is None else dict(preset.get("overrides") or {}),
                   "oracle": "arithmetic", "arithmetic_options": dict(arithmetic_options or {})},
    }
    if part == "search":
        rec["rotations"] = rotations
        rec["measured"] = {"register": "meas", "bits": "meas[i] holds index qubit i"}
    return rec


def export(problem: Problem, part: str, threshold: float | None = None, *, strategy: str = "auto",
           fmt: str = "qasm3", resolution: float | None = None, max_value_bits: int = DEFAULT_MAX_VALUE_BITS,
           rotations: int = 1, path: str | Path | None = None, dialect: str = "standard",
           input_threshold: bool = False, preset: Mapping[str, Any] | None = None,
           oracle: str | None = None, arithmetic_options: Mapping[str, Any] | None = None) -> tuple[str, dict[str, Any]]:
    """Export ``part`` of ``problem``'s search as OpenQASM; write ``path`` and ``path.json`` if given
    (as a pair, atomically; see :func:`check_export_path` for the paths refused).

    ``threshold`` is a cost ``Y``; it is quantized like the costs (see
    :class:`~qtraj.quantum.QuantizedCost`) and the oracle marks exactly the feasible states
    ``x`` with ``q(x) < q_Y``, ``q_Y = floor((Y - offset) / resolution + 1/2)`` clamped to
    ``[q_lo - 1, q_hi]`` (``Y = inf``: every feasible state): the states whose quantized cost
    is below ``Y`` rounded to the nearest step. With the table strategy that is
    ``cost(x) < offset + (q_Y - 1/2) * resolution``, within half a step of ``Y`` (costs above
    the quantization's ``saturated_above``, when set, share its top step); with the
    separable strategy each term is rounded on its own (up to half a step per term). Ties,
    infeasible states and unused codes are never marked. The layout's ``marked`` entry
    says how many states that is, and how many cost less than ``Y``.

    ``dialect``: ``standard`` or ``braket`` (OpenQASM 3; see the module docstring).
    ``input_threshold``: no ``threshold``; the file declares ``input float[64] q_y`` (OpenQASM 3).
    ``preset``: ``{"name": ..., "overrides": {...}}`` when ``problem`` is a preset, recorded in
    the layout so that ``qtraj decode`` can put costs beside decoded states.

    ``oracle``: ``table``, ``separable``, ``auto`` (``strategy`` is its older name) or
    ``arithmetic``: the family's reversible cost circuit (:mod:`qtraj.quantum.arithmetic`),
    written in X, CX, CCX and CZ (the oracle part; the other parts add the format's one-qubit
    basis), the threshold ``Y`` turned into the integer ``t = threshold_int(Y)`` loaded into the
    ``thr`` register by X gates (:data:`ARITHMETIC_RULE`); no cost is tabulated to build it.
    ``arithmetic_options``: keywords for the family's ``reversible_cost``.
    """
    if oracle is not None:
        if strategy not in ("auto", oracle):
            raise ValueError(f"strategy={strategy!r} and oracle={oracle!r}: strategy is the older name of oracle; give one")
        strategy = oracle
    if strategy == "arithmetic":
        if path is not None:
            check_export_path(path)  # before any computing
        text, rec = _export_arithmetic(problem, part, threshold, fmt, dialect, rotations, input_threshold, preset,
                                       arithmetic_options)
        if path is not None:
            _write(path, text, rec)
        return text, rec
    if input_threshold and fmt != "qasm3":
        raise ValueError("input_threshold: OpenQASM 2 has no inputs; use format qasm3")
    _check_dialect(fmt, dialect)
    if path is not None:
        check_export_path(path)  # before any computing
    cost, q_y, source = _prepare(problem, part, threshold, strategy, resolution, max_value_bits, input_threshold, preset)
    circ = build_part(cost, part, q_y, rotations)
    text, t = to_qasm(circ, fmt, dialect)
    rec = layout_record(problem, cost, t, part, threshold, q_y if isinstance(q_y, int) else None, fmt, rotations,
                        source=source, input_threshold=input_threshold)
    rec["file_sha256"] = sha256_hex(text)  # the pair's seal: decode and the loaders refuse a mixed pair
    if path is not None:
        _write(path, text, rec)
    return text, rec


def export_qpy(problem: Problem, part: str, path: str | Path, threshold: float | None = None, *,
               strategy: str = "auto", resolution: float | None = None, max_value_bits: int = DEFAULT_MAX_VALUE_BITS,
               rotations: int = 1, preset: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Write ``part`` as qpy (untranspiled, its blocks kept) and its JSON layout beside it.

    Without ``threshold`` (and for every part but the diffusion) the threshold stays an
    unbound :class:`~qiskit.circuit.Parameter` named ``q_y``: load the file with
    :func:`load_qpy` and bind ``q_y`` to an integer threshold for each round.
    """
    check_export_path(path)  # before any computing
    inp = threshold is None and part != "diffusion"
    cost, q_y, source = _prepare(problem, part, threshold, strategy, resolution, max_value_bits, inp, preset)
    circ = build_part(cost, part, q_y, rotations)
    rec = layout_record(problem, cost, circ, part, threshold, q_y if isinstance(q_y, int) else None, "qpy", rotations,
                        source=source, input_threshold=inp)
    if inp:
        rec["threshold_input"]["declaration"] = f"qiskit.circuit.Parameter({THRESHOLD_PARAMETER!r})"
    import io

    buf = io.BytesIO()
    qpy.dump(circ, buf)
    rec["file_sha256"] = sha256_hex(buf.getvalue())
    _write(path, buf.getvalue(), rec)
    return rec


def load_qpy(path: str | Path) -> QuantumCircuit:
    """The circuit :func:`export_qpy` wrote (its threshold ``Parameter`` still unbound); refused
    (``ValueError``) when the layout beside it seals another file (see :func:`~qtraj.quantum.decode.verify_pair`)."""
    from .._io import sha256_hex

    data = Path(path).read_bytes()
    layout = Path(path).with_suffix(".json")
    if layout.is_file():
        from .._io import read_json
        from .decode import check_layout

        rec = check_layout(read_json(layout), str(layout))
        if rec.get("file_sha256") is not None and sha256_hex(data) != rec["file_sha256"]:
            raise ValueError(f"{layout}: the layout belongs to another export than {path} (its file_sha256 does "
                             "not match): the pair was mixed by two writers or a partial copy; export again")
    import io

    circuits = qpy.load(io.BytesIO(data))
    if len(circuits) != 1:
        raise ValueError(f"{path}: expected one circuit, found {len(circuits)}")
    circuit: QuantumCircuit = circuits[0]
    return circuit


def bind_threshold(circuit: QuantumCircuit, q_y: int) -> QuantumCircuit:
    """``circuit`` with its threshold parameter ``q_y`` bound to the integer ``q_y``."""
    if float(q_y) != int(q_y) or not math.isfinite(float(q_y)):
        raise ValueError(f"q_y: expected an integer threshold, got {q_y}")
    par = [p for p in circuit.parameters if p.name == THRESHOLD_PARAMETER]
    if not par:
        raise ValueError(f"circuit has no parameter {THRESHOLD_PARAMETER!r}")
    bound: QuantumCircuit = circuit.assign_parameters({par[0]: int(q_y)})
    return bound


#: the reference circuits kept in the repository's circuits/ folder:
#: (file stem, preset, overrides, part, threshold, strategy, resolution, format[, dialect])
#: Each threshold marks a non-empty proper subset of the states, exactly those that cost less
#: than it (tested).
REFERENCE: tuple[tuple[Any, ...], ...] = (
    ("pwl_small_oracle_separable", "pwl-small", {"levels": 4}, "oracle", 1.2, "separable", 0.05, "qasm3"),
    ("pwl_small_iterate_separable", "pwl-small", {"levels": 4}, "iterate", 1.2, "separable", 0.05, "qasm3"),
    ("pwl_small_search_separable", "pwl-small", {"levels": 4}, "search", 1.2, "separable", 0.05, "qasm2"),
    ("paper_a_small_oracle_table", "paper-A", {"levels": [4, 8], "nodes": 2}, "oracle", 1.03, "table", None, "qasm3"),
    ("paper_a_small_diffusion", "paper-A", {"levels": [4, 8], "nodes": 2}, "diffusion", None, "table", None, "qasm2"),
    ("paper_d3_small_iterate_table", "paper-D3", {"levels": 4}, "iterate", 1.55, "table", None, "qasm3"),
    ("paper_a_l3_search_braket", "paper-A", {"levels": 3, "nodes": 2}, "search", 1.1, "table", None, "qasm3", "braket"),
)


def export_reference(folder: str | Path) -> list[Path]:
    """Regenerate the reference circuits (``make circuits``)."""
    from ..problems.registry import get_problem

    out = []
    for stem, preset, ovr, part, thr, strategy, res, fmt, *rest in REFERENCE:
        prob = get_problem(preset, **ovr)
        path = Path(folder) / f"{stem}.qasm"
        export(prob, part, thr, strategy=strategy, fmt=fmt, resolution=res, path=path,
               dialect=rest[0] if rest else "standard", preset={"name": preset, "overrides": ovr})
        out.append(path)
    return out
