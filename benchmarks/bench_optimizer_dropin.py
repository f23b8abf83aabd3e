"""DurrHoyerOptimizer against GroverOptimizer on qiskit-optimization's own test programs.

    python benchmarks/bench_optimizer_dropin.py [--seeds 5] [--quick] [--threads 1] [--json PATH]

The programs are those of tests/test_optimization.py (qiskit-optimization's GroverOptimizer,
MinimumEigenOptimizer and converter tests), each solved with the same ``solve(qp)`` call by

* ``gas``: ``GroverOptimizer(m, num_iterations=8, sampler=qiskit_aer.primitives.SamplerV2(seed),
  pass_manager=preset level 1 for AerSimulator)``, seeded by ``algorithm_globals.random_seed``,
  as in the peer's tests; ``m`` is the peer test's ``num_value_qubits`` where it has one, else
  the smallest width that never wraps (brute force over the converted QUBO);
* ``dh``: ``DurrHoyerOptimizer(sampler="aer", seed=seed)`` (qtraj's Aer backend);
* ``dh-v2``: ``DurrHoyerOptimizer(sampler=<the same Aer SamplerV2>, pass_manager=<the same>)``.

For every program and tool: the median wall time of ``solve`` (construction, transpilation and
simulation included) over the seeds, and the hit rate (runs whose ``fval`` is the exact optimum,
from qiskit-optimization's ``NumPyMinimumEigensolver``). Then the time ratios dh/gas per program
and their median. One run; the machine's load moves absolute times, the ratios share it.
GroverOptimizer is not run where it needs more than ``--max-gas-qubits`` qubits (the penalty-1e5
QUBO: 3 keys + 21 value qubits).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
import warnings
from pathlib import Path


def _args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--seeds", type=int, default=5, help="runs per program and tool (default 5)")
    p.add_argument("--quick", action="store_true", help="2 seeds, the GroverOptimizer programs only")
    p.add_argument("--threads", type=int, default=1, help="OpenMP threads for Aer (default 1)")
    p.add_argument("--max-gas-qubits", type=int, default=16, help="skip GroverOptimizer above this width")
    p.add_argument("--json", help="write the measurements to this file")
    return p.parse_args()


ARGS = _args() if __name__ == "__main__" else argparse.Namespace(seeds=2, quick=True, threads=1, max_gas_qubits=16,
                                                                  json=None)
os.environ["OMP_NUM_THREADS"] = str(ARGS.threads)
warnings.filterwarnings("ignore", category=DeprecationWarning)
warnings.filterwarnings("ignore", message=".*pass_manager.*")

import itertools  # noqa: E402

import numpy as np  # noqa: E402

try:
    from qiskit.transpiler import generate_preset_pass_manager
    from qiskit_aer import AerSimulator
    from qiskit_aer.primitives import SamplerV2
    from qiskit_optimization.algorithms import GroverOptimizer, MinimumEigenOptimizer
    from qiskit_optimization.converters import QuadraticProgramToQubo
    from qiskit_optimization.minimum_eigensolvers import NumPyMinimumEigensolver
    from qiskit_optimization.utils import algorithm_globals
except ImportError as exc:  # pragma: no cover
    sys.exit(f"bench_optimizer_dropin: needs qiskit-optimization (pip install qtraj[optimization]): {exc}")

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from qtraj.optimization import DurrHoyerOptimizer  # noqa: E402
from qtraj.quantum.encoding import twos_complement_bits  # noqa: E402
from test_optimization import PROGRAMS  # noqa: E402  (the ported programs, one definition)

#: num_value_qubits of the peer's GroverOptimizer tests
PEER_M = {"gas_int_zero": 1, "gas_int_simple": 4, "gas_int_simple_maximize": 4, "gas_int_paper_example": 6,
          "gas_bit_ordering": 3, "gas_samples": 8}


def gas_value_qubits(qp) -> int:
    """Smallest two's-complement width for ``f(x) - t`` of the converted QUBO, every x and reachable t."""
    qubo = QuadraticProgramToQubo().convert(qp)
    n = qubo.get_num_vars()
    f = np.array([qubo.objective.evaluate(np.array(x, dtype=float)) for x in itertools.product((0, 1), repeat=n)])
    lo = float(f.min()) - max(0.0, float(f.max()))
    hi = float(f.max()) - min(0.0, float(f.min()))
    return twos_complement_bits(int(math.floor(lo)), int(math.ceil(hi)))


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def main() -> None:
    pm = generate_preset_pass_manager(optimization_level=1, target=AerSimulator().target)
    names = [n for n in PROGRAMS if n.startswith("gas_")] if ARGS.quick else list(PROGRAMS)
    seeds = range(2 if ARGS.quick else ARGS.seeds)
    rows = []
    print(f"{'program':<30} {'vars':>4} {'m_gas':>5}  {'dh s':>7} {'dh-v2 s':>8} {'gas s':>7}  "
          f"{'dh/gas':>7} {'v2/gas':>7}  hits dh / dh-v2 / gas")
    for name in names:
        qp = PROGRAMS[name]()
        opt = MinimumEigenOptimizer(NumPyMinimumEigensolver()).solve(qp).fval
        n = QuadraticProgramToQubo().convert(qp).get_num_vars()
        m = PEER_M.get(name) or gas_value_qubits(qp)
        rec: dict[str, list[tuple[float, bool]]] = {"dh": [], "dh-v2": [], "gas": []}
        for s in seeds:
            r, t = timed(lambda s=s, qp=qp: DurrHoyerOptimizer(sampler="aer", seed=s).solve(qp))
            rec["dh"].append((t, bool(np.isclose(r.fval, opt))))
            r, t = timed(lambda s=s, qp=qp: DurrHoyerOptimizer(sampler=SamplerV2(seed=s), pass_manager=pm,
                                                               seed=s).solve(qp))
            rec["dh-v2"].append((t, bool(np.isclose(r.fval, opt))))
            if n + m + 1 <= ARGS.max_gas_qubits:
                algorithm_globals.random_seed = s

                def gas(s=s, qp=qp, m=m):
                    return GroverOptimizer(m, num_iterations=8, sampler=SamplerV2(seed=s), pass_manager=pm).solve(qp)

                r, t = timed(gas)
                rec["gas"].append((t, bool(np.isclose(r.fval, opt))))
        med = {k: statistics.median(t for t, _ in v) if v else math.nan for k, v in rec.items()}
        hits = {k: (sum(h for _, h in v), len(v)) for k, v in rec.items()}
        row = {"program": name, "qubo_vars": n, "gas_value_qubits": m, "median_s": med,
               "hits": {k: list(v) for k, v in hits.items()},
               "dh_over_gas": med["dh"] / med["gas"] if rec["gas"] else None,
               "dhv2_over_gas": med["dh-v2"] / med["gas"] if rec["gas"] else None}
        rows.append(row)

        def fmt(x):
            return f"{x:7.2f}" if x is not None and math.isfinite(x) else "    n/a"

        hit = " / ".join(f"{h}/{k}" if k else "not run" for h, k in hits.values())
        print(f"{name:<30} {n:>4} {m:>5}  {fmt(med['dh'])} {fmt(med['dh-v2']):>8} {fmt(med['gas'])}  "
              f"{fmt(row['dh_over_gas'])} {fmt(row['dhv2_over_gas'])}  {hit}", flush=True)
    ratios = [r["dh_over_gas"] for r in rows if r["dh_over_gas"] is not None]
    ratios2 = [r["dhv2_over_gas"] for r in rows if r["dhv2_over_gas"] is not None]
    total = {k: [sum(r["hits"][k][0] for r in rows), sum(r["hits"][k][1] for r in rows)] for k in ("dh", "dh-v2", "gas")}
    print(f"median time ratio dh/gas {statistics.median(ratios):.2f}, dh-v2/gas {statistics.median(ratios2):.2f} "
          f"over {len(ratios)} programs both ran")
    print("hit rate " + ", ".join(f"{k} {h}/{n}" for k, (h, n) in total.items()))
    if ARGS.json:
        Path(ARGS.json).write_text(json.dumps({"rows": rows, "median_dh_over_gas": statistics.median(ratios),
                                               "median_dhv2_over_gas": statistics.median(ratios2),
                                               "hits": total, "seeds": len(seeds)}, indent=1))


if __name__ == "__main__":
    main()
