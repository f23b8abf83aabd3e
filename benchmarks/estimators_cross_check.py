"""The fault-tolerant cross-check of docs/estimators.md: paper-A's arithmetic-oracle run through qtraj's
model, the Azure Quantum Resource Estimator (qdk) and Qualtran's Gidney-Fowler model, with their own
defaults and aligned to each other.

    PYTHONPATH=src python benchmarks/estimators_cross_check.py [PRESET]   # default paper-A
"""

from __future__ import annotations

import dataclasses
import sys

import qtraj
from qtraj.estimation.estimators import LogicalCounts, aligned_params, physical_estimate
from qtraj.quantum.ft_model import FaultTolerantModel


def main(preset: str = "paper-A") -> None:
    est = qtraj.estimate_resources(preset, "arithmetic")
    o = est.oracles["arithmetic"]
    c = LogicalCounts.from_run(o, "spent")
    print(f"{preset}: {c.logical_qubits} logical qubits, {c.toffolis:.4g} CCZ, {c.rotations:.4g} rotations "
          f"({c.rotation_depth:.4g} deep), {c.t_count:.4g} T, {c.t_per_rotation:g} T per rotation (qtraj), "
          f"calls spent {est.calls['mean_calls_spent']:,.0f}")
    base = FaultTolerantModel()
    azure_like = FaultTolerantModel(cycle_time_s=4e-7, error_budget=1e-3, logical_error_prefactor=0.03, factories=18)
    q_default = physical_estimate(c, "qualtran")
    l1 = int(q_default.assumptions["factory"].split("l1 = ")[1].split(",")[0])
    l2 = int(q_default.assumptions["factory"].split("l2 = ")[1].split(")")[0])
    b0 = physical_estimate(c, "builtin", model=base)
    qualtran_like = FaultTolerantModel(factory_cycles_per_d=5.5 * max(2 * l1 + 1, l2) / b0.code_distance)
    rows = [
        ("builtin, defaults", physical_estimate(c, "builtin", model=base)),
        ("qsharp, defaults (qubit_gate_ns_e3)", physical_estimate(c, "qsharp")),
        ("qualtran, defaults (grid search)", q_default),
        ("qsharp aligned to qtraj (1 factory)", physical_estimate(c, "qsharp", params=aligned_params("qsharp", base))),
        ("qsharp aligned to qtraj, its own factory count",
         physical_estimate(c, "qsharp", params={k: v for k, v in aligned_params("qsharp", base).items() if k != "constraints"})),
        ("builtin with Azure's p, cycle, budget, prefactor, 18 factories", physical_estimate(c, "builtin", model=azure_like)),
        ("  ... and Azure's 3 logical cycles per CCZ",
         physical_estimate(dataclasses.replace(c, depth=3 * c.toffolis), "builtin", model=azure_like)),
        (f"builtin with Qualtran's factory ({5.5 * max(2 * l1 + 1, l2):g} cycles per CCZ)",
         physical_estimate(c, "builtin", model=qualtran_like)),
    ]
    print("| estimator, parameters | wall time (days) | physical qubits | code distance | factories | estimator's own time (s) |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, e in rows:
        print(f"| {name} | {e.wall_time_s / 86400:.4g} | {e.physical_qubits:,} | {e.code_distance} | {e.factories} | "
              f"{e.seconds:.3g} |")


if __name__ == "__main__":
    main(*sys.argv[1:])
