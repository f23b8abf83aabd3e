import json
import subprocess
import sys

import pytest

from qtraj.cli import main

REQUIRED = {"problem", "method", "x", "objective", "fun", "nfev", "oracle_calls", "seed", "wall_time_s"}


def run(*args):
    return subprocess.run([sys.executable, "-m", "qtraj", *args], capture_output=True, text=True, timeout=300)


def test_solve_json_is_one_object():
    p = run("solve", "paper-A", "--method", "exhaustive", "--levels", "6", "--nodes", "3", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)  # exactly one JSON document
    assert REQUIRED <= set(out)
    assert out["problem"] == "paper-A" and out["method"] == "exhaustive" and len(out["x"]) == 3
    assert out["nfev"] == 216 and out["oracle_calls"] == 0


def test_solve_random_seeded_json(capsys):
    assert main(["solve", "paper-A", "--method", "random", "--samples", "200", "--seed", "9", "--json"]) == 0
    a = json.loads(capsys.readouterr().out)
    assert main(["solve", "paper-A", "--method", "random", "--samples", "200", "--seed", "9", "--json"]) == 0
    b = json.loads(capsys.readouterr().out)
    assert a["x"] == b["x"] and a["seed"] == 9 and a["nfev"] == 200


def test_readable_summary_and_list(capsys):
    assert main(["solve", "paper-F"]) == 0
    out = capsys.readouterr().out
    assert "cycloid" in out and "paper reports" in out and "wall time" in out
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name in ("paper-A", "paper-B", "paper-C", "paper-D", "paper-F", "pwl-5"):
        assert name in out
    assert main(["list", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {r["name"]: r["N"] for r in rows}["paper-A"] == 2825761


@pytest.mark.parametrize(
    "args",
    [
        ["solve", "no-such-preset"],
        ["solve", "paper-A", "--method", "bogus"],
        ["solve", "paper-A", "--levels", "x"],
        ["solve", "paper-C"],  # exhaustive refused: too large
        ["solve", "paper-A", "--method", "exhaustive", "--seed", "3"],
        ["frobnicate"],
    ],
)
def test_bad_arguments_exit_nonzero_with_one_line(args):
    p = run(*args)
    assert p.returncode != 0
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "error" in lines[0], p.stderr
    assert p.stdout == ""


def test_solve_plot_writes_pngs(tmp_path):
    out = tmp_path / "fig.png"
    assert main(["solve", "paper-moon", "--levels", "6", "--plot", str(out), "--json"]) == 0
    for suffix in ("", "_h_t", "_v_t", "_h_v", "_m_t"):
        p = tmp_path / f"fig{suffix}.png"
        assert p.exists() and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["solve", "paper-F", "--plot", str(tmp_path / "path.png")]) == 0
    assert (tmp_path / "path.png").stat().st_size > 1000
