"""OpenQASM export: round trip into Qiskit, determinism, layouts, the committed reference circuits."""

import hashlib
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from qiskit import transpile
from qiskit.quantum_info import Operator, Statevector
from qiskit_aer import AerSimulator

import qtraj
from qtraj.quantum import problem_cost
from qtraj.quantum.qasm import REFERENCE, build_part, export, export_reference, load_qasm, to_qasm

ROOT = Path(__file__).resolve().parents[1]


def small():
    return qtraj.get_problem("paper-A", levels=[4, 8], nodes=2)


@pytest.mark.parametrize("fmt", ["qasm2", "qasm3"])
def test_round_trip_equivalent(fmt):
    prob = small()
    cost = problem_cost(prob, strategy="table", max_value_bits=4)
    q_y = cost.q_of_cost(1.03)
    # diffusion: compare unitaries (5 qubits), up to the global phase qasm cannot carry
    circ = build_part(cost, "diffusion", None)
    text, _ = to_qasm(circ, fmt)
    assert Operator(load_qasm(text, fmt)).equiv(Operator(circ))
    # oracle (5 + 4 qubits): the full unitary too
    circ = build_part(cost, "oracle", q_y)
    text, _ = to_qasm(circ, fmt)
    back = load_qasm(text, fmt)
    assert back.num_qubits == circ.num_qubits
    assert Operator(back).equiv(Operator(circ))
    assert set(back.count_ops()) <= ({"cx", "u3"} if fmt == "qasm2" else {"cx", "rz", "sx", "x"})


def test_reexport_is_byte_identical(tmp_path):
    prob = small()
    a, ra = export(prob, "iterate", 1.03, strategy="table", fmt="qasm3", path=tmp_path / "a.qasm")
    b, rb = export(prob, "iterate", 1.03, strategy="table", fmt="qasm3", path=tmp_path / "b.qasm")
    assert a == b and (tmp_path / "a.qasm").read_bytes() == (tmp_path / "b.qasm").read_bytes()
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()


def test_reference_circuits_are_current(tmp_path):
    export_reference(tmp_path)
    for stem, *_ in REFERENCE:
        for ext in (".qasm", ".json"):
            committed = ROOT / "circuits" / f"{stem}{ext}"
            assert committed.exists(), f"{committed} missing: run `make circuits`"
            assert committed.read_bytes() == (tmp_path / f"{stem}{ext}").read_bytes(), f"{stem}{ext} is stale: run `make circuits`"


def test_layout_decodes_measured_bitstrings():
    # run the exported search circuit (from its QASM text) on Aer and decode with the JSON layout
    prob = small()
    text, rec = export(prob, "search", 1.03, strategy="table", fmt="qasm2", rotations=1)
    circ = load_qasm(text, "qasm2")
    counts = AerSimulator().run(transpile(circ, AerSimulator()), shots=2000, seed_simulator=3).result().get_counts()
    grid = prob.space.values
    marked_hits = 0
    for bits, n in counts.items():
        b = bits.replace(" ", "")[::-1]  # b[i] = classical bit i = index qubit i
        vals = []
        for var in rec["variables"]:
            code = sum(int(b[q]) << j for j, q in enumerate(var["qubits"]))
            vals.append(var["values"][code])
        assert None not in vals  # unused codes are never measured
        for k, v in enumerate(vals):
            assert np.isclose(grid[k], v).any()
        if prob.cost_values(np.array([vals]))[0] < 1.03:
            marked_hits += n
    cost = problem_cost(prob, strategy="table")
    t = int(cost.marked(cost.q_of_cost(1.03)).sum())
    N = prob.space.size
    theta = np.arcsin(np.sqrt(t / N))
    assert marked_hits / 2000 == pytest.approx(np.sin(3 * theta) ** 2, abs=0.05)
    assert rec["threshold"] == 1.03 and rec["value_register"]["sign_qubit"] == rec["num_qubits"] - 1


def test_cli_export(tmp_path):
    out = tmp_path / "o.qasm"
    p = subprocess.run([sys.executable, "-m", "qtraj", "export", "pwl-small", "--part", "oracle", "--threshold", "1.1",
                        "--levels", "4", "--strategy", "separable", "--resolution", "0.1", "--format", "qasm2", "-o", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    rec = json.loads(out.with_suffix(".json").read_text())
    assert [v["name"] for v in rec["variables"]] == ["y1", "y2", "y3"]
    assert load_qasm(out.read_text(), "qasm2").num_qubits == rec["num_qubits"]
    bad = subprocess.run([sys.executable, "-m", "qtraj", "export", "pwl-small", "--part", "oracle", "-o", str(out)],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "threshold" in bad.stderr


def test_statevector_of_loaded_iterate_matches():
    prob = qtraj.get_problem("pwl-small", levels=4)
    cost = problem_cost(prob, strategy="separable", resolution=0.1)
    circ = build_part(cost, "iterate", cost.q_of_cost(1.06))
    text, _ = to_qasm(circ, "qasm3")
    back = load_qasm(text, "qasm3")
    rng = np.random.default_rng(0)
    n = cost.layout.num_qubits
    psi = rng.normal(size=2**n) + 1j * rng.normal(size=2**n)
    psi /= np.linalg.norm(psi)
    full = np.kron(np.eye(2 ** cost.value_bits)[0], psi)  # index register random, value register |0>
    a = Statevector(full).evolve(circ).data
    b = Statevector(full).evolve(back).data
    ph = np.vdot(a, b)
    assert abs(abs(ph) - 1) < 1e-8  # equal up to a global phase


# ------------------------------------------------ threshold semantics (issue 10, item 7)
def rule_q(prob, rec):
    """The integer cost of every index code, by the stated rule, from the costs alone (no qtraj quantizer).

    Table: ``q = floor((cost - offset) / resolution + 1/2)``; separable: the same per term, each
    term shifted by its minimum. ``None`` for unused codes and infeasible states.
    """
    quant = rec["quantization"]
    off, res = quant["offset"], quant["resolution"]
    names = [v["qubits"] for v in rec["variables"]]
    n = sum(len(q) for q in names)
    out = []
    sep = prob.separable_terms() if quant["strategy"] == "separable" else None
    for code in range(2**n):
        digits = []
        for qs, L in zip(names, prob.space.levels, strict=True):
            d = sum(((code >> q) & 1) << j for j, q in enumerate(qs))
            digits.append(d if d < L else None)
        if None in digits:
            out.append(None)
            continue
        if sep is None:
            c = float(prob.cost(np.array([int(np.dot(digits, prob.space.strides))]))[0])
            if not np.isfinite(c):
                out.append(None)
                continue
            qc = int(np.floor((c - off) / res + 0.5))
            if quant["saturated_above"] is not None:  # costs above it share the top step
                qc = min(qc, int(round((quant["saturated_above"] - off) / res)))
            out.append(qc)
        else:
            const, terms = sep
            tot, ok = 0, True
            for t in terms:
                tab = np.asarray(t.table, dtype=float)
                v = tab[tuple(digits[k] for k in t.variables)]
                if not np.isfinite(v):
                    ok = False
                    break
                tot += int(np.floor((v - tab[np.isfinite(tab)].min()) / res + 0.5))
            out.append(tot if ok else None)
    return out


def rule_q_y(rec, y):
    quant = rec["quantization"]
    lo, hi = quant["threshold_range"]
    if y == math.inf:
        return hi
    return int(min(max(math.floor((y - quant["offset"]) / quant["resolution"] + 0.5), lo - 1), hi))


def rule_marked(q, q_y):
    return np.array([x is not None and x < q_y for x in q])


def oracle_signs_from_qasm(text, fmt, n_index):
    """The phase the loaded file gives each basis state |x>|0> (x over every index code), checked to be +-1."""
    circ = load_qasm(text, fmt)
    sim = AerSimulator(method="statevector")
    t = transpile(circ, sim)
    batch = []
    for x in range(2**n_index):
        qc = circ.copy_empty_like()
        for i in range(n_index):
            if (x >> i) & 1:
                qc.x(i)
        qc.compose(t, inplace=True)
        qc.save_statevector()
        batch.append(qc)
    res = sim.run(batch).result()
    signs = []
    for x in range(2**n_index):
        sv = np.asarray(res.get_statevector(x))
        assert abs(abs(sv[x]) - 1) < 1e-8, (x, sv[x])  # nothing leaks; ancillas back to |0>
        signs.append(sv[x])
    return np.array(signs)  # up to one global phase, which OpenQASM drops


THRESHOLD_CASES = [
    ("paper-A", {"levels": [4, 8], "nodes": 2}, "table", None, 4),
    ("pwl-small", {"levels": 4}, "separable", 0.05, 7),
    ("paper-D3", {"levels": 4}, "table", None, 7),  # infeasible states
]


@pytest.mark.parametrize("preset,ovr,strategy,res,mvb", THRESHOLD_CASES, ids=[c[0] for c in THRESHOLD_CASES])
def test_threshold_rule_on_every_basis_state(preset, ovr, strategy, res, mvb):
    prob = qtraj.get_problem(preset, **ovr)
    _, rec = export(prob, "oracle", 1e9, strategy=strategy, resolution=res, max_value_bits=mvb)
    q = rule_q(prob, rec)
    cost = problem_cost(prob, strategy=strategy, resolution=res, max_value_bits=mvb)
    assert cost.q_of_codes(np.arange(len(q)))[[x is not None for x in q]].tolist() == [x for x in q if x is not None]
    quant = rec["quantization"]
    off, step = quant["offset"], quant["resolution"]
    finite = sorted({x for x in q if x is not None})
    # every grid point, the midpoints between them, just off them, far below, far above, +inf
    ys = [off + step * (k + d) for k in range(finite[0] - 2, finite[-1] + 3) for d in (-0.5, -1e-6, 0.0, 1e-6, 0.25, 0.5)]
    ys += [off - 100.0, off + 1e6, math.inf]
    for y in ys:
        q_y = rule_q_y(rec, y)
        assert cost.q_of_cost(y) == q_y, y
        expect = rule_marked(q, q_y)
        assert np.array_equal(cost.marked(q_y), expect), y
        top = None if quant["saturated_above"] is None else round((quant["saturated_above"] - off) / step)
        if strategy == "table" and math.isfinite(y) and (top is None or q_y <= top):
            # the table form of the rule (below any saturation): cost < offset + (q_Y - 1/2) res
            lay = cost.layout
            c = np.full(len(q), np.inf)
            used = lay.state_of_code(np.arange(len(q)))
            c[used >= 0] = prob.cost(used[used >= 0])
            cut = off + (q_y - 0.5) * step
            near = np.abs(c - cut) < 1e-9 * max(1.0, abs(cut))
            assert np.array_equal(expect[~near], (c < cut)[~near]), y
    # the exported circuit itself, on every basis state, at thresholds that mark some, all, none
    n = cost.layout.num_qubits
    for q_y in (finite[0], (finite[0] + finite[-1]) // 2 + 1, cost.q_hi):
        y = off + step * q_y
        # (OpenQASM 2: the same circuit, and Qiskit reads it in milliseconds, OpenQASM 3 in seconds)
        text, rec_y = export(prob, "oracle", y, strategy=strategy, resolution=res, max_value_bits=mvb, fmt="qasm2")
        assert rec_y["threshold_integer"] == q_y == rule_q_y(rec, y)
        signs = oracle_signs_from_qasm(text, "qasm2", n)
        expect = rule_marked(q, q_y)
        ref = signs[~expect][0]  # QASM drops the global phase: compare with an unmarked code
        np.testing.assert_allclose(signs[~expect] / ref, 1, atol=1e-8)
        np.testing.assert_allclose(signs[expect] / ref, -1, atol=1e-8)
        assert rec_y["marked"]["count"] == int(expect.sum())


def test_threshold_rule_is_stated_once_everywhere():
    from qtraj.cli import build_parser
    from qtraj.quantum.qasm import THRESHOLD_RULE

    formula = "floor((Y - offset) / resolution + 1/2)"
    table = "offset + (q_Y - 1/2) * resolution"
    export_help = next(a for a in build_parser()._subparsers._group_actions[0].choices["export"]._actions
                       if "--threshold" in a.option_strings).help
    readme = (ROOT / "README.md").read_text()
    section = readme[readme.index("### OpenQASM export"):]
    section = section[: section.index("\n## ")]
    for where, text in [("export help", export_help), ("README", section), ("export docstring", export.__doc__),
                        ("THRESHOLD_RULE", THRESHOLD_RULE)]:
        flat = " ".join(text.replace("`", "").split())
        assert formula in flat and table in flat and "q(x) < q_Y" in flat, where
        assert "never marked" in flat, where


def _independent_marked(prob, rec, y):
    return rule_marked(rule_q(prob, rec), rule_q_y(rec, y))


def _true_below(prob, rec, y):
    qs = [v["qubits"] for v in rec["variables"]]
    n = sum(len(q) for q in qs)
    out = []
    for code in range(2**n):
        digits = [sum(((code >> q) & 1) << j for j, q in enumerate(qq)) for qq in qs]
        if any(d >= L for d, L in zip(digits, prob.space.levels, strict=True)):
            out.append(False)
            continue
        c = prob.cost(np.array([int(np.dot(digits, prob.space.strides))]))[0]
        out.append(bool(np.isfinite(c) and c < y))
    return np.array(out)


@pytest.mark.parametrize("entry", [e for e in REFERENCE if e[4] is not None], ids=lambda e: e[0])
def test_reference_circuits_mark_a_proper_subset(entry):
    stem, preset, ovr, part, thr, strategy, res, fmt, *_ = entry
    rec = json.loads((ROOT / "circuits" / f"{stem}.json").read_text())
    prob = qtraj.get_problem(preset, **ovr)
    marked = _independent_marked(prob, rec, thr)
    assert 0 < marked.sum() < prob.space.size, f"{stem}: marks {marked.sum()} of {prob.space.size} states"
    assert rec["marked"]["count"] == marked.sum() and rec["marked"]["states"] == prob.space.size
    # and exactly the states that cost less than the threshold: what a reader expects
    assert np.array_equal(marked, _true_below(prob, rec, thr)), stem
    assert rec["marked"]["cost_below_threshold"] == marked.sum()


def _readme_export_commands():
    """Every ``qtraj export ... --part ...`` in the README: code blocks (continuations joined), inline code, tables."""
    import re

    text = (ROOT / "README.md").read_text().replace("\\\n", " ")
    return [m.group(0).split() for m in re.finditer(r"qtraj export [^`#|\n]*", text) if "--part" in m.group(0)]


def test_readme_export_examples_mark_a_proper_subset():
    import shlex

    from qtraj.cli import _overrides, build_parser

    cmds = _readme_export_commands()
    assert len(cmds) >= 2
    checked = 0
    for argv in cmds:
        args = build_parser().parse_args(shlex.split(" ".join(argv[1:])))
        if args.part == "diffusion" or args.threshold is None:
            continue
        prob = qtraj.get_problem(args.preset, **_overrides(args))
        _, rec = export(prob, "oracle", args.threshold, strategy=args.strategy or "auto", resolution=args.resolution,
                        max_value_bits=args.max_value_bits)
        marked = _independent_marked(prob, rec, args.threshold)
        assert 0 < marked.sum() < prob.space.size, (argv, int(marked.sum()))
        assert np.array_equal(marked, _true_below(prob, rec, args.threshold)), argv
        checked += 1
    assert checked >= 2


def test_the_old_readme_example_marked_nothing_and_the_cli_says_so(tmp_path):
    # the example the README used to give: at resolution 0.05 the cheapest path (1.0375 s) and the
    # next (1.0627 s) share q = 2 and 1.06 rounds to q_Y = 2, so the strict rule marks nothing
    prob = qtraj.get_problem("pwl-small", levels=4)
    _, rec = export(prob, "oracle", 1.06, strategy="separable", resolution=0.05)
    assert rec["threshold_integer"] == 2 and rec["marked"]["count"] == 0 and rec["marked"]["cost_below_threshold"] == 1
    p = subprocess.run([sys.executable, "-m", "qtraj", "export", "pwl-small", "--part", "oracle", "--threshold", "1.06",
                        "--levels", "4", "--strategy", "separable", "--resolution", "0.05", "-o", str(tmp_path / "o.qasm")],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "marks 0 of 64 states" in p.stdout and "marks no state" in p.stderr and "1 states cost less" in p.stderr


# ------------------------------------------------ dialects, inputs, qpy (issues 14, 10 item 6)
def test_braket_dialect_is_the_standard_file_with_braket_names(tmp_path):
    prob = small()
    a, ra = export(prob, "search", 1.03, strategy="table", max_value_bits=4, path=tmp_path / "a.qasm")
    b, rb = export(prob, "search", 1.03, strategy="table", max_value_bits=4, dialect="braket", path=tmp_path / "b.qasm")
    # one layout, but for the seal of its own file (the SHA-256 of a.qasm or b.qasm)
    ja, jb = (json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json"))
    assert ja.pop("file_sha256") == hashlib.sha256(a.encode()).hexdigest()
    assert jb.pop("file_sha256") == hashlib.sha256(b.encode()).hexdigest()
    assert ja == jb and {k: v for k, v in ra.items() if k != "file_sha256"} == {k: v for k, v in rb.items()
                                                                               if k != "file_sha256"}
    assert 'include "stdgates.inc";' in a and "include" not in b
    names = {"cx": "cnot", "sx": "v"}
    expect = []
    for line in a.splitlines():
        if line.startswith("include"):
            continue
        head, sep, rest = line.partition(" ")
        expect.append(names.get(head, head) + sep + rest)
    assert b.splitlines() == expect
    assert {ln.split(" ")[0].split("(")[0].split("[")[0] for ln in b.splitlines()[1:] if "measure" not in ln} <= {
        "bit", "qubit", "cnot", "v", "rz", "x"}
    circ = build_part(problem_cost(prob, strategy="table", max_value_bits=4), "oracle", 3)
    text, _ = to_qasm(circ, "qasm3", "braket")
    assert Operator(load_qasm(text, "qasm3", "braket")).equiv(Operator(circ))
    with pytest.raises(ValueError, match="OpenQASM 3"):
        to_qasm(circ, "qasm2", "braket")
    with pytest.raises(ValueError, match="dialect"):
        to_qasm(circ, "qasm3", "ionq")


@pytest.mark.parametrize("part", ["oracle", "iterate", "search"])
def test_input_threshold_one_file_serves_every_round(part):
    from qtraj.quantum.qasm import bind_threshold

    prob = small()
    cost = problem_cost(prob, strategy="table", max_value_bits=4)
    text, rec = export(prob, part, None, strategy="table", max_value_bits=4, input_threshold=True)
    assert "input float[64] q_y;" in text.splitlines()[:4]
    assert rec["threshold"] is None and rec["threshold_input"]["name"] == "q_y"
    back = load_qasm(text, "qasm3")
    assert [p.name for p in back.parameters] == ["q_y"]
    for q_y in (cost.q_lo - 1, 3, cost.q_hi):
        fixed = build_part(cost, part, q_y)
        if part == "search":
            fixed.remove_final_measurements()
            loaded = bind_threshold(back, q_y)
            loaded.remove_final_measurements()
            a = Statevector(loaded).probabilities_dict()
            b = Statevector(fixed).probabilities_dict()
            assert a.keys() == b.keys() and all(abs(a[k] - b[k]) < 1e-9 for k in a)
        else:
            assert Operator(bind_threshold(back, q_y)).equiv(Operator(fixed)), q_y
    if part == "oracle":  # and the file exported with a fixed threshold is the same circuit
        t2, _ = export(prob, part, cost.offset + 3 * cost.resolution, strategy="table", max_value_bits=4, fmt="qasm2")
        assert Operator(load_qasm(t2, "qasm2")).equiv(Operator(bind_threshold(back, 3)))
    with pytest.raises(ValueError, match="OpenQASM 2"):
        export(prob, part, None, fmt="qasm2", input_threshold=True)
    with pytest.raises(ValueError, match="no threshold"):
        export(prob, part, 1.03, input_threshold=True)


@pytest.mark.parametrize("part", ["oracle", "iterate"])
def test_qpy_round_trip_keeps_the_threshold_parameter(tmp_path, part):
    from qtraj.quantum.qasm import bind_threshold, export_qpy, load_qpy

    prob = small()
    cost = problem_cost(prob, strategy="table", max_value_bits=4)
    rec = export_qpy(prob, part, tmp_path / f"{part}.qpy", strategy="table", max_value_bits=4)
    assert rec["format"] == "qpy" and rec["threshold_input"]["name"] == "q_y"
    assert json.loads((tmp_path / f"{part}.json").read_text()) == rec
    back = load_qpy(tmp_path / f"{part}.qpy")
    assert [p.name for p in back.parameters] == ["q_y"]
    from qiskit.circuit import Parameter

    p = Parameter("q_y")
    original = build_part(cost, part, p)
    rng = np.random.default_rng(1)
    psi = rng.normal(size=2**cost.layout.num_qubits) + 1j * rng.normal(size=2**cost.layout.num_qubits)
    psi = np.kron(np.eye(2**cost.value_bits)[0], psi / np.linalg.norm(psi))
    for q_y in (3, cost.q_hi):
        a = bind_threshold(back, q_y)
        b = original.assign_parameters({p: q_y})
        assert Operator(a).equiv(Operator(b))
        assert Statevector(psi).evolve(a).equiv(Statevector(psi).evolve(b))
    with pytest.raises(ValueError, match="integer"):
        bind_threshold(back, 2.5)


def test_cli_export_max_value_bits_and_dialect(tmp_path):
    prob = small()
    out = tmp_path / "o.qasm"
    p = subprocess.run([sys.executable, "-m", "qtraj", "export", "paper-A", "--levels", "4,8", "--nodes", "2",
                        "--part", "oracle", "--threshold", "1.03", "--strategy", "table", "--max-value-bits", "4",
                        "--dialect", "braket", "-o", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "marks 1 of 32 states" in p.stdout and "(braket)" in p.stdout
    text, rec = export(prob, "oracle", 1.03, strategy="table", max_value_bits=4, dialect="braket",
                       preset={"name": "paper-A", "overrides": {"levels": [4, 8], "nodes": 2}})
    assert out.read_text() == text and json.loads(out.with_suffix(".json").read_text()) == rec
    assert rec["quantization"]["value_bits"] == 4 and rec["source"]["max_value_bits"] == 4
    for bad in (["--dialect", "braket", "--format", "qasm2"], ["--max-value-bits", "1"], ["--input-threshold"]):
        q = subprocess.run([sys.executable, "-m", "qtraj", "export", "paper-A", "--levels", "3", "--nodes", "2",
                            "--part", "oracle", "--threshold", "1.1", "-o", str(out), *bad],
                           capture_output=True, text=True, timeout=300)
        assert q.returncode == 2 and q.stderr.count("\n") == 1, (bad, q.stderr)
