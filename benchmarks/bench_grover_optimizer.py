"""qtraj's Dürr–Høyer (separable threshold oracle) against qiskit-optimization's GroverOptimizer.

    python benchmarks/bench_grover_optimizer.py [--quick] [--threads 1] [--full-dh12] [--max-n 12] [--seeds 3] [--seeds-large 1]

Needs ``pip install qiskit-optimization`` (0.7.0 works with Qiskit 2.x). On random QUBOs
(``QUBOProblem.random(n, rng=seed)``, integer coefficients in [-10, 10]), measured in the
same run:

A. the Grover iterate of each tool: qubits and two-qubit gates after the same
   ``transpile(basis_gates=[cx, rz, sx, x], optimization_level=1)`` (``qtraj.quantum.resources``).
   qtraj: ``grover_iterate(problem_cost(q, strategy='separable'), threshold)``.
   GroverOptimizer: the operator it builds in ``solve`` (``AmplificationProblem(oracle,
   state_preparation=A).grover_operator``, A = H on the keys + ``QuadraticForm``), with
   ``num_value_qubits`` the smallest that never wraps: GroverOptimizer encodes
   ``f(x) - t`` where the threshold ``t`` starts at 0 and becomes the value of the first
   measured state, which can be any ``f(x)``; so ``m`` is the smallest two's-complement
   width holding ``[min f - max(0, max f), max f - min(0, min f)]`` (brute force over 2^n).
B. exactness checks on Aer statevectors (n = 6): qtraj's oracle marks exactly ``q < q_y``,
   and both tools' search circuits give the textbook Grover distribution
   ``sin^2((2r+1) theta)`` that the exact-statistics runs of D sample from.
C. full solves on Aer, side by side, interleaved per seed, n = 6..12 (the headline: the ratio
   per n of qtraj's median wall time over GroverOptimizer(num_iterations=10)'s, and both tools'
   true-minimum hits): ``durr_hoyer(q, backend='aer', strategy='separable', rng=seed)`` with the
   paper's stopping rule and with ``budget="5.43 sqrt(N)"`` (the stopping-rule study's measured
   99 % point, an option reported as such), and
   ``GroverOptimizer(m, num_iterations=k, sampler=qiskit_aer.primitives.SamplerV2(seed=seed),
   pass_manager=preset level 1 for AerSimulator).solve(qp)``; wall time (construction and
   transpilation included), oracle calls (Grover iterates applied), true-minimum hits.
D. true-minimum hit rates over more seeds and every n, with each tool's own control loop
   but exact measurement statistics (qtraj: ``backend='ideal'`` on the oracle's quantized
   costs; GroverOptimizer: ``solve`` with a sampler that draws from the exact distribution
   of its circuit, checked against Aer in B). Aer cannot do these in the time box.
E. the wall time of one Grover iterate on Aer (statevector, one shot) against qubits: qtraj's
   gate-level iterate, the diagonal form qtraj hands Aer (``qtraj.quantum.aer_forms``, the same
   unitary), and GroverOptimizer's; with ``--figure PATH`` drawn as a PNG
   (docs/figures/aer_iterate_time.png).
F. a full Dürr–Høyer run on Aer for a 2^12-state QUBO: measured with ``--full-dh12``
   (hours on a loaded 2-core machine); otherwise estimated as oracle calls (from the
   exact-statistics run of the same seed) x the iterate time measured in E.

Aer runs single-threaded by default (``--threads``, via OMP_NUM_THREADS, set before Aer
loads): on a shared, loaded machine OpenMP threads slow Aer's statevector several-fold.
Timings are medians; compare the ratios, which share the machine's load.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
import warnings
from copy import deepcopy


def _args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="n = 6, 7 only, fewer seeds (a few minutes)")
    p.add_argument("--threads", type=int, default=1, help="OpenMP threads for Aer (default 1)")
    p.add_argument("--full-dh12", action="store_true", help="really run the 2^12-state Dürr–Høyer on Aer")
    p.add_argument("--figure", help="write section E's seconds-per-iterate figure to this PNG")
    p.add_argument("--max-n", type=int, default=12, help="largest n of the Aer solves (default 12)")
    p.add_argument("--seeds", type=int, default=3, help="seeds per n of the Aer solves up to n = 10 (default 3)")
    p.add_argument("--seeds-large", type=int, default=1, help="seeds per n of the Aer solves for n = 11, 12 (default 1: "
                   "GroverOptimizer takes 10-25 min per solve there)")
    return p.parse_args()


ARGS = _args() if __name__ == "__main__" else argparse.Namespace(quick=True, threads=1, full_dh12=False, figure=None, max_n=7,
                                                                   seeds=2, seeds_large=1)
os.environ["OMP_NUM_THREADS"] = str(ARGS.threads)
warnings.filterwarnings("ignore", category=DeprecationWarning)  # Qiskit 2.x deprecations inside qiskit-optimization
warnings.filterwarnings("ignore", message=".*pass_manager.*")

import numpy as np  # noqa: E402
from qiskit import QuantumCircuit, QuantumRegister, transpile  # noqa: E402
from qiskit.primitives import BaseSamplerV2, PrimitiveResult, SamplerPubResult  # noqa: E402
from qiskit.primitives.containers import BitArray, DataBin  # noqa: E402
from qiskit.transpiler import generate_preset_pass_manager  # noqa: E402
from qiskit_aer import AerSimulator  # noqa: E402
from qiskit_aer.primitives import SamplerV2 as AerSamplerV2  # noqa: E402

from qtraj.problems.qubo import QUBOProblem  # noqa: E402
from qtraj.quantum import (  # noqa: E402  # noqa: E402
    dh_budget,
    durr_hoyer,
    grover_iterate,
    problem_cost,
    resources,
    search_circuit,
    state_preparation,
    threshold_oracle,
)
from qtraj.quantum.aer_forms import diagonal_iterate  # noqa: E402
from qtraj.quantum.encoding import twos_complement_bits  # noqa: E402
from qtraj.quantum.samplers import IdealBackend  # noqa: E402

try:
    import qiskit_optimization
    import qiskit_optimization.algorithms.grover_optimizer as _gomod
    from qiskit_optimization import QuadraticProgram
    from qiskit_optimization.algorithms import GroverOptimizer
    from qiskit_optimization.algorithms.amplitude_amplifiers import AmplificationProblem, Grover
    from qiskit_optimization.utils import algorithm_globals
except ImportError as exc:  # pragma: no cover
    sys.exit(f"bench_grover_optimizer: needs qiskit-optimization (pip install qiskit-optimization): {exc}")

SIM_OPTS = {"method": "statevector"}


def med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else float("nan")


# --------------------------------------------------------------------------- problems
def qubo(n, seed):
    q = QUBOProblem.random(n, rng=seed)
    f = q.cost(np.arange(2**n))
    return q, f


def to_quadratic_program(q: QUBOProblem) -> QuadraticProgram:
    n = q.h.size
    qp = QuadraticProgram(q.name)
    for i in range(n):
        qp.binary_var(f"x{i}")
    quad = {(f"x{i}", f"x{j}"): float(q.J[i, j]) for i in range(n) for j in range(i + 1, n) if q.J[i, j]}
    qp.minimize(constant=q.c, linear=[float(v) for v in q.h], quadratic=quad)
    return qp


def go_value_qubits(f: np.ndarray) -> int:
    """Smallest two's-complement width for ``f(x) - t``, every x, every reachable threshold t."""
    fmin, fmax = float(f.min()), float(f.max())
    lo = fmin - max(0.0, fmax)  # t starts at 0, then is some f(x)
    hi = fmax - min(0.0, fmin)
    return twos_complement_bits(int(math.floor(lo)), int(math.ceil(hi)))


# --------------------------------------------------------------------------- GroverOptimizer
class _Record:
    """What GroverOptimizer.solve did: Grover powers per round, the A operator's constant."""

    def __init__(self):
        self.powers = []
        self.constant = 0.0


REC = _Record()


class _RecordingGrover(Grover):
    """Grover, recording the power each round uses (GroverOptimizer does not report it)."""

    def construct_circuit(self, problem, power=None, measurement=False):
        REC.powers.append(int(power or 0))
        return super().construct_circuit(problem, power=power, measurement=measurement)


_gomod.Grover = _RecordingGrover  # only in this process: solve() looks Grover up in its module


class RecordingGroverOptimizer(GroverOptimizer):
    def _get_a_operator(self, qr_key_value, problem):
        REC.constant = float(problem.objective.constant)  # = orig constant - threshold
        return super()._get_a_operator(qr_key_value, problem)


def go_grover_operator(qp: QuadraticProgram, n: int, m: int, constant: float = 0.0):
    """The Grover operator (and A, oracle) that GroverOptimizer.solve builds for ``constant``."""
    go = GroverOptimizer(m)
    go._num_key_qubits = n
    qr = QuantumRegister(n + m)
    qp2 = deepcopy(qp)
    qp2.objective.constant = constant
    A = go._get_a_operator(qr, qp2)
    oracle, good = go._get_oracle(qr)
    amp = AmplificationProblem(oracle=oracle, state_preparation=A, is_good_state=good)
    return amp, amp.grover_operator


def _p_marked(k: int, N: int, r: int) -> float:
    if k == 0:
        return 0.0
    th = math.asin(math.sqrt(k / N))
    return math.sin((2 * r + 1) * th) ** 2


class ExactGASSampler(BaseSamplerV2):
    """Draws one outcome from the exact output distribution of GroverOptimizer's circuit.

    ``A|0> = 2^{-n/2} sum_x |x>|f(x) + c mod 2^m>|0>`` (c: the constant A was built with);
    after ``r`` Grover iterates the keys are marked (``f(x) + c < 0``) with probability
    ``sin^2((2r+1) theta)``, uniformly within the marked and the unmarked sets; the value
    register holds ``f(x) + c`` exactly (no wrap-around with ``go_value_qubits``).
    """

    def __init__(self, f: np.ndarray, n: int, m: int, seed: int):
        self.f, self.n, self.m = f, n, m
        self.rng = np.random.default_rng(seed)

    def outcome_distribution(self, constant: float, r: int) -> dict[str, float]:
        v = np.rint(self.f + constant).astype(np.int64)
        marked = v < 0
        k, N = int(marked.sum()), v.size
        p = _p_marked(k, N, r)
        probs = np.where(marked, p / max(k, 1), (1 - p) / max(N - k, 1))
        out = {}
        for x in np.flatnonzero(probs > 1e-15):
            out[self.bitstring(int(x), int(v[x]))] = float(probs[x])
        return out

    def bitstring(self, x: int, v: int) -> str:
        bits = [(x >> i) & 1 for i in range(self.n)]  # qubit i = variable i
        vv = v % (2**self.m)
        bits += [(vv >> (self.m - 1 - j)) & 1 for j in range(self.m)]  # qubit n = MSB (little_endian=False)
        bits += [0]  # GroverOptimizer's unused 'oracle' qubit
        return "".join(str(b) for b in reversed(bits))  # counts order: qubit 0 rightmost

    def run(self, pubs, *, shots=None):
        qc = pubs[0] if isinstance(pubs[0], QuantumCircuit) else pubs[0][0]
        v = np.rint(self.f + REC.constant).astype(np.int64)
        marked = v < 0
        k = int(marked.sum())
        p = _p_marked(k, v.size, REC.powers[-1])
        pool = np.flatnonzero(marked) if (k and self.rng.random() < p) or k == v.size else np.flatnonzero(~marked)
        x = int(pool[self.rng.integers(0, pool.size)])
        s = self.bitstring(x, int(v[x]))
        data = DataBin(**{qc.cregs[0].name: BitArray.from_counts({s: 1}, num_bits=len(s))})
        res = PrimitiveResult([SamplerPubResult(data)])

        class _Job:
            def result(self_inner):
                return res

        return _Job()


def go_solve(q, f, seed, sampler_kind="aer", num_iterations=3):
    n = q.h.size
    m = go_value_qubits(f)
    qp = to_quadratic_program(q)
    algorithm_globals.random_seed = seed
    if sampler_kind == "aer":
        sampler = AerSamplerV2(seed=seed, options={"backend_options": dict(SIM_OPTS)})
        pm = generate_preset_pass_manager(optimization_level=1, backend=AerSimulator(**SIM_OPTS), seed_transpiler=0)
    else:
        sampler, pm = ExactGASSampler(f, n, m, seed), None
    opt = RecordingGroverOptimizer(m, num_iterations=num_iterations, sampler=sampler, pass_manager=pm)
    REC.powers = []
    t0 = time.perf_counter()
    res = opt.solve(qp)
    wall = time.perf_counter() - t0
    x = np.asarray(res.x, dtype=float)
    fx = float(q.cost_values(x[None, :])[0])
    if abs(fx - res.fval) > 1e-9:
        print(f"  !! GroverOptimizer n={n} seed={seed}: fval {res.fval} but f(x) = {fx}")
    return {"wall": wall, "fun": fx, "hit": fx <= f.min() + 1e-9, "calls": sum(REC.powers), "rounds": len(REC.powers), "m": m}


#: the stopping-rule study's measured 99 % point (docs/stopping_rule.md: paper-A 5.43 sqrt(N), paper-G 5.22):
#: an optional budget, reported as such beside the paper's default rule
B99 = "5.43 sqrt(N)"


def qt_solve(q, f, seed, backend="aer", budget=None):
    t0 = time.perf_counter()
    r = durr_hoyer(q, backend=backend, strategy="separable", rng=seed, budget=budget)
    wall = time.perf_counter() - t0
    return {"wall": wall, "inner": r.wall_time_s, "fun": r.fun, "hit": r.fun <= f.min() + 1e-9,
            "calls": r.oracle_calls, "rounds": r.circuits_run, "m": r.info.get("value_qubits"),
            "tomin": r.info.get("oracle_calls_to_final_minimum")}


# --------------------------------------------------------------------------- A. resources
def section_resources(ns, seeds):
    print("\nA. Grover iterate: qubits and 2-qubit gates (transpile to cx,rz,sx,x, opt level 1); median over seeds", list(seeds))
    print(f"{'n':>3} | {'GO m':>4} {'qubits':>6} {'2q':>6} | {'qt m':>4} {'qubits':>6} {'2q':>6} | {'2q GO/qt':>8} | qtraj resolution=1: m qubits 2q")
    rows = {}
    for n in ns:
        go_q, go_2q, go_m, qt_q, qt_2q, qt_m, r1 = [], [], [], [], [], [], []
        for s in seeds:
            q, f = qubo(n, s)
            m = go_value_qubits(f)
            _, G = go_grover_operator(to_quadratic_program(q), n, m)
            rg = resources(G)
            go_q.append(rg.qubits)
            go_2q.append(rg.two_qubit_gates)
            go_m.append(m)
            c = problem_cost(q, strategy="separable")
            rq = resources(grover_iterate(c, (c.q_lo + c.q_hi) // 2))
            qt_q.append(rq.qubits)
            qt_2q.append(rq.two_qubit_gates)
            qt_m.append(c.value_bits)
            if c.resolution != 1.0:
                c1 = problem_cost(q, strategy="separable", resolution=1.0)
                r1.append((c1.value_bits, resources(grover_iterate(c1, (c1.q_lo + c1.q_hi) // 2))))
        extra = ""
        if r1:
            extra = f"{med([a for a, _ in r1]):g} {med([b.qubits for _, b in r1]):g} {med([b.two_qubit_gates for _, b in r1]):g}  (default resolution != 1 on {len(r1)}/{len(seeds)} seeds)"
        rows[n] = dict(go_q=med(go_q), go_2q=med(go_2q), qt_q=med(qt_q), qt_2q=med(qt_2q))
        print(f"{n:>3} | {med(go_m):>4g} {med(go_q):>6g} {med(go_2q):>6g} | {med(qt_m):>4g} {med(qt_q):>6g} {med(qt_2q):>6g} | "
              f"{med(go_2q) / med(qt_2q):>8.2f} | {extra}", flush=True)
    return rows


# --------------------------------------------------------------------------- B. checks
def _probs(circ: QuantumCircuit) -> np.ndarray:
    sim = AerSimulator(**SIM_OPTS)
    c = circ.copy()
    c.save_probabilities()
    return np.asarray(sim.run(transpile(c, sim, optimization_level=1)).result().data()["probabilities"])


def section_checks(n=6, seed=0):
    print(f"\nB. exactness on Aer statevectors (n={n}, seed={seed}): max |p_Aer - p_exact|")
    q, f = qubo(n, seed)
    c = problem_cost(q, strategy="separable")
    N = 2**n
    vals = c.q_of_codes(np.arange(N))
    y = int(np.quantile(vals, 0.2))
    # qtraj oracle: phases on the uniform superposition
    oracle = threshold_oracle(c, y)
    qc = QuantumCircuit(oracle.num_qubits)
    qc.h(range(n))
    qc.compose(oracle, inplace=True)
    sim = AerSimulator(**SIM_OPTS)
    qc.save_statevector()
    sv = np.asarray(sim.run(transpile(qc, sim)).result().get_statevector()).reshape(2**c.value_bits, N)
    amp = sv[0] * math.sqrt(N)
    mk = c.marked(y)
    amp = amp / amp[~mk][0]
    print(f"   qtraj oracle, q_y={y}: {mk.sum()} marked; |phase - (-1)^marked| <= {np.max(np.abs(amp - np.where(mk, -1, 1))):.1e}, "
          f"ancilla leak {np.linalg.norm(sv[1:]):.1e}")
    ideal = IdealBackend(np.arange(N), vals.astype(float))
    for r in (1, 2):
        sc = search_circuit(c, y, r)
        sc.remove_final_measurements()
        p = _probs(sc).reshape(2**c.value_bits, N)
        pm = p[0]
        pk = ideal.success_probability(y, r)
        ref = np.where(mk, pk / mk.sum(), (1 - pk) / (~mk).sum())
        print(f"   qtraj search r={r}: P(marked) Aer {pm[mk].sum():.4f} exact {pk:.4f}; max|dp| {np.max(np.abs(pm - ref)):.1e}; value reg. off 0: {p[1:].sum():.1e}")
    m = go_value_qubits(f)
    qp = to_quadratic_program(q)
    t = float(np.quantile(f, 0.2))
    amp_p, _ = go_grover_operator(qp, n, m, constant=-t)
    ex = ExactGASSampler(f, n, m, 0)
    for r in (1, 2):
        circ = Grover().construct_circuit(amp_p, power=r, measurement=False)
        p = _probs(circ)
        dist = ex.outcome_distribution(-t, r)
        ref = np.zeros_like(p)
        for s, v in dist.items():
            ref[int(s, 2)] = v
        mkd = f - t < 0
        print(f"   GroverOptimizer circuit (m={m}, t={t:g}) r={r}: P(marked) exact {_p_marked(int(mkd.sum()), N, r):.4f}; max|dp| {np.max(np.abs(p - ref)):.1e}")


# --------------------------------------------------------------------------- C. Aer solves
def section_aer_solves(plan):
    print("\nC. full solves on Aer (statevector), side by side, interleaved per seed; wall = whole call incl. circuit building/transpiling")
    print(f"   qtraj: the paper's stopping rule (default) and budget={B99!r} (the stopping-rule study's 99 % point, docs/stopping_rule.md);")
    print("   GO: GroverOptimizer(num_iterations=10); calls = Grover iterates applied; to-min = qtraj's iterates until its final minimum")
    print(f"{'n':>3} {'seeds':>5} | {'qtraj wall':>10} {'calls':>6} {'hits':>5} | {'qt 99% wall':>11} {'calls':>6} {'hits':>5} | "
          f"{'GO(it=10)':>9} {'calls':>6} {'hits':>5} | {'qt/GO':>6} {'qt99/GO':>7}  (wall: median s)")
    out = {}
    for n, seeds in plan:
        qt, q99, g10 = [], [], []
        for s in seeds:
            q, f = qubo(n, s)
            qt.append(qt_solve(q, f, s, "aer"))
            q99.append(qt_solve(q, f, s, "aer", budget=B99))
            g10.append(go_solve(q, f, s, "aer", 10))
            print(f"      n={n} seed={s}: qtraj {qt[-1]['wall']:.1f}s calls={qt[-1]['calls']} to-min={qt[-1]['tomin']} hit={qt[-1]['hit']} | "
                  f"qtraj 99% {q99[-1]['wall']:.1f}s calls={q99[-1]['calls']} hit={q99[-1]['hit']} | "
                  f"GO10 {g10[-1]['wall']:.1f}s calls={g10[-1]['calls']} hit={g10[-1]['hit']} | load {os.getloadavg()[0]:.1f}", flush=True)
        k = len(seeds)
        wq, w99, w10 = (med([r["wall"] for r in x]) for x in (qt, q99, g10))
        out[n] = (qt, q99, g10)
        print(f"{n:>3} {k:>5} | {wq:>9.1f}s {med([r['calls'] for r in qt]):>6g} {sum(r['hit'] for r in qt):>2}/{k:<2} | "
              f"{w99:>10.1f}s {med([r['calls'] for r in q99]):>6g} {sum(r['hit'] for r in q99):>2}/{k:<2} | "
              f"{w10:>8.1f}s {med([r['calls'] for r in g10]):>6g} {sum(r['hit'] for r in g10):>2}/{k:<2} | {wq / w10:>6.3f} {w99 / w10:>7.3f}", flush=True)
    print("\n   RATIO per n (median qtraj wall / median GroverOptimizer(num_iterations=10) wall, same run):")
    print(f"   {'n':>3} | {'default rule':>12} | {'budget ' + B99:>20} | hits default / 99% / GO")
    for n, (qt, q99, g10) in out.items():
        k = len(qt)
        w10 = med([r["wall"] for r in g10])
        print(f"   {n:>3} | {med([r['wall'] for r in qt]) / w10:>12.3f} | {med([r['wall'] for r in q99]) / w10:>20.3f} | "
              f"{sum(r['hit'] for r in qt)}/{k} / {sum(r['hit'] for r in q99)}/{k} / {sum(r['hit'] for r in g10)}/{k}", flush=True)
    allq = [r for qt, _, _ in out.values() for r in qt]
    all99 = [r for _, q99, _ in out.values() for r in q99]
    all10 = [r for _, _, g10 in out.values() for r in g10]
    tq, t99, t10 = sum(r["wall"] for r in allq), sum(r["wall"] for r in all99), sum(r["wall"] for r in all10)
    print(f"   HEADLINE n = {min(out)}..{max(out)}: qtraj {tq:.1f} s (default rule), {t99:.1f} s (budget {B99}) vs "
          f"GroverOptimizer(num_iterations=10) {t10:.1f} s in total (qtraj / GO = {tq / t10:.3f}, {t99 / t10:.3f}); "
          f"true-minimum hits qtraj {sum(r['hit'] for r in allq)}/{len(allq)}, {sum(r['hit'] for r in all99)}/{len(all99)}, "
          f"GO {sum(r['hit'] for r in all10)}/{len(all10)}", flush=True)
    return out


# --------------------------------------------------------------------------- D. exact statistics
WIDE = 200


def section_exact(ns, nseeds):
    print("\nD. true-minimum hits, each tool's own loop with exact measurement statistics (no Aer); calls = Grover iterates, median")
    print(f"   qtraj 99%: budget={B99!r}; its hits also over {WIDE} seeds (qtraj's ideal runs are cheap)")
    print(f"{'n':>3} {'seeds':>5} | {'qtraj hits':>10} {'calls':>6} {'to-min':>6} {'DH budget':>9} | {'qt 99% hits':>11} {'calls':>6} "
          f"{'(' + str(WIDE) + ' seeds)':>14} | {'GO(it=3) hits':>13} {'calls':>6} | {'GO(it=10) hits':>14} {'calls':>6}")
    for n in ns:
        qt, q99, g3, g10 = [], [], [], []
        for s in range(nseeds(n)):
            q, f = qubo(n, s)
            qt.append(qt_solve(q, f, s, "ideal"))
            q99.append(qt_solve(q, f, s, "ideal", budget=B99))
            g3.append(go_solve(q, f, s, "exact", 3))
            g10.append(go_solve(q, f, s, "exact", 10))
        wide = [qt_solve(*qubo(n, s), s, "ideal", budget=B99)["hit"] for s in range(WIDE)]
        k = len(qt)
        print(f"{n:>3} {k:>5} | {sum(r['hit'] for r in qt):>4}/{k:<5} {med([r['calls'] for r in qt]):>6g} {med([r['tomin'] for r in qt]):>6g} {dh_budget(2**n):>9.0f} | "
              f"{sum(r['hit'] for r in q99):>5}/{k:<5} {med([r['calls'] for r in q99]):>6g} {sum(wide):>9}/{WIDE:<4} | "
              f"{sum(r['hit'] for r in g3):>7}/{k:<5} {med([r['calls'] for r in g3]):>6g} | "
              f"{sum(r['hit'] for r in g10):>8}/{k:<5} {med([r['calls'] for r in g10]):>6g}", flush=True)


# --------------------------------------------------------------------------- E. iterate time
def _time_run(sim, qc):
    t0 = time.perf_counter()
    sim.run(qc, shots=1, seed_simulator=1).result()
    return time.perf_counter() - t0


def iterate_seconds(sim, prep, G, n):
    """Aer wall time of ``A G`` minus that of ``A`` (one shot each, statevector)."""
    Gt = transpile(G, sim, optimization_level=1, seed_transpiler=0)
    prep_t = transpile(prep, sim, optimization_level=1, seed_transpiler=0)
    circs = []
    for r in (0, 1):
        qc = QuantumCircuit(G.num_qubits, n)
        qc.compose(prep_t, range(prep_t.num_qubits), inplace=True)
        for _ in range(r):
            qc.compose(Gt, range(G.num_qubits), inplace=True)
        qc.measure(range(n), range(n))
        circs.append(qc)
    t0 = _time_run(sim, circs[0])
    t1 = _time_run(sim, circs[1])
    return max(t1 - t0, 0.0), dict(Gt.count_ops())


def section_iterate_time(ns, with_go_up_to):
    print("\nE. one Grover iterate on Aer (statevector, one shot; time(A G) - time(A)), seed 0")
    print(f"{'n':>3} | {'qt qubits':>9} {'qt s/iter':>9} {'diag s/it':>9} | {'GO qubits':>9} {'GO s/iter':>9} | {'qt/GO':>6} {'diag/GO':>7} | Aer-transpiled ops, qtraj / GO")
    sim = AerSimulator(**SIM_OPTS)
    times = {}
    for n in ns:
        q, f = qubo(n, 0)
        c = problem_cost(q, strategy="separable")
        res1 = c.resolution != 1.0
        if res1:  # the default resolution would need 12 + 17 qubits at n = 12
            c = problem_cost(q, strategy="separable", resolution=1.0)
        nq = c.layout.num_qubits + c.value_bits
        q_mid = (c.q_lo + c.q_hi) // 2
        tq, opsq = iterate_seconds(sim, state_preparation(c.layout), grover_iterate(c, q_mid), n)
        td, _ = iterate_seconds(sim, state_preparation(c.layout), diagonal_iterate(c, q_mid), n)
        times[n] = (nq, tq)
        FIG["qtraj gate-level iterate"].append((nq, tq))
        FIG["qtraj diagonal form (what Aer runs)"].append((nq, td))
        line = f"{n:>3} | {nq:>9} {tq:>8.3f}s {td:>8.3f}s | "
        if n <= with_go_up_to:
            m = go_value_qubits(f)
            amp_p, G = go_grover_operator(to_quadratic_program(q), n, m, constant=-float(np.median(f)))
            tg, opsg = iterate_seconds(sim, amp_p.state_preparation, G, n)
            FIG["GroverOptimizer iterate"].append((G.num_qubits, tg))
            line += f"{G.num_qubits:>9} {tg:>8.3f}s | {tq / tg:>6.2f} {td / tg:>7.2f} | {_short(opsq)} / {_short(opsg)}"
        else:
            line += f"{'-':>9} {'-':>9} | {'-':>6} {'-':>7} | {_short(opsq)}"
        print(line + ("  (qtraj: resolution=1)" if res1 else ""), flush=True)
    return times


FIG: dict[str, list[tuple[int, float]]] = {"qtraj gate-level iterate": [], "qtraj diagonal form (what Aer runs)": [],
                                           "GroverOptimizer iterate": []}


def write_figure(path):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.add_subplot(111)
    for k, (label, pts) in enumerate(FIG.items()):
        if pts:
            xs, ys = zip(*sorted(pts), strict=True)
            ax.semilogy(xs, ys, "o-", color=f"C{k}", label=label)
    ax.set_xlabel("qubits (index + value)")
    ax.set_ylabel("seconds per Grover iterate on Aer (one thread)")
    ax.set_title("random QUBOs, separable oracle: one iterate on AerSimulator (statevector)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=120, metadata={"Software": None})
    print(f"   wrote {path}")


def _short(ops):
    keys = sorted(ops, key=lambda k: -ops[k])[:4]
    return ",".join(f"{k}:{ops[k]}" for k in keys)


# --------------------------------------------------------------------------- F. 2^12 states
def section_dh12(t_iter12, full):
    n, seed = 12, 0
    q, f = qubo(n, seed)
    c = problem_cost(q, strategy="separable")
    c1 = problem_cost(q, strategy="separable", resolution=1.0)
    print(f"\nF. full Dürr–Høyer, QUBOProblem.random(12, rng={seed}) (N = 4096), separable oracle, budget {dh_budget(2**n):.0f} iterates")
    print(f"   default resolution {c.resolution:.4g}: {n} + {c.value_bits} = {n + c.value_bits} qubits; resolution=1: {n} + {c1.value_bits} = {n + c1.value_bits} qubits")
    for res in (None, 1.0):
        r = durr_hoyer(q, backend="ideal", strategy="separable", resolution=res, rng=seed)
        print(f"   exact statistics, resolution={res or 'default'}: {r.oracle_calls} oracle calls in {r.circuits_run} circuits, "
              f"to final minimum {r.info['oracle_calls_to_final_minimum']}, hit={r.fun <= f.min() + 1e-9}")
    if t_iter12 is not None:
        nq, ti = t_iter12
        print(f"   Aer estimate ({nq} qubits, {ti:.1f} s/iterate from E): {r.oracle_calls} x {ti:.1f} s = {r.oracle_calls * ti / 3600:.1f} h")
    if full:
        t0 = time.perf_counter()
        ra = durr_hoyer(q, backend="aer", strategy="separable", resolution=1.0, rng=seed)
        print(f"   Aer, measured: {time.perf_counter() - t0:.0f} s wall, {ra.info['qubits']} qubits, {ra.oracle_calls} oracle calls, "
              f"{ra.circuits_run} circuits, hit={ra.fun <= f.min() + 1e-9}")
    else:
        print("   (Aer run skipped: pass --full-dh12 to measure it)")


def main():
    t_start = time.perf_counter()
    print(f"qiskit-optimization {qiskit_optimization.__version__}; Aer threads {ARGS.threads}; "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    if ARGS.quick:
        ns = [6, 7]
        section_resources(ns, [0, 1, 2])
        section_checks()
        section_aer_solves([(6, [0, 1]), (7, [0, 1])])
        section_exact(ns, lambda n: 10)
        section_iterate_time([6, 7, 8], with_go_up_to=8)
    else:
        ns = list(range(6, 13))
        section_resources(ns, [0, 1, 2])
        section_checks()
        section_aer_solves([(n, list(range(ARGS.seeds if n <= 10 else ARGS.seeds_large))) for n in range(6, ARGS.max_n + 1)])
        section_exact(ns, lambda n: 10 if n <= 8 else 6)
        times = section_iterate_time(ns, with_go_up_to=12)
        section_dh12(times.get(12), ARGS.full_dh12)
    if ARGS.figure:
        write_figure(ARGS.figure)
    print(f"\ntotal {time.perf_counter() - t_start:.0f} s; load average now {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
