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


def test_version_prints_the_version(capsys):
    import qtraj

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"qtraj {qtraj.__version__}"


def _actions(parser):
    """Every argument of every subcommand: (command, action)."""
    import argparse

    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                for a in sub._actions:
                    yield name, a
        else:
            yield "qtraj", action


def test_every_argument_has_a_help_line_and_a_plain_metavar():
    from qtraj.cli import build_parser

    actions = list(_actions(build_parser()))
    assert len(actions) > 60
    for command, a in actions:
        assert a.help, f"qtraj {command}: {a.option_strings or a.dest} has no help line"
        meta = a.metavar if isinstance(a.metavar, str) else ""
        assert not meta.startswith("OPT_") and meta not in ("RNG", "N_SAMPLES"), (command, a.option_strings, meta)
    helps = {tuple(a.option_strings): a for c, a in actions if c == "solve"}
    assert helps[("--seed",)].metavar == "SEED" and helps[("--backend",)].metavar == "BACKEND"
    assert helps[("--device",)].metavar == "{cpu,gpu}"


def test_method_auto_is_the_default_and_solves_the_presets_that_had_none(capsys):
    from qtraj.methods import choose_method
    from qtraj.problems.registry import get_problem

    assert main(["solve", "pwl-20", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["method"] == "dp" and rec["info"]["method_auto"].startswith("chose dp")
    assert main(["solve", "pwl-20", "--method", "dp", "--json"]) == 0  # the same answer as naming dp
    assert json.loads(capsys.readouterr().out)["x"] == rec["x"]
    # the moon landing and Example I: their own exact searches (too slow to run here)
    assert choose_method(get_problem("paper-moon"))[0] == "exact"
    assert choose_method(get_problem("paper-I"))[0] == "branch-and-bound"
    assert choose_method(get_problem("paper-A"))[0] == "exhaustive"
    # a small grid of any family: exhaustive (quick), and the same optimum as the family's exact search
    small = get_problem("paper-moon", levels=8)
    assert choose_method(small)[0] == "exhaustive"
    import qtraj

    assert tuple(qtraj.solve(small).x) == tuple(qtraj.solve(small, "exact").x)
    # a flag the chosen method does not take: one line naming the choice
    assert main(["solve", "pwl-20", "--seed", "1"]) == 2
    err = capsys.readouterr().err
    assert "--seed does not apply to method 'dp'" in err and "--method auto chose dp" in err


def test_list_has_no_none_and_one_notation_for_n(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "None" not in out
    line = next(t for t in out.splitlines() if t.startswith("pwl-50 "))
    assert "7.19e+112" in line and len(line.split()[1]) < 12
    assert "Ex. D (remark, cubic)" in next(t for t in out.splitlines() if t.startswith("paper-D3 "))
    assert main(["solve", "pwl-50", "--method", "dp"]) == 0
    assert "N = 7.19e+112 states" in capsys.readouterr().out


def test_notice_after_speaks_only_when_it_takes_long(capsys):
    import time

    from qtraj.cli import notice_after

    with notice_after(5.0, "slow"):
        pass
    assert capsys.readouterr().err == ""
    with notice_after(0.05, "qtraj: still working"):
        time.sleep(0.3)
    err = capsys.readouterr().err.splitlines()
    assert err[0] == "qtraj: still working" and err[1].startswith("qtraj: done in ")


def test_noise_model_text_puts_errors_on_the_gates_the_docstring_names():
    from qtraj.cli import noise_model_from_text

    model = noise_model_from_text("depolarizing:0.01")
    assert set(model.noise_instructions) == {"cx", "sx", "x"}  # rz is virtual: noiseless
