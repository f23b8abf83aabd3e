"""Seconds per Grover iterate of the arithmetic oracle on Aer MPS, against N, beside the table oracle.

For each instance: qubits, gates of the iterate, seconds per iterate (wall and CPU seconds of
this process, Aer's threads included: on a shared machine the CPU figure is the honest one;
``--iterates`` iterates from ``A|0>`` at one threshold, after one warm-up iterate) and the largest bond dimension of the
saved states between iterates ("bond") and once U has computed the cost inside the first
iterate ("bond in"), for each qubit order of the MPS chain; then the table oracle's iterate on a
statevector (qtraj's AerBackend, its default diagonal form) for the same instance.

Instances: paper-A (``--preset paper-A``, when the family declares the capability
``"arithmetic"``) at ``--levels``, and without it the linear test cost of the test suite
(``tests/_reversible.py``: controlled constant additions and a comparison).

    PYTHONPATH=src python benchmarks/bench_arithmetic_mps.py --levels 2,3,4 --orders spectral,natural
    PYTHONPATH=src python benchmarks/bench_arithmetic_mps.py --preset linear --levels 4,8
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np


def _linear(levels: int, nodes: int):  # the test suite's cost, as a stand-in family
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from _reversible import linear_problem

    weights = (3, 5, 7, 11, 13)[:nodes]
    w = max(6, math.ceil(math.log2(sum(weights) * levels + 2)) + 1)
    return linear_problem((levels,) * nodes, weights, 1, w, 2**w - 3)


def _problem(preset: str, levels: int, nodes: int):
    if preset == "linear":
        return _linear(levels, nodes)
    from qtraj.problems.registry import get_problem

    return get_problem(preset, levels=levels, nodes=nodes)


def _threshold(problem, rc) -> int:
    """A threshold that marks about a quarter of the states (sampled, for the timing only)."""
    rng = np.random.default_rng(0)
    states = rng.integers(0, problem.space.size, size=min(64, problem.space.size))
    vals = sorted(v for s in states if (v := rc.emulate([int(d) for d in problem.space.digits(np.array([s]))[0]])) is not None)
    return int(vals[len(vals) // 4]) + 1 if vals else 2**rc.word_bits


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--preset", default="paper-A")
    ap.add_argument("--levels", default="2,3,4")
    ap.add_argument("--nodes", type=int, default=2)
    ap.add_argument("--orders", default="spectral,natural")
    ap.add_argument("--iterates", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--no-table", action="store_true")
    args = ap.parse_args()
    from qtraj.quantum.arithmetic import arithmetic_cost
    from qtraj.quantum.arithmetic_aer import ArithmeticAerBackend
    from qtraj.quantum.encoding import problem_cost
    from qtraj.quantum.layout import ProductLayout
    from qtraj.quantum.samplers import AerBackend

    print(f"{'instance':<22} {'N':>6} {'order':<9} {'qubits':>6} {'gates':>7} {'build s':>8} {'s/iterate':>10} {'cpu s/it':>9} {'bond':>5} {'bond in':>7}")
    for L in (int(x) for x in args.levels.split(",")):
        problem = _problem(args.preset, L, args.nodes)
        if args.preset != "linear" and not problem.supports("arithmetic"):
            print(f"{args.preset}: no capability 'arithmetic' on this branch; use --preset linear")
            return
        rc = arithmetic_cost(problem)
        lay = ProductLayout(problem.space)
        t = _threshold(problem, rc)
        name = f"{args.preset} L={L} n={args.nodes}"
        for order in args.orders.split(","):
            t0 = time.perf_counter()
            be = ArithmeticAerBackend(rc, lay, "matrix_product_state", order=order, max_parallel_threads=args.threads)
            build = time.perf_counter() - t0
            be.probabilities(t, 1)  # warm-up: A, the threshold and one iterate
            s0, c0, i0 = be.simulate_time_s, be.simulate_cpu_s, be.iterates_simulated
            be.probabilities(t, 1 + args.iterates)
            per = (be.simulate_time_s - s0) / (be.iterates_simulated - i0)
            cpu = (be.simulate_cpu_s - c0) / (be.iterates_simulated - i0)
            print(f"{name:<22} {problem.space.size:>6} {order:<9} {be.num_qubits:>6} {be.iterate_gates:>7} "
                  f"{build:>8.2f} {per:>10.3f} {cpu:>9.3f} {be.max_bond_dimension:>5} {be.max_bond_after_compute:>7}", flush=True)
        if not args.no_table:
            t0 = time.perf_counter()
            cost = problem_cost(problem, lay, "table")
            tab = AerBackend(cost, max_parallel_threads=args.threads)
            q = int(np.quantile(cost.q_of_codes(lay.valid_codes()), 0.25)) + 1
            tab.probabilities(q, 1)
            build = time.perf_counter() - t0
            t1, c1 = time.perf_counter(), time.process_time()
            tab.probabilities(q, 1 + args.iterates)
            per = (time.perf_counter() - t1) / args.iterates
            cpu = (time.process_time() - c1) / args.iterates
            print(f"{name:<22} {problem.space.size:>6} {'table/sv':<9} {tab.num_qubits:>6} {'':>7} {build:>8.2f} "
                  f"{per:>10.4f} {cpu:>9.4f}", flush=True)


if __name__ == "__main__":
    main()
