"""Decode measured counts with an exported circuit's JSON layout: states, node values, costs.

:func:`decode_counts` takes counts from anywhere -- a Qiskit ``Counts`` or ``BitArray``, a
``{bitstring: shots}`` mapping in the bit order the layout states (``msb-first``, Qiskit's:
the rightmost character is bit 0; ``lsb-first``, Braket's ``measurement_counts``), or
``{int: shots}`` -- and the layout (:func:`~qtraj.quantum.qasm.export`'s record, or the
path of its ``.json`` file), and returns every measured index code with its state, node
values, cost and whether the oracle marks it, most frequent first, and the shots that fell
on unused codes. Costs come from ``problem`` when given, else from the preset the layout
names in ``source`` (files written by ``qtraj export``), else are left out.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..problems.base import Problem

BIT_ORDERS = ("msb-first", "lsb-first")


@dataclass(frozen=True)
class Outcome:
    """One measured index code."""

    code: int  #: the index register's code (bit i = index qubit i)
    shots: int
    state: int | None  #: index into the problem's search space; ``None`` for an unused code
    values: tuple[Any, ...] | None  #: the free variables' values (node values); ``None`` if unused
    cost: float | None  #: the state's cost (``inf``: infeasible); ``None`` if unknown or unused
    marked: bool | None  #: whether the layout's oracle marks it; ``None`` if unknown

    def to_dict(self) -> dict[str, Any]:
        cost = self.cost
        return {"code": self.code, "shots": self.shots, "state": self.state,
                "values": None if self.values is None else list(self.values),
                "cost": None if cost is None else (cost if math.isfinite(cost) else str(cost)),
                "marked": self.marked}


@dataclass(frozen=True)
class Decoded:
    """What :func:`decode_counts` returns."""

    problem: str
    outcomes: tuple[Outcome, ...]  #: most frequent first (ties: smaller code first)
    shots: int
    unused_shots: int  #: shots on codes that stand for no state
    marked_shots: int | None  #: shots on marked states (``None``: no threshold or no costs)
    names: tuple[str, ...]  #: the free variables' names
    threshold: float | None
    threshold_integer: int | None

    @property
    def marked_fraction(self) -> float | None:
        return None if self.marked_shots is None or self.shots == 0 else self.marked_shots / self.shots

    def to_dict(self) -> dict[str, Any]:
        return {"problem": self.problem, "shots": self.shots, "unused_shots": self.unused_shots,
                "marked_shots": self.marked_shots, "marked_fraction": self.marked_fraction,
                "threshold": self.threshold, "threshold_integer": self.threshold_integer,
                "variables": list(self.names), "outcomes": [o.to_dict() for o in self.outcomes]}

    def lines(self, top: int | None = None) -> list[str]:
        """A readable table, most frequent first (``top``: only the first rows)."""
        head = f"{self.problem}: {self.shots:,} shots, {sum(o.state is not None for o in self.outcomes)} states measured, "
        head += f"{self.unused_shots:,} on unused codes"
        if self.marked_shots is not None:
            head += (f"; marked (q(x) < q_y = {self.threshold_integer}): {self.marked_shots:,} shots "
                     f"({self.marked_shots / max(self.shots, 1):.4f})")
        out = [head]
        rows = [("shots", "fraction", "code", "state", ", ".join(self.names) or "values", "cost", "marked")]
        shown = self.outcomes if top is None else self.outcomes[:top]
        for o in shown:
            vals = "unused code" if o.values is None else ", ".join(_num(v) for v in o.values)
            rows.append((f"{o.shots:,}", f"{o.shots / max(self.shots, 1):.4f}", str(o.code),
                         "-" if o.state is None else str(o.state), vals,
                         "-" if o.cost is None else _num(o.cost), "-" if o.marked is None else ("yes" if o.marked else "no")))
        widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
        for r in rows:
            out.append("  " + "  ".join(c.rjust(w) if i in (0, 1, 2, 3) else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths, strict=True))).rstrip())
        if top is not None and len(self.outcomes) > top:
            out.append(f"  ... {len(self.outcomes) - top} more codes")
        return out


def _num(v: Any) -> str:
    if isinstance(v, (list, tuple)):
        return "(" + ", ".join(_num(x) for x in v) + ")"
    f = float(v)
    return f"{f:.10g}" if math.isfinite(f) else str(f)


#: the most index qubits a layout may declare (a code is a Python int, but a layout beyond
#: this cannot come from a circuit qtraj can build)
MAX_LAYOUT_QUBITS = 63


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v: Any) -> bool:
    return (isinstance(v, (int, float)) and not isinstance(v, bool)) and math.isfinite(v)


def check_layout(rec: Any, where: str = "layout") -> dict[str, Any]:
    """The fields of a layout that :func:`decode_counts` reads, checked: a ``ValueError`` in one
    line naming ``where`` and the field for a layout that cannot be one (a stride of 0 or one
    that does not follow from the registers' values, values that are not numbers, qubit lists
    that are not distinct qubits 0..n-1 or hold more codes than values, a packed register whose
    states and values differ in length)."""
    def bad(field: str, why: str) -> ValueError:
        return ValueError(f"{where}: malformed layout: {field} {why}")

    if not isinstance(rec, Mapping):
        raise ValueError(f"{where}: not a qtraj layout (expected a JSON object)")
    variables = rec.get("variables")
    if not isinstance(variables, list) or not variables:
        raise bad("'variables'", "must be a non-empty list of registers")
    seen: list[int] = []
    packed = False
    stride_expected = 1
    for k, v in enumerate(variables):
        f = f"variables[{k}]"
        if not isinstance(v, Mapping) or not isinstance(v.get("name"), str):
            raise bad(f, "must be an object with a name")
        qubits, values = v.get("qubits"), v.get("values")
        if not isinstance(qubits, list) or not all(_is_int(q) and q >= 0 for q in qubits):
            raise bad(f"{f}.qubits", "must be a list of qubit numbers (integers >= 0)")
        if not isinstance(values, list):
            raise bad(f"{f}.values", "must be a list")
        seen.extend(qubits)
        if len(seen) > MAX_LAYOUT_QUBITS:
            raise bad("'variables'", f"declare more than {MAX_LAYOUT_QUBITS} index qubits")
        if "states" in v:
            packed = True
            states = v["states"]
            if len(variables) != 1:
                raise bad("'variables'", "a packed register (with 'states') must be the only register")
            if not isinstance(states, list) or not all(s is None or (_is_int(s) and s >= 0) for s in states):
                raise bad(f"{f}.states", "must be a list of state indices (integers >= 0) or null")
            if len(states) != len(values) or len(states) > 2 ** len(qubits):
                raise bad(f"{f}.states", f"has {len(states)} entries for {len(values)} values and "
                          f"{len(qubits)} qubits")
            for i, val in enumerate(values):
                if val is not None and not (isinstance(val, list) and all(_is_num(x) for x in val)):
                    raise bad(f"{f}.values[{i}]", "must be a list of finite numbers (a state's values) or null")
            continue
        stride = v.get("stride")
        if not _is_int(stride):
            raise bad(f"{f}.stride", f"must be an integer, got {stride!r}")
        used = [x for x in values if x is not None]
        if not all(_is_num(x) for x in used) or not used:
            raise bad(f"{f}.values", "must be finite numbers (null for unused codes), at least one")
        if len(values) > 2 ** len(qubits) or len(used) > 2 ** len(qubits):
            raise bad(f"{f}.qubits", f"{len(qubits)} qubits hold {2 ** len(qubits)} codes, fewer than the "
                      f"{len(values)} values")
        if stride != stride_expected:
            raise bad(f"{f}.stride", f"must be {stride_expected} (the product of the earlier registers' levels), "
                      f"got {stride}")
        stride_expected *= len(used)
    if sorted(seen) != list(range(len(seen))):
        raise bad("'variables'", "qubits must be distinct and number 0 .. n-1 (the file's first qubits)")
    if packed and not isinstance(variables[0].get("states"), list):  # pragma: no cover - checked above
        raise bad("variables[0].states", "must be a list")
    for key in ("source", "counts", "quantization", "value_register"):
        if rec.get(key) is not None and not isinstance(rec[key], Mapping):
            raise bad(repr(key), "must be a JSON object")
    for key in ("num_qubits", "threshold_integer"):
        val = rec.get(key)
        if val is not None and not _is_int(val):
            raise bad(repr(key), f"must be an integer, got {val!r}")
    n_total = rec.get("num_qubits")
    if n_total is not None and not len(seen) <= n_total <= 4096:
        raise bad("'num_qubits'", f"must lie in [{len(seen)}, 4096] (the index qubits and the value register), "
                  f"got {n_total}")
    if rec.get("threshold") is not None and not isinstance(rec.get("threshold"), (int, float, str)):
        raise bad("'threshold'", "must be a number")
    sha = rec.get("file_sha256")
    if sha is not None and not (isinstance(sha, str) and len(sha) == 64):
        raise bad("'file_sha256'", "must be a SHA-256 in hex")
    return dict(rec)


def circuit_file_of(layout_path: str | Path, rec: Mapping[str, Any]) -> Path:
    """The circuit file a layout file describes: ``FILE.qasm`` (or ``.qpy``) beside ``FILE.json``."""
    p = Path(layout_path)
    return p.with_suffix(".qpy" if rec.get("format") == "qpy" else ".qasm")


def verify_pair(layout_path: str | Path, rec: Mapping[str, Any]) -> None:
    """Refuse (``ValueError``, one line) a layout whose circuit file beside it is not the one it
    was written with: the layout records the file's SHA-256 (``file_sha256``), so a reader never
    takes halves of two different exports (two writers, or a copy of one file only). Layouts
    written before the hash existed, or without their circuit file, are not checked."""
    from .._io import sha256_hex

    sha = rec.get("file_sha256")
    f = circuit_file_of(layout_path, rec)
    if sha is None or not f.is_file():
        return
    if sha256_hex(f.read_bytes()) != sha:
        raise ValueError(f"{layout_path}: the layout belongs to another export than {f} (its file_sha256 does "
                         "not match): the pair was mixed by two writers or a partial copy; export again")


def load_layout(layout: Mapping[str, Any] | str | Path) -> dict[str, Any]:
    """A layout record, or read from its ``.json`` file (``.qasm``/``.qpy``: the ``.json`` beside it),
    checked (:func:`check_layout`) and, for a file, matched to its circuit file (:func:`verify_pair`)."""
    if isinstance(layout, Mapping):
        return check_layout(layout)
    from .._io import read_json

    p = Path(layout)
    if p.suffix != ".json":
        p = p.with_suffix(".json")
    rec = check_layout(read_json(p), str(p))
    verify_pair(p, rec)
    return rec


def _counts_items(counts: Any) -> list[tuple[str | int, int]]:
    if hasattr(counts, "get_counts") and not isinstance(counts, Mapping):  # BitArray (msb-first strings)
        counts = counts.get_counts()
    if not isinstance(counts, Mapping):
        raise TypeError(f"counts: expected a mapping of bitstrings to shots or a BitArray, got {type(counts).__name__}")
    items: list[tuple[str | int, int]] = []
    for k, v in counts.items():
        n = int(v)
        if n != v or n < 0:
            raise ValueError(f"counts: shots must be non-negative integers, got {v!r} for {k!r}")
        if isinstance(k, (int, np.integer)):
            items.append((int(k), n))
        elif isinstance(k, str):
            items.append((k, n))
        else:
            raise TypeError(f"counts: keys must be bitstrings or integers, got {k!r}")
    return items


def _bits(key: str | int, order: str, n_index: int, n_total: int) -> int:
    """The integer whose bit i is measured bit i."""
    if isinstance(key, int):
        if key < 0:
            raise ValueError(f"counts: negative key {key}")
        return key
    s = key.replace(" ", "").replace("_", "")
    if s.startswith("0x"):
        return int(s, 16)
    if not s or set(s) - {"0", "1"}:
        raise ValueError(f"counts: {key!r} is not a bitstring")
    if len(s) not in (n_index, n_total):
        raise ValueError(f"counts: {key!r} has {len(s)} bits; the layout measures {n_index} index qubits"
                         + (f" (or all {n_total} qubits)" if n_total != n_index else ""))
    return int(s if order == "msb-first" else s[::-1], 2)


def _rebuild(rec: Mapping[str, Any], problem: Problem | None, quantize: bool) -> tuple[Problem | None, Any]:
    """The problem (given, or rebuilt from the layout's preset) and its quantized cost, if known."""
    src = rec.get("source") or {}
    if problem is None and src.get("preset"):
        from ..problems.registry import get_problem

        problem = get_problem(src["preset"], **(src.get("overrides") or {}))
    if problem is None:
        return None, None
    if problem.name != rec.get("problem"):
        raise ValueError(f"layout: made for problem {rec.get('problem')!r}, not {problem.name!r}")
    grids = [v["values"] for v in rec["variables"] if "stride" in v]
    if grids and len(grids) == problem.space.ndim:
        for k, g in enumerate(grids):
            vals = [x for x in g if x is not None]
            if len(vals) != problem.space.levels[k] or not np.allclose(vals, problem.space.values[k]):
                raise ValueError(f"layout: variable {k}'s values differ from problem {problem.name!r}'s grid")
    cost = None
    if quantize and "strategy" in src:
        from .encoding import problem_cost

        cost = problem_cost(problem, None, src["strategy"], src.get("resolution"), int(src.get("max_value_bits", 7)))
        if cost.describe() != rec.get("quantization"):
            raise ValueError("layout: the rebuilt quantization differs from the layout's (different problem or version)")
    return problem, cost


def decode_counts(counts: Any, layout: Mapping[str, Any] | str | Path, *, problem: Problem | None = None,
                  bit_order: str | None = None, q_y: int | None = None) -> Decoded:
    """Decode ``counts`` into states, node values and costs with an exported circuit's ``layout``.

    ``counts``: ``{bitstring: shots}`` (bit order ``bit_order``, default the layout's
    ``counts.bit_order``, ``msb-first``), ``{int: shots}``, a Qiskit ``Counts`` or a
    ``BitArray`` (its ``get_counts()``). A key holds the index qubits (``meas`` of a search
    circuit), or every qubit of the file (the value register's bits are then ignored).
    ``problem``: the problem the file was exported from; default: the preset the layout
    records (``source.preset``), if any. Without one, costs and marks are ``None``.
    ``q_y``: the integer threshold the file ran with, for files exported with an input
    threshold (default: the layout's ``threshold_integer``).
    """
    rec = load_layout(layout)
    order = bit_order or (rec.get("counts") or {}).get("bit_order", "msb-first")
    if order not in BIT_ORDERS:
        raise ValueError(f"bit_order: expected one of {', '.join(BIT_ORDERS)}, got {order!r}")
    variables = rec["variables"]
    index_qubits = sorted(q for v in variables for q in v["qubits"])
    n_index = len(index_qubits)
    if index_qubits != list(range(n_index)):
        raise ValueError("layout: the index qubits are not the file's first qubits")
    n_total = rec.get("num_qubits")  # null or absent: the index qubits alone (check_layout allows both)
    n_total = int(n_total) if n_total is not None and rec.get("part") != "search" else n_index
    if q_y is None:
        q_y = rec.get("threshold_integer")
    elif rec.get("threshold_integer") is not None and int(q_y) != rec["threshold_integer"]:
        raise ValueError(f"q_y: the file was exported with threshold_integer {rec['threshold_integer']}, not {q_y}")
    else:
        lo, hi = (rec.get("quantization") or {}).get("threshold_range", (None, None))
        if lo is not None and not lo - 1 <= int(q_y) <= hi:
            raise ValueError(f"q_y: the oracle is defined for integer thresholds in [{lo - 1}, {hi}], got {q_y}")
    prob, cost = _rebuild(rec, problem, q_y is not None)
    marked_codes = cost.marked(int(q_y)) if cost is not None and q_y is not None else None
    per_code: dict[int, int] = {}
    for key, n in _counts_items(counts):
        code = _bits(key, order, n_index, n_total) & ((1 << n_index) - 1)
        per_code[code] = per_code.get(code, 0) + n
    outcomes = []
    for code, n in sorted(per_code.items(), key=lambda kv: (-kv[1], kv[0])):
        state: int | None
        values: tuple[Any, ...] | None
        if "states" in variables[0]:  # packed: one register over a list of states
            v = variables[0]
            state = v["states"][code] if code < len(v["states"]) else None
            values = None if state is None else tuple(v["values"][code])
        else:
            state, vals = 0, []
            for v in variables:
                c = sum(((code >> q) & 1) << j for j, q in enumerate(v["qubits"]))
                val = v["values"][c] if c < len(v["values"]) else None
                if val is None:
                    state = None
                    break
                vals.append(val)
                state += c * int(v["stride"])
            values = None if state is None else tuple(vals)
        mk = None if marked_codes is None else bool(marked_codes[code])
        outcomes.append(Outcome(code, n, state, values, None, mk))
    if prob is not None:
        used = [i for i, o in enumerate(outcomes) if o.state is not None]
        if used:
            costs = np.asarray(prob.cost(np.array([outcomes[i].state for i in used], dtype=np.int64)), dtype=float)
            for i, c_val in zip(used, costs, strict=True):
                outcomes[i] = replace(outcomes[i], cost=float(c_val))
    shots = sum(per_code.values())
    unused = sum(o.shots for o in outcomes if o.state is None)
    marked_shots = None if marked_codes is None else sum(o.shots for o in outcomes if o.marked)
    return Decoded(rec.get("problem", "?"), tuple(outcomes), shots, unused, marked_shots,
                   tuple(v["name"] for v in variables), rec.get("threshold"), q_y)


__all__ = ["BIT_ORDERS", "Decoded", "Outcome", "decode_counts", "load_layout", "check_layout", "verify_pair"]
