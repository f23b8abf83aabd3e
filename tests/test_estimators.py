"""The same logical counts through qtraj's fault-tolerant model, the Azure Quantum Resource Estimator (qdk)
and Qualtran's Gidney-Fowler model: each external answer checked against the estimator's own published
formulas, and the side-by-side in the estimate and on the command line."""

from __future__ import annotations

import json
import math

import pytest

import qtraj
from qtraj.cli import main
from qtraj.estimation.estimators import (
    LogicalCounts,
    aligned_params,
    physical_estimate,
    side_by_side,
)
from qtraj.quantum.ft_model import FaultTolerantModel

#: paper-A's arithmetic-oracle run (the issue's cross-check): 414 logical qubits, 38,950 calls x 7.82e5 CCZ,
#: 24 rotations per call
PAPER_A = LogicalCounts(logical_qubits=414, toffolis=38950 * 7.82e5, rotations=38950 * 24, rotation_depth=38950 * 24)


def test_builtin_is_the_fault_tolerant_model():
    m = FaultTolerantModel(factories=3)
    c = LogicalCounts(logical_qubits=50, toffolis=1e8, t_count=1e6, rotations=1e4, rotation_depth=1e3, t_per_rotation=40,
                      nonclifford_depth=2e7, depth=5e8)
    got = physical_estimate(c, "builtin", model=m)
    ft = m.run_time(logical_qubits=50, t_count=1e6 + 1e4 * 40, toffolis=1e8, nonclifford_depth=2e7, depth=5e8)
    assert (got.wall_time_s, got.physical_qubits, got.code_distance, got.factories) == (
        ft.wall_time_s, ft.physical_qubits, ft.code_distance, 3)
    with pytest.raises(ValueError, match="estimator: unknown 'azure'"):
        physical_estimate(c, "azure")
    with pytest.raises(TypeError, match="counts: expected LogicalCounts"):
        physical_estimate({"logical_qubits": 5}, "builtin")  # type: ignore[arg-type]


def test_qsharp_follows_its_documented_layout_and_cycle():
    pytest.importorskip("qdk.estimator", reason="the Azure Quantum Resource Estimator is the 'estimators' extra (qdk)")
    e = physical_estimate(PAPER_A, "qsharp")
    r = e.raw
    Q = PAPER_A.logical_qubits
    # PSSPC layout (Beverland et al. 2022, arXiv:2211.07629, App. D): 2Q + ceil(sqrt(8Q)) + 1 logical qubits
    assert r["algorithmic_logical_qubits"] == 2 * Q + math.ceil(math.sqrt(8 * Q)) + 1
    # qubit_gate_ns_e3: a logical cycle is (4 x 50 ns + 2 x 100 ns) x d; the run is logical depth x cycle
    assert r["logical_cycle_ns"] == 400 * e.code_distance
    assert e.wall_time_s == pytest.approx(r["logical_depth"] * r["logical_cycle_ns"] * 1e-9, rel=1e-12)
    # a CCZ consumes 4 T states, a rotation numTsPerRotation
    assert r["t_states"] == 4 * PAPER_A.toffolis + PAPER_A.rotations * e.assumptions["t_per_rotation"]
    assert e.assumptions["error_budget"] == 1e-3 and e.factories > 1
    assert e.physical_qubits == r["physical_qubits_factories"] + r["physical_qubits_algorithm"]
    # the depth is at least 3 logical cycles per CCZ: never faster than that at its cycle
    assert e.wall_time_s >= 3 * PAPER_A.toffolis * r["logical_cycle_ns"] * 1e-9
    # aligned with qtraj's model: 1 us code cycles, one factory, qtraj's prefactor and budget
    a = physical_estimate(PAPER_A, "qsharp", params=aligned_params("qsharp"))
    assert a.raw["logical_cycle_ns"] == pytest.approx(1000 * a.code_distance)
    assert a.factories == 1 and a.assumptions["error_budget"] == 1e-2
    assert a.wall_time_s > e.wall_time_s  # one 15-to-1 factory cannot keep pace with 3e10 CCZ


def test_qualtran_is_gidney_fowler_factory_limited():
    pytest.importorskip("qualtran.surface_code", reason="Qualtran's surface-code models are the 'estimators' extra")
    c = LogicalCounts(logical_qubits=100, toffolis=1e9)
    e = physical_estimate(c, "qualtran")
    assert e.raw["failure_prob"] <= 1e-2
    fac = e.assumptions["factory"]
    l1, l2 = (int(x) for x in fac.split("l1 = ")[1].split(")")[0].split(", l2 = "))
    # Gidney & Fowler 2019: one CCZ per 5.5 x max(2 l1 + 1, l2) cycles, 1 us each, one factory
    assert e.wall_time_s == pytest.approx(1e9 * 5.5 * max(2 * l1 + 1, l2) * 1e-6, rel=1e-6)
    # footprint: the factory (6 level-1 units and one level-2 unit) plus the data block
    assert e.physical_qubits > 6 * 4 * 8 * 2 * l1**2 + 4 * 8 * 2 * l2**2
    two = physical_estimate(c, "qualtran", params={"n_factories": 2})
    assert two.wall_time_s < e.wall_time_s and two.factories == 2


def test_side_by_side_in_the_estimate_and_the_command_line(capsys):
    pytest.importorskip("qdk.estimator", reason="the Azure Quantum Resource Estimator is the 'estimators' extra (qdk)")
    pytest.importorskip("qualtran.surface_code", reason="Qualtran's surface-code models are the 'estimators' extra")
    p = qtraj.get_problem("paper-G", levels=21)
    est = qtraj.estimate_resources(p, "arithmetic", classical=0.01, estimator=["qsharp", "qualtran"])
    o = est.oracles["arithmetic"]
    both = side_by_side(LogicalCounts.from_run(o, "spent"), ("qsharp", "qualtran"))
    for name, e in both.items():
        got = o.external[name]["spent"]
        assert got["wall_time_s"] == e.wall_time_s and got["physical_qubits"] == e.physical_qubits
    assert main(["resources", "paper-G", "--levels", "21", "--oracle", "arithmetic", "--estimator", "qsharp", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["oracles"]["arithmetic"]["external"]["qsharp"]["spent"]["code_distance"] >= 3
    assert main(["resources", "paper-G", "--levels", "21", "--oracle", "arithmetic", "--estimator", "qualtran"]) == 0
    assert "qualtran: wall time" in capsys.readouterr().out
    assert main(["resources", "pwl-small", "--estimator", "azure"]) == 2
    err = capsys.readouterr().err.strip()
    assert "estimator: unknown 'azure'" in err and "\n" not in err
