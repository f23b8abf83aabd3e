"""SIGTERM is handled like Ctrl-C (status 143, one line, temporary files removed); Ctrl-C
during circuit synthesis is status 130 with one line; ``qtraj reproduce`` publishes its
files as one group, so an interrupted run leaves the previous one whole."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from _signals import sigint_default

ROOT = Path(__file__).resolve().parents[1]


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _finish(proc: subprocess.Popen[bytes], timeout: float = 120) -> str:
    try:
        err = proc.communicate(timeout=timeout)[1]
    finally:  # never leave the child running into the next tests
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return err.decode()


def _leftovers(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


#: the command as ``qtraj`` runs it (``main()`` without argv: the signal handlers installed),
#: with the figure writer sending the process SIGTERM after its first file: the signal lands
#: inside the staging folder of the moon's five figures
_TERM_IN_PLOT = """
import os, signal, sys
import qtraj._io as io
real = io.write_files
def write_files(files, **kw):
    out = real(files, **kw)
    os.kill(os.getpid(), signal.SIGTERM)
    return out
io.write_files = write_files
import qtraj.cli as cli
sys.argv = ["qtraj", "solve", "paper-moon", "--levels", "3", "--method", "exhaustive", "--plot", "m.png"]
cli.main()
"""


def test_sigterm_during_the_figures_is_143_and_leaves_nothing(tmp_path):
    proc = subprocess.Popen([sys.executable, "-c", _TERM_IN_PLOT], cwd=tmp_path, env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=sigint_default)
    err = _finish(proc, timeout=300)
    assert proc.returncode == 143, err[-3000:]
    assert err.strip().splitlines()[-1] == "qtraj: terminated" and "Traceback" not in err, err[-3000:]
    assert len(err.strip().splitlines()) == 1, err
    assert _leftovers(tmp_path) == []  # no .qtraj-XXXX.tmp/, no figure of the five


def test_sigterm_during_a_search_is_143_with_one_line(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "qtraj", "solve", "paper-A", "--levels", "161", "--method", "exhaustive",
                             "--no-progress"],
                            cwd=tmp_path, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=sigint_default)
    time.sleep(4.0)
    proc.send_signal(signal.SIGTERM)
    err = _finish(proc)
    assert proc.returncode == 143, err[-3000:]
    assert err == "qtraj: terminated\n", err[-3000:]


#: the export of a table oracle whose synthesis takes minutes (16 index qubits), Ctrl-C'd
_AFTER_IMPORT = ("import sys; import qtraj.cli as cli, qtraj.quantum.qasm; print('ready', file=sys.stderr, flush=True); "
                 "sys.argv = ['qtraj', *sys.argv[1:]]; cli.main()")


@pytest.mark.parametrize("delay", [2.0, 6.0])
def test_ctrl_c_during_synthesis_is_130_with_one_line(tmp_path, delay):
    proc = subprocess.Popen([sys.executable, "-c", _AFTER_IMPORT, "export", "paper-A", "--levels", "9", "--part",
                             "iterate", "--strategy", "table", "--threshold", "1.01", "-o", "big.qasm"],
                            cwd=tmp_path, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=sigint_default)
    assert proc.stderr is not None
    seen = b""
    while b"ready\n" not in seen:
        chunk = os.read(proc.stderr.fileno(), 4096)
        assert chunk, seen
        seen += chunk
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    err = seen.decode() + _finish(proc)
    assert proc.returncode == 130, err[-3000:]
    assert re.sub(r"^ready\n", "", err) == "qtraj: interrupted\n", err[-3000:]
    assert _leftovers(tmp_path) == []


def test_an_interrupted_reproduction_leaves_the_previous_run_whole(tmp_path, monkeypatch):
    """The figures step is interrupted after drawing its first file: nothing of the new run
    may show beside the previous run's report and data."""
    from qtraj.reproduce import compute

    out = tmp_path / "R1"
    (out / "figures").mkdir(parents=True)
    (out / "data").mkdir()
    old = {"reproduction.md": "old report\n", "data/reproduction.json": "{}\n", "figures/a.png": "old figure",
           "data/bench_cluster.txt": "kept\n"}
    for rel, text in old.items():
        (out / rel).write_text(text)

    class Sections:
        brachistochrone = quantum = isoperimetric = moon = None

    def make_figures(sec, figdir):
        figdir.mkdir(parents=True, exist_ok=True)
        (figdir / "a.png").write_text("new figure")
        raise KeyboardInterrupt

    monkeypatch.setattr(compute, "compute_sections", lambda cfg, log: Sections())
    monkeypatch.setattr(compute, "_resources", lambda cfg, log, sec: None)
    monkeypatch.setattr(compute, "discrepancies", lambda sec: [])
    monkeypatch.setattr("qtraj.reproduce.figures.make_figures", make_figures)
    with pytest.raises(KeyboardInterrupt):
        compute.reproduce(out, quick=True, progress=False)
    assert {rel: (out / rel).read_text() for rel in old} == old
    assert sorted(p.name for p in out.iterdir()) == ["data", "figures", "reproduction.md"]  # no staging folder left
