"""Every `qtraj ...` command the README shows in a code block runs (or, where it takes
minutes, parses with the real parser or runs size-reduced: listed below with the reason),
and the README's method table lists exactly the options of qtraj.methods.METHODS."""

from __future__ import annotations

import json
import re
import shlex
import time
from pathlib import Path

import pytest

from qtraj.cli import build_parser, main
from qtraj.methods import METHODS, Method

README = Path(__file__).resolve().parents[1] / "README.md"

#: the most seconds one command run here may take (an in-process run cannot be killed: the
#: cap is asserted after it)
CAP_S = 45.0

#: commands that take minutes or need what a test machine lacks: ``("parse", reason)``
#: checks the arguments with the real parser only; ``("reduce", extra, reason)`` runs the
#: command with ``extra`` arguments appended (a smaller size or budget)
EXCLUDED: dict[str, tuple[str, ...]] = {
    "qtraj reproduce": ("parse", "the full reproduction takes about 7 minutes"),
    "qtraj reproduce --quick": ("parse", "a few minutes; tests/test_reproduce.py runs it"),
    "qtraj reproduce --certify": ("parse", "about 25 minutes more"),
    "qtraj solve paper-H --method branch-and-bound": ("reduce", "--levels 21", "paper-H's compile and search "
                                                      "take 10-60 s on 2 shared cores"),
    "qtraj solve paper-A --levels 4,8 --nodes 2 --method durr-hoyer --backend aer --seed 2": (
        "reduce", "--budget 4", "the paper's stopping rule on Aer: about 10 s under load"),
    "qtraj solve paper-A --levels 4,8 --nodes 2 --method durr-hoyer --backend aer --seed 2 --json": (
        "reduce", "--budget 4", "as above"),
    "qtraj solve paper-A --levels 3,4 --nodes 2 --method durr-hoyer --backend aer --seed 2 --noise "
    "depolarizing:0.001 --max-value-bits 4": ("reduce", "--budget 4", "a density-matrix run: about 6 s"),
    "qtraj solve paper-A --levels 3,4 --nodes 2 --method durr-hoyer --backend generic --seed 1": (
        "reduce", "--budget 4", "routed ISA circuits: about 5 s"),
    "qtraj solve paper-A --method quantum-hybrid --backend ideal --seed 1": (
        "reduce", "--samples 500", "the refined stage tabulates Example F's grid: kept short"),
    "qtraj resources paper-A": ("reduce", "--fast --levels 9", "about 36 s on the full grid"),
    "qtraj resources paper-A --json": ("reduce", "--fast --levels 9", "as above"),
    "qtraj resources paper-H --oracle arithmetic --factories 8 --cycle-time 2e-6": (
        "reduce", "--levels 6 --max-circuit-toffolis 0", "paper-H's best two states need its exact search (minutes); "
        "the cost model only (building the circuit takes a minute more)"),
    "qtraj solve paper-D --cluster local:8 --json": ("parse", "starts 8 Dask worker processes (the 'cluster' "
                                                     "extra); tests/test_cluster.py runs clusters"),
    "qtraj solve paper-H --cluster tcp://10.0.0.1:8786": ("parse", "needs a running Dask scheduler"),
    "qtraj solve pwl-50 --method dp --polish --json": ("run", "polish: 1-3 s"),
}


def readme_commands(text: str) -> list[str]:
    """The ``qtraj`` commands in the README's fenced code blocks: continuation lines joined,
    a ``$ `` prompt and trailing ``# comments`` removed, whitespace normalized."""
    out: list[str] = []
    for block in re.findall(r"^```[a-z]*\n(.*?)^```", text, flags=re.S | re.M):
        joined = re.sub(r"\\\n\s*", " ", block)
        for line in joined.splitlines():
            line = line.strip().removeprefix("$ ")
            if line.startswith("qtraj ") or line == "qtraj":
                out.append(" ".join(shlex.split(line, comments=True)))
    return list(dict.fromkeys(out))  # a command shown twice runs once


COMMANDS = readme_commands(README.read_text())


def test_readme_shows_commands_and_every_exclusion_is_one_of_them():
    assert len(COMMANDS) >= 20
    stale = sorted(set(EXCLUDED) - set(COMMANDS))
    assert not stale, f"EXCLUDED names commands the README no longer shows: {stale}"


def _setup(cmd: str, cwd: Path) -> None:
    """What a command needs that an earlier README command made (run here, so that each case
    stands alone)."""
    if cmd.startswith("qtraj decode out/s.json"):
        prior = next(c for c in COMMANDS if c.startswith("qtraj export") and "-o out/s.qasm" in c)
        assert main(shlex.split(prior)[1:]) == 0
        (cwd / "counts.json").write_text(json.dumps({"0000": 7, "1010": 3}))
    if cmd.startswith("qtraj reproduce --render"):
        src = README.parent / "docs" / "data" / "reproduction.json"
        (cwd / "docs" / "data").mkdir(parents=True)
        (cwd / "docs" / "data" / "reproduction.json").write_bytes(src.read_bytes())


@pytest.mark.parametrize("cmd", COMMANDS)
def test_readme_command(cmd, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # files the commands write (out/, moon.png, docs/) land here
    argv = shlex.split(cmd)[1:]
    how = EXCLUDED.get(cmd, ("run",))
    if how[0] == "parse":
        args = build_parser().parse_args(argv)  # exits 2 on a flag that drifted
        assert callable(args.func)
        return
    if how[0] == "reduce":
        argv += shlex.split(how[1])
    _setup(cmd, tmp_path)
    t0 = time.perf_counter()
    try:
        status = main(argv)
    except SystemExit as exc:  # --version, --help
        status = int(exc.code or 0)
    took = time.perf_counter() - t0
    out, err = capsys.readouterr()
    assert status == 0, f"{cmd!r} exited {status}: {err.strip()}"
    assert took < CAP_S, f"{cmd!r} took {took:.0f} s: reduce it in EXCLUDED"
    if "--json" in argv:
        json.loads(out)


def method_options_cell(m: Method) -> str:
    """The README method table's options cell for ``m``: each keyword, with its CLI flag where
    it is not ``--keyword-with-dashes``, ``API only`` where it has none, and its choices."""
    cells = []
    for o in m.options:
        if o.name == "polish":  # every method's: said once above the table
            continue
        notes = []
        if o.name == "client":
            notes.append("CLI: `--cluster`")
        elif o.flag is None:
            notes.append("API only")
        elif o.flag != "--" + o.name.replace("_", "-"):
            notes.append(f"`{o.flag}`")
        if o.choices:
            notes.append(", ".join(f"`{c}`" for c in o.choices))
        cells.append(f"`{o.name}`" + (f" ({'; '.join(notes)})" if notes else ""))
    return ", ".join(cells) or "—"


def test_readme_method_table_is_the_method_table():
    rows = {}
    for line in README.read_text().splitlines():
        m = re.match(r"\| `([\w-]+)`(?: \(the default\))? \| [^|]* \| [^|]* \| (.*) \|$", line)
        if m and (m.group(1) in METHODS or m.group(1) == "auto"):
            rows[m.group(1)] = m.group(2)
    assert set(rows) == {"auto", *METHODS}, "the README's method table must have a row per method, and auto"
    for name, method in METHODS.items():
        assert rows[name] == method_options_cell(method), (
            f"README method table, row {name!r}: expected options cell\n{method_options_cell(method)}")
