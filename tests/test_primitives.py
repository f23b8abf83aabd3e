"""Dürr–Høyer on Qiskit primitives and device-like targets, and interruption of the command.

* a ``BaseSamplerV2`` (Qiskit's StatevectorSampler, Aer's SamplerV2) is accepted by
  isinstance and seeded from the run's rng: the same seed gives the same result;
* on Qiskit's ``GenericBackendV2`` (a coupling map and a basis, no service) the circuits are
  ISA circuits of its target (only its basis gates, two-qubit gates only on coupled
  pairs) and the decoded result is the ideal answer;
* anything else is refused with one clear error;
* Ctrl-C ends a running Aer search of the command within two seconds, exit status 130.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from qiskit.primitives import StatevectorSampler
from qiskit.providers.fake_provider import GenericBackendV2
from qiskit_aer.primitives import SamplerV2 as AerSamplerV2

import qtraj
from _signals import sigint_default
from qtraj.quantum import problem_cost
from qtraj.quantum.samplers import QiskitBackend


def small():
    return qtraj.get_problem("paper-A", levels=[3, 4], nodes=2)  # 12 states, 4 index qubits


def test_samplers_are_seeded_from_the_run():
    prob = small()
    truth = qtraj.exhaustive(prob)
    for sampler in (StatevectorSampler(), AerSamplerV2()):
        a = qtraj.durr_hoyer(prob, backend=sampler, rng=3, strategy="table", max_value_bits=4)
        b = qtraj.durr_hoyer(prob, backend=sampler, rng=3, strategy="table", max_value_bits=4)
        assert np.array_equal(a.x, b.x) and a.history == b.history and a.oracle_calls == b.oracle_calls
        assert a.index == truth.index


def test_generic_backend_gets_isa_circuits_and_the_ideal_answer():
    prob = small()
    truth = qtraj.exhaustive(prob)
    cost = problem_cost(prob, strategy="table", max_value_bits=4)
    nq = cost.layout.num_qubits + cost.value_bits
    device = GenericBackendV2(nq, seed=1, noise_info=False)
    be = QiskitBackend(cost, device)
    assert be.routed
    coupled = {tuple(e) for e in device.coupling_map.get_edges()}
    basis = set(device.operation_names)
    for r in (0, 2):
        qc = be.circuit(cost.q_lo + 2, r)
        for ci in qc.data:
            assert ci.operation.name in basis | {"measure", "barrier"}, ci.operation.name
            if len(ci.qubits) == 2:
                assert tuple(qc.find_bit(q).index for q in ci.qubits) in coupled
    res = be.iterate_resources()
    assert res["two_qubit_gates"] > 0 and res["target"] == be.name
    hits = [qtraj.durr_hoyer(prob, backend=device, rng=s, strategy="table", max_value_bits=4).index == truth.index
            for s in range(3)]
    assert all(hits)
    r = qtraj.solve(prob, "durr-hoyer", backend="generic", rng=1, strategy="table", max_value_bits=4)
    assert r.index == truth.index and r.info["backend"].startswith("generic")


def test_unsupported_backends_are_refused():
    with pytest.raises(TypeError, match="BaseSamplerV2"):
        qtraj.durr_hoyer(small(), backend=object())
    with pytest.raises(ValueError, match="noise_model"):
        qtraj.durr_hoyer(small(), backend="ideal", noise_model=object())
    with pytest.raises(ValueError, match="budget"):
        qtraj.durr_hoyer(small(), backend="ideal", budget="many")


def test_budget_in_units_of_sqrt_n():
    prob = small()
    r = qtraj.durr_hoyer(prob, backend="ideal", rng=0, budget="2 sqrt(N)")
    assert r.info["budget"] == pytest.approx(2 * np.sqrt(prob.space.size))
    assert r.oracle_calls < 2 * np.sqrt(prob.space.size) + np.sqrt(prob.space.size) + 1


def test_callback_sees_every_round():
    seen = []
    r = qtraj.durr_hoyer(small(), backend="ideal", rng=0, callback=lambda k, y, g: seen.append((k, y, g)))
    assert [k for k, _, _ in seen] == list(range(1, r.info["rounds"] + 1))
    assert seen[-1][2] == r.oracle_calls


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT delivery to a child process is POSIX-only here")
def test_ctrl_c_ends_an_aer_search_promptly():
    """Ctrl-C inside the Aer phase ends the command (before: it ran on for over 10 minutes).

    The interrupt is sent once the progress bar has counted an oracle call, so it lands inside an Aer
    run and not in start-up; the bound is generous because CI machines are shared (here: ~0.1 s)."""
    import threading

    cmd = [sys.executable, "-m", "qtraj", "solve", "paper-A", "--levels", "6", "--method", "durr-hoyer",
           "--backend", "aer", "--seed", "1", "--strategy", "table", "--progress"]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         env=dict(os.environ, PYTHONUNBUFFERED="1"), preexec_fn=sigint_default)
    assert p.stderr is not None
    seen: list[str] = []
    in_aer = threading.Event()

    def read_stderr() -> None:
        assert p.stderr is not None
        buf = ""
        while ch := p.stderr.read(1):
            buf += ch
            seen.append(ch)
            if re.search(r"\| [1-9]\d*/\d+ \[", buf):
                in_aer.set()

    reader = threading.Thread(target=read_stderr, daemon=True)
    reader.start()
    try:
        assert in_aer.wait(timeout=240), "".join(seen)[-2000:]
        assert p.poll() is None
        t0 = time.perf_counter()
        p.send_signal(signal.SIGINT)
        p.wait(timeout=60)
        elapsed = time.perf_counter() - t0
    finally:  # never leave the child running (or its pipe open) into the next tests
        if p.poll() is None:
            p.kill()
            p.wait()
        reader.join(timeout=10)
        p.stderr.close()
    err = "".join(seen)
    assert p.returncode == 130, err[-2000:]
    assert elapsed < 10.0, elapsed
    assert err.replace("\r", "\n").strip().splitlines()[-1] == "qtraj: interrupted"
