"""The polynomial brachistochrone's reversible cost circuit: counts, and seconds per U on Aer MPS.

    python benchmarks/bench_reversible_cost.py [--preset paper-A] [--levels 4] [--nodes 2]
        [--quad-points 32] [--fraction-bits F] [--gates G] [--order register|chain|both]

Builds ``problem.reversible_cost(fraction_bits=F)`` (default: the a-priori rule), prints its
qubits and gate counts, then runs ``U`` (or its first ``G`` gates, ``--gates``; the time per
gate is what a prefix measures, its extrapolation to the whole ``U`` is printed beside it) on
``AerSimulator(method="matrix_product_state")`` over the uniform superposition of the index
codes (H on every index qubit), in the register order of the circuit and/or relabelled by
``mps_order()`` (:func:`qtraj.reversible.chain_order`). One JSON line per run.
"""

from __future__ import annotations

import argparse
import json
import time

from qiskit import QuantumCircuit
from qiskit_aer import AerSimulator

from qtraj.problems import get_problem
from qtraj.reversible import PermutationProgram, compile_permutation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="paper-A")
    ap.add_argument("--levels", type=int, default=4)
    ap.add_argument("--nodes", type=int, default=2)
    ap.add_argument("--quad-points", type=int, default=32)
    ap.add_argument("--fraction-bits", type=int, default=None)
    ap.add_argument("--gates", type=int, default=0, help="run only the first G gates of U (0: all)")
    ap.add_argument("--order", choices=("register", "chain", "both"), default="both")
    a = ap.parse_args()
    problem = get_problem(a.preset, levels=a.levels, nodes=a.nodes, quad_points=a.quad_points)
    t = time.perf_counter()
    rc = problem.reversible_cost(fraction_bits=a.fraction_bits)
    prog = compile_permutation(rc.compute())
    build = time.perf_counter() - t
    n = prog.num_qubits
    print(json.dumps({"problem": problem.name, "levels": a.levels, "nodes": a.nodes, "quad_points": a.quad_points,
                      "fraction_bits": rc.fraction_bits, "qubits": n, "U": prog.counts(), "build_s": round(build, 1)}),
          flush=True)
    ops = prog.ops[: a.gates] if a.gates > 0 else prog.ops
    orders = []
    if a.order in ("register", "both"):
        orders.append(("register", list(range(n)), 0.0))
    if a.order in ("chain", "both"):
        t = time.perf_counter()
        orders.append(("chain", rc.mps_order(), time.perf_counter() - t))
    for name, order, order_s in orders:
        pos = [0] * n
        for i, q in enumerate(order):
            pos[q] = i
        body = PermutationProgram(n, tuple((tuple(pos[c] for c in cs), vs, pos[tq]) for cs, vs, tq in ops))
        qc = QuantumCircuit(n)
        for i in range(rc.n_index):
            qc.h(pos[i])
        qc.compose(body.to_circuit(), inplace=True)
        qc.measure_all()
        t = time.perf_counter()
        AerSimulator(method="matrix_product_state").run(qc, shots=1).result()
        dt = time.perf_counter() - t
        per = dt / len(ops)
        print(json.dumps({"order": name, "gates": len(ops), "seconds": round(dt, 2), "ms_per_gate": round(1e3 * per, 3),
                          "seconds_per_U_extrapolated": round(per * len(prog.ops), 1), "order_s": round(order_s, 1)}),
              flush=True)


if __name__ == "__main__":
    main()
