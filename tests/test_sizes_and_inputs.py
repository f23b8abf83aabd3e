"""Every size and every numeric option checked before work; every input file parsed
defensively; file pairs that cannot be mixed. The command is run in-process
(``qtraj.cli.main``): the exit status, exactly one stderr line, no traceback."""

from __future__ import annotations

import hashlib
import json
import math
import time
from pathlib import Path

import numpy as np
import pytest

import qtraj
from qtraj import cli
from qtraj._limits import SizeLimitError, _parse_bytes, check_circuit_size
from qtraj._validation import ArgumentTypeError, check_floats
from qtraj.classical import exhaustive
from qtraj.problems.registry import get_problem
from qtraj.quantum.decode import check_layout, decode_counts
from qtraj.quantum.qasm import export, export_qpy, load_qpy


def run(capsys, *args: str) -> tuple[int, str, str]:
    """``qtraj ARGS`` in this process: (status, stdout, the one stderr line or '')."""
    status = cli.main(list(args))
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) <= 1, err
    assert "Traceback" not in err
    return status, out, lines[0] if lines else ""


# ------------------------------------------------------------------ huge N
@pytest.mark.parametrize("method", ["quantum-random", "random"])
@pytest.mark.parametrize("preset", ["paper-C", "pwl-200"])
def test_subset_methods_work_on_grids_past_int64(capsys, preset, method):
    prob = get_problem(preset)
    assert not prob.space.small
    res = qtraj.solve(prob, method, n_samples=12, rng=1, **({"backend": "ideal"} if "quantum" in method else {}))
    assert isinstance(res.index, int) and 0 <= res.index < prob.space.size
    # the reported state is the one the index names, and its cost is that state's cost
    vals = prob.space.to_values(np.array([res.index], dtype=object))[0]
    assert np.allclose(vals, res.x)
    assert res.fun == pytest.approx(prob.accurate_cost(vals), rel=1e-12)


@pytest.mark.parametrize("args", [
    ("export", "pwl-200", "--part", "oracle", "--strategy", "separable", "--threshold", "1.1", "-o", "w.qasm"),
    ("resources", "pwl-200"),
    ("solve", "pwl-200", "--method", "durr-hoyer", "--backend", "ideal"),
])
def test_huge_n_refusals_are_one_line(capsys, tmp_path, monkeypatch, args):
    monkeypatch.chdir(tmp_path)
    status, _, err = run(capsys, *args)
    assert status == 2 and "about 10^458 states need 1,592 index qubits" in err
    assert not list(tmp_path.iterdir())


def test_hybrid_windows_are_checked_before_the_first_stage(capsys):
    for extra, msg in [(("--radius", "1e300", "--step", "1e-300"), "step: the refined grid would have about 2e+300"),
                       (("--step", "1e-300"), "step: the refined grid would have about"),
                       (("--radius", "1,2"), "radius: expected one number or 4 (one per variable), got 2"),
                       (("--radius", "nan"), "radius: expected a finite number > 0.0"),
                       (("--step", "-0.1"), "step: expected a finite number > 0.0")]:
        status, _, err = run(capsys, "solve", "paper-A", "--method", "hybrid", "--samples", "5", "--seed", "1", *extra)
        assert status == 2 and msg in err, err
    t = time.perf_counter()
    status, _, err = run(capsys, "solve", "pwl-200", "--method", "hybrid", "--samples", "5", "--seed", "1")
    assert status == 2 and err.startswith("qtraj: error: refine_budget: the smallest refined grid")
    assert time.perf_counter() - t < 5


def test_refine_never_overflows():
    sp = get_problem("paper-A").space
    with pytest.raises(SizeLimitError, match="levels for variable"):
        sp.refine(0, 1e300, 5e-324, clip=False)
    fine = sp.refine(0, 1e300, 0.5)  # an infinite window, cut to the grid's bounds
    assert all(v.size == 5 for v in fine.values)  # [0, 2] in steps of 0.5


# ------------------------------------------------------------------ every numeric option
@pytest.mark.parametrize("args, msg", [
    (("solve", "paper-I", "--method", "exhaustive", "--max-seconds", "nan"), "max_seconds: expected a finite number > 0.0"),
    (("solve", "paper-I", "--method", "exhaustive", "--max-seconds", "-inf"), "max_seconds: expected a finite number"),
    (("solve", "paper-D", "--method", "exhaustive", "--degree", "1000000"), "degree: expected an integer in [2, 40], got 1000000"),
    (("solve", "paper-D", "--method", "exhaustive", "--degree", "1000"), "degree: expected an integer in [2, 40]"),
    (("solve", "paper-G", "--method", "branch-and-bound", "--chords", "100000000"), "chords: expected an integer in [8, 4096]"),
    (("solve", "paper-G", "--method", "branch-and-bound", "--capacity", "100000000000"), "capacity: expected an integer in [1,"),
    (("solve", "paper-A", "--levels", "3", "--method", "durr-hoyer", "--backend", "ideal", "--budget", "1e300"),
     "budget: at most"),
    (("solve", "paper-A", "--levels", "3", "--method", "durr-hoyer", "--lam", "nan"), "lam: expected a finite number > 1.0"),
    (("solve", "paper-A", "--method", "exhaustive", "--cluster", "local:99999"), "--cluster: expected local:N with 1 <= N <="),
    (("solve", "paper-A", "--method", "exhaustive", "--cluster", "tls://127.0.0.1:1"), "--cluster: tls:// needs"),
    (("solve", "paper-A", "--method", "exhaustive", "--cluster", "tcp://host:99999"), "a port in 1..65535"),
    (("solve", "paper-moon", "--method", "exact", "--strategy", "certify", "--seed-tau", "-1e-3"), "seed_tau: expected"),
])
def test_numeric_options_are_refused_in_one_line_before_work(capsys, args, msg):
    t = time.perf_counter()
    status, _, err = run(capsys, *args)
    assert status == 2 and msg in err, err
    assert time.perf_counter() - t < 10  # before any search (the slow part is building the preset)


def test_options_through_the_api_name_the_option():
    p = get_problem("paper-F", levels=2)
    with pytest.raises(ArgumentTypeError, match="max_seconds: expected a finite number, got '10'"):
        qtraj.solve(p, "exhaustive", max_seconds="10")
    with pytest.raises(ArgumentTypeError, match="max_seconds"):
        exhaustive(p, max_seconds="10")  # the function itself, not only the method table
    with pytest.raises(ValueError, match="max_seconds"):
        exhaustive(p, max_seconds=math.nan)
    with pytest.raises(ValueError, match="capacity"):
        iso = get_problem("paper-G", levels=5)
        qtraj.solve(iso, "branch-and-bound", capacity=10**11)
    assert check_floats("radius", 0.1, 3).tolist() == [0.1, 0.1, 0.1]
    with pytest.raises(ArgumentTypeError):
        check_floats("radius", "0.1", 3)


def test_capacity_memory_is_checked(monkeypatch):
    monkeypatch.setenv("QTRAJ_MAX_MEMORY", "1M")
    iso = get_problem("paper-G", levels=5)
    with pytest.raises(SizeLimitError, match=r"capacity=1,000,000: candidate buffers for"):
        qtraj.solve(iso, "branch-and-bound", capacity=10**6)


@pytest.mark.parametrize("text", ["0.5", "1000", "0.9K", "1e-7G"])
def test_a_memory_limit_below_a_kilobyte_is_refused(text):
    with pytest.raises(ValueError, match="QTRAJ_MAX_MEMORY: expected a size of at least 1 KiB"):
        _parse_bytes(text)


def test_negative_numbers_are_option_values(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, out, err = run(capsys, "export", "pwl-small", "--levels", "3", "--part", "oracle",
                           "--threshold", "-1e-3", "-o", "n.qasm")
    assert status == 0 and "marks 0 of" in out and err == "qtraj: note: the oracle marks no state".replace("qtraj: ", "")
    status, _, err = run(capsys, "export", "pwl-small", "--levels", "3", "--part", "oracle",
                         "--threshold", "-inf", "-o", "m.qasm")
    assert status == 2 and err.startswith("qtraj: error: threshold:")
    assert cli._negative_values(["--radius", "-1,2", "--json", "-o", "x"]) == ["--radius=-1,2", "--json", "-o", "x"]


# ------------------------------------------------------------------ size before work (circuits)
def test_full_paper_a_export_and_aer_run_are_refused_in_under_a_second(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("QTRAJ_MAX_MEMORY", "8G")
    get_problem("paper-A")  # build the preset once (not what is timed)
    import qtraj.quantum.qasm  # noqa: F401  (qiskit imported)

    t = time.perf_counter()
    status, _, err = run(capsys, "export", "paper-A", "--part", "oracle", "--threshold", "1.01", "-o", "big.qasm")
    assert time.perf_counter() - t < 1.0
    assert status == 2 and "a table oracle over 24 index qubits has about 469,762,048 gates" in err
    t = time.perf_counter()
    status, _, err = run(capsys, "solve", "paper-A", "--method", "durr-hoyer", "--backend", "aer", "--seed", "1")
    assert time.perf_counter() - t < 1.0
    assert status == 2 and "circuit needs 31 qubits (24 index + 7 value)" in err
    assert not list(tmp_path.iterdir())


def test_check_circuit_size_counts():
    check_circuit_size(10, 7, table=True, statevector=True, limit=1 << 30)
    with pytest.raises(SizeLimitError, match="statevector"):
        check_circuit_size(26, 7, table=False, statevector=True, limit=1 << 30)  # 2^33 amplitudes: 128 GiB
    with pytest.raises(SizeLimitError, match="4 x 7 value bits x 2"):
        check_circuit_size(22, 7, table=True, limit=1 << 30)  # 1.2e8 gates


def test_separable_oracle_respects_max_value_bits():
    """qiskit-optimization's converter test: 3 binary variables, a penalty of 1e5 (integer terms)."""
    from qtraj.problems.qubo import QUBOProblem
    from qtraj.quantum.encoding import ValueBitsExceeded, problem_cost

    # x0 + x1 + x2 = 1 as a penalty 1e5 (x0 + x1 + x2 - 1)^2, plus the objective x0 + 2 x1 + 3 x2
    P = 1e5
    linear = np.array([1.0, 2.0, 3.0]) - P
    quadratic = 2 * P * np.triu(np.ones((3, 3)), 1)
    prob = QUBOProblem(linear, quadratic, P, name="penalty")
    from qtraj.quantum.encoding import separable_cost
    from qtraj.quantum.layout import ProductLayout

    const, terms = prob.separable_terms()
    lay = ProductLayout(prob.space)
    with pytest.raises(ValueBitsExceeded, match=r"^max_value_bits: the separable oracle's integer terms span"):
        separable_cost(lay, const, terms, None, 7, integers="refuse")
    coarse = separable_cost(lay, const, terms, None, 7, integers="coarse")  # within 7 value bits
    assert coarse.kind == "separable" and coarse.value_bits <= 7 and coarse.resolution > 1
    exact = problem_cost(prob, None, "separable", None, 7)  # asked for by name: exact integers, 21 value bits
    assert exact.resolution == 1 and exact.value_bits > 7
    cost = problem_cost(prob, None, "auto", None, 7)  # auto, 3 index qubits: the table oracle, exact minimum
    assert cost.kind == "table" and cost.value_bits <= 7
    res = qtraj.solve(prob, "durr-hoyer", backend="aer", rng=3)
    V = prob.space.to_values(np.arange(prob.space.size))
    assert res.fun == pytest.approx(float(np.min(prob.cost_values(V))))


# ------------------------------------------------------------------ output paths
def test_a_name_too_long_for_the_file_system_is_bad_usage(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, _, err = run(capsys, "export", "pwl-small", "--levels", "3", "--part", "oracle", "--threshold", "1.1",
                         "-o", "x" * 300 + ".qasm")
    assert status == 2 and "bytes long; this file system allows" in err
    status, _, err = run(capsys, "reproduce", "--render", "--out", "d" * 300)
    assert status == 2 and "bytes long" in err or "not found" in err


def test_moon_panel_files_are_checked_before_the_search(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "m_v_t.png").mkdir()
    t = time.perf_counter()
    status, _, err = run(capsys, "solve", "paper-moon", "--levels", "3", "--method", "exhaustive", "--plot", "m.png")
    assert status == 2 and "m_v_t.png: it is a folder" in err
    assert time.perf_counter() - t < 15  # refused before the search (building the preset is the slow part)
    prob = get_problem("paper-moon", levels=3)
    assert [p.name for p in prob.plot_files("m.png")] == ["m.png", "m_h_t.png", "m_v_t.png", "m_h_v.png", "m_m_t.png"]


# ------------------------------------------------------------------ layouts and pairs
@pytest.fixture
def exported(tmp_path):
    prob = get_problem("pwl-small", levels=3)
    export(prob, "oracle", 1.2, strategy="table", path=tmp_path / "o.qasm",
           preset={"name": "pwl-small", "overrides": {"levels": 3}})
    return tmp_path / "o.qasm", tmp_path / "o.json"


def _tamper(rec, change):
    r = json.loads(json.dumps(rec))
    change(r)
    return r


@pytest.mark.parametrize("change, msg", [
    (lambda r: r["variables"][0].update(stride=0), "variables[0].stride must be 1"),
    (lambda r: r["variables"][1].update(stride=10**30), "variables[1].stride must be 3"),
    (lambda r: r["variables"][0]["values"].__setitem__(0, "a"), "variables[0].values must be finite numbers"),
    (lambda r: r["variables"][0]["values"].__setitem__(0, {"a": 1}), "variables[0].values must be finite numbers"),
    (lambda r: r["variables"][0].update(qubits=[0, 1, 2]), "qubits must be distinct and number 0 .. n-1"),
    (lambda r: r["variables"][0].update(qubits=[0]), "variables[0].qubits 1 qubits hold 2 codes"),
    (lambda r: r["variables"][0].update(qubits=["0", 1]), "variables[0].qubits must be a list of qubit numbers"),
    (lambda r: r.update(num_qubits=10**9), "'num_qubits' must lie in"),
    (lambda r: r.update(variables=[]), "'variables' must be a non-empty list"),
])
def test_decode_refuses_impossible_layouts(capsys, exported, change, msg):
    q, j = exported
    rec = json.loads(j.read_text())
    bad = j.with_name("bad.json")
    bad.write_text(json.dumps(_tamper(rec, change)))
    counts = j.with_name("c.json")
    counts.write_text(json.dumps({"0101": 3}))
    status, out, err = run(capsys, "decode", str(bad), str(counts))
    assert status == 2 and err.startswith(f"qtraj: error: {bad}: malformed layout:") and msg in err, err
    assert out == ""
    with pytest.raises(ValueError, match="malformed layout"):
        check_layout(_tamper(rec, change))


@pytest.mark.parametrize("text, msg", [
    ('{"0101": 1, "0101": 2}', "duplicate key '0101'"),
    ("[" * 100_000 + "]" * 100_000, "nested deeper than 64 levels"),
    ('{"0101": NaN}', "non-JSON number NaN"),
    ('{"0101": "3"}', "shots must be non-negative integers"),
    ('{"0101": {"a": 1}}', "shots must be non-negative integers"),
])
def test_decode_refuses_malformed_counts(capsys, exported, text, msg):
    q, j = exported
    counts = j.with_name("c.json")
    counts.write_text(text)
    status, _, err = run(capsys, "decode", str(j), str(counts))
    assert status == 2 and msg in err, err


def test_a_mixed_pair_is_refused(capsys, exported, tmp_path):
    """Two exports writing o.qasm and o.json at the same moment could leave halves of each."""
    q, j = exported
    prob = get_problem("pwl-small", levels=3)
    export(prob, "diffusion", path=tmp_path / "p.qasm")  # another circuit, same name elsewhere
    counts = tmp_path / "c.json"
    counts.write_text(json.dumps({"010101": 3}))
    rec = json.loads(j.read_text())
    assert rec["file_sha256"] == hashlib.sha256(q.read_bytes()).hexdigest()
    status, out, _ = run(capsys, "decode", str(j), str(counts))
    assert status == 0 and out
    q.write_bytes((tmp_path / "p.qasm").read_bytes())  # the other writer's circuit beside this layout
    status, _, err = run(capsys, "decode", str(j), str(counts))
    assert status == 2 and "the layout belongs to another export than" in err and "file_sha256" in err
    with pytest.raises(ValueError, match="belongs to another export"):
        decode_counts({"010101": 3}, q)


def test_a_mixed_qpy_pair_is_refused(tmp_path):
    prob = get_problem("pwl-small", levels=3)
    export_qpy(prob, "oracle", tmp_path / "a.qpy", 1.2, strategy="table")
    export_qpy(prob, "diffusion", tmp_path / "b.qpy")
    assert load_qpy(tmp_path / "a.qpy").num_qubits > 0
    Path(tmp_path / "a.qpy").write_bytes((tmp_path / "b.qpy").read_bytes())
    with pytest.raises(ValueError, match="belongs to another export"):
        load_qpy(tmp_path / "a.qpy")


# ------------------------------------------------------------------ reproduction data
@pytest.mark.parametrize("change, msg", [
    (lambda d: d.update(moon=5), "'moon' must be a JSON object, got int"),
    (lambda d: d.update(moon=None), "'moon' must be a JSON object, got NoneType"),
    (lambda d: d.update(discrepancies={}), "'discrepancies' must be a JSON array"),
    (lambda d: d["moon"].update({k: [] for k in d["moon"]}), "malformed reproduction data"),
    (lambda d: d["brachistochrone"].update({k: 7 for k in d["brachistochrone"]}), "malformed reproduction data"),
])
def test_render_refuses_tampered_reproduction_data(capsys, tmp_path, change, msg):
    root = Path(__file__).resolve().parents[1]
    data = json.loads((root / "docs" / "data" / "reproduction.json").read_text())
    change(data)
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "reproduction.json").write_text(json.dumps(data))
    status, _, err = run(capsys, "reproduce", "--render", "--out", str(tmp_path))
    assert status == 2 and msg in err, err
    assert not (tmp_path / "reproduction.md").exists()
