"""Fuzzing the ``qtraj`` command's contract (hypothesis, derandomized, bounded examples).

Over the numeric options of every command and over the JSON inputs of ``decode``: the
exit status is 0, 1 or 2; stderr holds at most one line and never a traceback (an
exception escaping :func:`qtraj.cli.main` fails the test with its own); nothing but the
requested outputs is left on disk (no temporary files); the same arguments give the same
result again. Most examples run the command in-process (``qtraj.cli.main(argv)``: the
same code as the command, minus the interpreter start); a few run it as a fresh process.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qtraj import cli

ROOT = Path(__file__).resolve().parents[1]


def props(n: int) -> settings:
    return settings(max_examples=n, derandomize=True, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.function_scoped_fixture])


#: numbers as a user types them: ordinary, huge, tiny, negative, non-finite, malformed
NUMBER_TEXT = st.one_of(
    st.integers(-10**6, 10**6).map(str),
    st.integers(-10**40, 10**40).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["nan", "-nan", "inf", "-inf", "1e309", "-1e309", "0", "-0", "1e-320", "5e-324", "0x10", "1_000",
                     "abc", "", " ", "1,2", "1,,2", "-1,2,3,4", "1e3", "2.5", "--", "-"]),
)

def num(*typical: str) -> st.SearchStrategy[str]:
    """A value of one option: mostly a plausible one (so that whole commands run), else any
    :data:`NUMBER_TEXT`."""
    good = st.sampled_from(typical)
    return st.one_of(good, good, good, good, NUMBER_TEXT)


#: the only stdout lines that may differ between two runs of the same arguments
_TIMING = re.compile(r"time|wall|per_s|_s\"|measured|\d s\b|\ds\b")


def _contract(tmp: Path, argv: list[str], outputs: set[str] = frozenset()) -> tuple[int, list[str], str]:
    """Run ``argv`` twice in ``tmp``; check the contract; return (status, stdout lines, stderr)."""
    results = []
    for _ in range(2):
        from contextlib import redirect_stderr, redirect_stdout
        from io import StringIO

        out, err = StringIO(), StringIO()
        cwd = os.getcwd()
        os.chdir(tmp)
        try:
            with redirect_stdout(out), redirect_stderr(err):
                try:
                    status = cli.main(argv)
                except SystemExit as exc:  # argparse's own usage errors
                    status = int(exc.code) if isinstance(exc.code, int) else 2
        finally:
            os.chdir(cwd)
        e = err.getvalue()
        assert status in (0, 1, 2), (argv, status, e)
        lines = [ln for ln in e.splitlines() if ln.strip()]
        assert len(lines) <= 1 + (status == 0), (argv, e)  # a success may add one "wrote ..." or note line
        assert "Traceback" not in e and "Warning" not in e, (argv, e)
        left = {p.name for p in tmp.iterdir()}
        assert left <= set(outputs), (argv, left)
        assert not any(n.startswith(".") for n in left), (argv, left)
        results.append((status, [ln for ln in out.getvalue().splitlines() if not _TIMING.search(ln)], e))
    assert results[0] == results[1], argv
    for p in tmp.iterdir():
        p.unlink()
    return results[0]


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


@props(30)
@given(samples=num("5", "20", "512", "100000"), radius=num("0.1", "0.5", "2", "1e300"),
       step=num("0.05", "0.2", "1e-3", "0.5"), seed=st.integers(0, 3))
def test_fuzz_hybrid_windows(work, samples, radius, step, seed):
    # --max-seconds 2: a fine window is a valid request for a long exhaustive stage; refused here
    _contract(work, ["solve", "pwl-small", "--levels", "3", "--method", "hybrid", "--seed", str(seed),
                     "--samples", samples, "--radius", radius, "--step", step, "--max-seconds", "2"])


@props(30)
@given(max_seconds=num("1", "60", "1e9", "1e-9"), top_k=num("1", "3", "1000000000"),
       finalists=num("1", "16", "10000"), chunk=num("1", "7", "4096"))
def test_fuzz_exhaustive_options(work, max_seconds, top_k, finalists, chunk):
    _contract(work, ["solve", "pwl-small", "--levels", "3", "--method", "exhaustive", "--json",
                     "--max-seconds", max_seconds,
                     "--top-k", top_k, "--finalists", finalists, "--chunk-size", chunk])


@props(30)
@given(lam=num("1.34", "1.1", "8"), budget=num("10", "0", "3 sqrt(N)", "1000"), samples=num("4", "27", "1000"),
       bits=num("3", "7", "12"),
       method=st.sampled_from(["durr-hoyer", "quantum-random"]))
def test_fuzz_quantum_options(work, lam, budget, samples, bits, method):
    argv = ["solve", "pwl-small", "--levels", "3", "--method", method, "--backend", "ideal", "--seed", "1",
            "--lam", lam, "--max-value-bits", bits]
    argv += ["--budget", budget] if method == "durr-hoyer" else ["--samples", samples]
    _contract(work, argv)


@props(25)
@given(threshold=num("1.2", "-1e-3", "inf", "1e300"), resolution=num("0.01", "0.1", "1e-12"),
       bits=num("3", "7", "20"), levels=num("2", "3", "2,3,2"))
def test_fuzz_export_numbers(work, threshold, resolution, bits, levels):
    _contract(work, ["export", "pwl-small", "--levels", levels, "--part", "oracle", "--threshold", threshold,
                     "--resolution", resolution, "--max-value-bits", bits, "-o", "f.qasm"], {"f.qasm", "f.json"})


@props(20)
@given(chords=num("8", "32", "4096"), capacity=num("1", "64", "512"), depth=num("0", "2", "6"),
       tau=num("0", "1e-9", "0.005"))
def test_fuzz_branch_and_bound_options(work, chords, capacity, depth, tau):
    _contract(work, ["solve", "paper-G", "--levels", "5", "--method", "branch-and-bound", "--chords", chords,
                     "--capacity", capacity, "--root-depth", depth, "--tau", tau])


@props(15)
@given(precision=num("1e-10", "1e-3"), cycle=num("1e-6", "1e-3"), rate=num("1e-3", "1e-4"),
       budget=num("1e-2", "0.5"), factories=num("1", "4"))
def test_fuzz_resources_options(work, precision, cycle, rate, budget, factories):
    _contract(work, ["resources", "pwl-small", "--levels", "3", "--oracle", "separable", "--fast",
                     "--precision", precision, "--cycle-time", cycle, "--error-rate", rate,
                     "--error-budget", budget, "--factories", factories])


# ---------------------------------------------------------------- JSON inputs
JSON = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70), st.floats(allow_nan=False),
              st.text(max_size=8)),
    lambda children: st.one_of(st.lists(children, max_size=4), st.dictionaries(st.text(max_size=6), children, max_size=4)),
    max_leaves=20,
)


@pytest.fixture(scope="module")
def layout(tmp_path_factory):
    from qtraj.problems.registry import get_problem
    from qtraj.quantum.qasm import export

    folder = tmp_path_factory.mktemp("layout")
    _, rec = export(get_problem("pwl-small", levels=3), "oracle", 1.2, strategy="table")
    return rec, folder


def _paths(obj, prefix=()):
    """Every (path, value) inside a JSON value."""
    yield prefix, obj
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _paths(v, (*prefix, i))


@props(60)
@given(data=st.data())
def test_fuzz_decode_layouts_and_counts(layout, data):
    rec, folder = layout
    rec = json.loads(json.dumps(rec))
    paths = [p for p, _ in _paths(rec) if p]
    for _ in range(data.draw(st.integers(0, 3))):  # replace a few values anywhere in a valid layout
        path = data.draw(st.sampled_from(paths))
        node = rec
        try:
            for key in path[:-1]:
                node = node[key]
            node[path[-1]] = data.draw(JSON)
        except (KeyError, IndexError, TypeError):
            pass
    counts = data.draw(st.one_of(
        st.dictionaries(st.text(alphabet="01 x_", max_size=8), st.integers(-2, 10**6), max_size=4),
        JSON))
    d = folder / "case"
    d.mkdir(exist_ok=True)
    (d / "l.json").write_text(json.dumps(rec))
    (d / "c.json").write_text(json.dumps(counts))
    status, _, _ = _contract(d, ["decode", str(d / "l.json"), str(d / "c.json")], {"l.json", "c.json"})
    assert status in (0, 2)


@pytest.mark.parametrize("text", ["{", "[]", "null", '{"a": 1, "a": 2}', "[" * 5000 + "]" * 5000, "\udcff",
                                  '{"variables": NaN}', "1e999"])
def test_fuzz_decode_unparseable_files(tmp_path, text):
    (tmp_path / "l.json").write_bytes(text.encode("utf-8", "surrogateescape"))
    (tmp_path / "c.json").write_text("{}")
    status, _, _ = _contract(tmp_path, ["decode", "l.json", "c.json"], {"l.json", "c.json"})
    assert status == 2


# ---------------------------------------------------------------- a few fresh processes
@pytest.mark.parametrize("args, status", [
    (["solve", "pwl-small", "--levels", "3", "--method", "hybrid", "--radius", "-inf"], 2),
    (["solve", "pwl-small", "--levels", "3", "--method", "exhaustive", "--max-seconds", "nan"], 2),
    (["solve", "pwl-small", "--levels", "3", "--method", "random", "--samples", "-5", "--seed", "1"], 2),
])
def test_fuzz_cases_as_fresh_processes(tmp_path, args, status):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    r = subprocess.run([sys.executable, "-m", "qtraj", *args], cwd=tmp_path, env=env, capture_output=True,
                       text=True, timeout=300)  # (the repeat is checked in-process above)
    assert r.returncode == status, r.stderr
    assert len(r.stderr.strip().splitlines()) <= 1 and "Traceback" not in r.stderr, r.stderr
    assert {p.name for p in tmp_path.iterdir()} <= {"f.qasm", "f.json"}
