"""The reliability issue's cases, run as a new user runs them: the ``qtraj`` command in a
fresh process. Each row checks the exit status, that an error is exactly one line on
stderr (no traceback, no warnings), and what is left on disk. The file-system and Ctrl-C
cases, which need their own set-up, are in tests/test_cli_files.py; the API-level checks
behind these rows are in tests/test_limits.py, tests/test_infeasible.py and
tests/test_properties.py."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest


@dataclass(frozen=True)
class Case:
    case: str              # the issue's numbered case
    args: tuple[str, ...]
    status: int
    stderr: str | None     # a substring of the one stderr line (None: stderr must be empty)


CASES = [
    # 1. memory and hangs from sizes nobody checked
    Case("1 dp on 3e9 levels (was: killed at 24 GB)", ("solve", "pwl-small", "--levels", "3000000000", "--method", "dp"),
         2, "levels: at most 16,777,216 per variable, got 3,000,000,000"),
    Case("1 random on 2^31+1 levels (was: hang)", ("solve", "paper-F", "--levels", "2147483649", "--method", "random",
                                                   "--samples", "3", "--seed", "1"), 2, "levels: at most 16,777,216"),
    Case("1 dp whose pair tables do not fit", ("solve", "pwl-small", "--levels", "1000000", "--method", "dp"),
         2, "dp over levels=1,000,000 needs about"),
    Case("1 top-k 1e8 for 16 states (was: 1.9 GB)", ("solve", "paper-F", "--levels", "2", "--top-k", "100000000"), 0, None),
    Case("1 top-k 1e9 for 16 states (was: hang)", ("solve", "paper-F", "--levels", "2", "--top-k", "1000000000"), 0, None),
    Case("1 200 Lagrange nodes (was: OverflowError)", ("solve", "paper-A", "--nodes", "200"), 2,
         "nodes: at most 40 free nodes for a global polynomial path"),
    Case("1 100 Lagrange nodes (was: 205 lines of RankWarning)", ("solve", "paper-A", "--nodes", "100"), 2,
         "nodes: at most 40 free nodes"),
    Case("1 1000 Lagrange nodes (was: > 2 minutes)", ("solve", "paper-A", "--nodes", "1000"), 2, "nodes: at most 40"),
    Case("1 exhaustive on 201^199 states (was: OverflowError)", ("solve", "pwl-200", "--method", "exhaustive"), 2,
         "about 10^458 states (201^199) would take longer than the age of the universe"),
    # 4. no feasible state: one outcome, exit status 1 (a result, not a usage error)
    Case("4 moon levels 2, exhaustive: no feasible state", ("solve", "paper-moon", "--levels", "2"), 1, None),
    Case("4 moon levels 2, hybrid (was: a3 = -15.25, status 0)", ("solve", "paper-moon", "--levels", "2", "--method",
                                                                  "hybrid", "--seed", "1", "--samples", "4"), 1, None),
    # 7. smaller gaps
    Case("7 --nodes 2.5 (was: one node at x = 2.5)", ("solve", "paper-A", "--nodes", "2.5"), 2,
         "argument --nodes: expected a node count (an integer) or comma-separated abscissae"),
    Case("7 --levels 2.5", ("solve", "paper-A", "--levels", "2.5"), 2, "argument --levels: expected an integer"),
    Case("7 NaN threshold (was: reported as -inf)", ("export", "pwl-small", "--levels", "3", "--part", "oracle",
                                                     "--threshold", "nan", "-o", "n.qasm"), 2, "threshold"),
    Case("7 infinite resolution (was: a degenerate oracle)", ("export", "pwl-small", "--levels", "3", "--part", "oracle",
                                                              "--threshold", "1.1", "--resolution", "inf", "-o", "r.qasm"),
         2, "resolution"),
    Case("7 zero resolution", ("export", "pwl-small", "--levels", "3", "--part", "oracle", "--threshold", "1.1",
                               "--resolution", "0", "-o", "r.qasm"), 2, "resolution"),
    Case("7 Aer refusal names qubits and memory as the README does", ("solve", "paper-A", "--method", "durr-hoyer",
                                                                      "--backend", "aer"), 2,
         "circuit needs 31 qubits (24 index + 7 value): a statevector of 32 GiB"),
    Case("7 unknown backend", ("solve", "paper-F", "--method", "durr-hoyer", "--backend", "fake_nowhere"), 2,
         "no fake device 'fake_nowhere'"),
    Case("7 a device name as --noise points to --backend", ("solve", "paper-F", "--method", "durr-hoyer", "--noise",
                                                            "fake_guadalupe"), 2, "use --backend fake_guadalupe instead"),
    Case("7 a flag that does not apply is usage, not a TypeError", ("solve", "paper-H", "--method", "branch-and-bound",
                                                                    "--seed", "1"), 2, "--seed does not apply"),
]


def run(args: tuple[str, ...], cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONWARNINGS="default")  # any warning would show on stderr
    return subprocess.run([sys.executable, "-m", "qtraj", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300, env=env)


@pytest.mark.parametrize("c", CASES, ids=[c.case for c in CASES])
def test_issue_case(c: Case, tmp_path: Path) -> None:
    p = run(c.args, tmp_path)
    assert p.returncode == c.status, (p.returncode, p.stderr[-2000:])
    err = p.stderr.strip()
    if c.stderr is None:
        assert "Traceback" not in err and "Warning" not in err, err[-2000:]
    else:
        assert len(err.splitlines()) == 1, err[-2000:]
        assert c.stderr in err, err
        assert err.startswith("qtraj"), err
    assert sorted(os.listdir(tmp_path)) == [], "nothing may be left on disk"  # no output files asked for


def test_no_feasible_state_says_so_in_the_summary_and_the_json(tmp_path: Path) -> None:
    p = run(("solve", "paper-moon", "--levels", "2", "--json"), tmp_path)
    assert p.returncode == 1
    out = json.loads(p.stdout)
    assert out["success"] is False and out["message"] == "no feasible state exists on this grid"
    p = run(("solve", "paper-moon", "--levels", "2"), tmp_path)
    assert "note           no feasible state exists on this grid" in p.stdout


def test_hybrid_answers_stay_inside_the_grid_bounds(tmp_path: Path) -> None:
    # was: --levels 6 --samples 50 gave a2 = -0.01, outside [-15, -0.1], with status 0 and no note
    p = run(("solve", "paper-moon", "--levels", "6", "--method", "hybrid", "--seed", "1", "--samples", "50", "--json"),
            tmp_path)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert all(-15.0 - 1e-12 <= v <= -0.1 + 1e-12 for v in out["x"]), out["x"]
    # a state of the refined grid (step 0.01 here too, but offset from the original levels): it says so
    assert out["info"]["on_original_grid"] is False
    assert out["message"].startswith("x is a state of the refined grid") and "inside the original bounds" in out["message"]


def test_a_run_without_a_seed_records_one_that_repeats_it(tmp_path: Path) -> None:
    # was: seed null
    args = ("solve", "paper-F", "--method", "random", "--samples", "40", "--json")
    a = json.loads(run(args, tmp_path).stdout)
    assert isinstance(a["seed"], int)
    b = json.loads(run((*args, "--seed", str(a["seed"])), tmp_path).stdout)
    assert (b["x"], b["fun"], b["seed"]) == (a["x"], a["fun"], a["seed"])
