"""Dürr–Høyer quantum minimum finding: Methods IV-VI of the paper (Section 5).

Algorithm 2 of the paper (Dürr & Høyer, *A quantum algorithm for finding the minimum*,
1996; Boyer, Brassard, Høyer, Tapp 1998 for the search with unknown marked count):

    y <- a random state;  m <- 1;  G <- 0
    while G < 22.5 sqrt(N) + 1.4 log2(N)^2:
        r <- uniform in {0, 1, ..., ceil(m - 1)}
        x <- measure A G_y^r |0>          (G_y: Grover iterate with threshold cost(y))
        G <- G + r
        if cost(x) < cost(y):  y <- x, m <- 1
        else:                  m <- min(lambda m, sqrt(N))
    return y

``lambda = 1.34`` by default (Bulger, Baritompa, Wood 2003; the paper), ``8/7`` as in
Boyer et al.; ``m`` is capped at ``sqrt(N)`` as in Boyer et al. The comparison in each
round uses the same integer costs the oracle uses, so classical and quantum agree on what
"better" means; the final state is re-evaluated with the problem's accurate cost.

* :func:`durr_hoyer` -- Method IV, over a whole search space;
* :func:`quantum_random` -- Method V, over ``n`` states drawn at random (a packed
  register indexes the subset);
* :func:`quantum_hybrid` -- Method VI: Method V, then Dürr–Høyer over a refined grid
  around its result.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._util import as_generator, check_positive_int, seed_of
from .backends import (
    AerBackend,
    IdealBackend,
    QiskitBackend,
    QuantumBackend,
    available_memory_bytes,
    statevector_bytes,
)
from .circuits.encoding import problem_cost
from .circuits.layout import IndexLayout, PackedLayout, ProductLayout
from .problems.base import Problem
from .results import SearchResult
from .solve import register_method

__all__ = ["durr_hoyer", "quantum_random", "quantum_hybrid", "dh_budget", "make_backend", "dh_statistics",
           "rank_model_statistics", "RankBackend", "DHStatistics"]

#: the largest circuit ``backend="auto"`` hands to Aer (qubits; beyond it gate-level simulation of a
#: whole Dürr–Høyer run takes minutes to hours here); above it, the ideal backend
AUTO_AER_QUBITS = 16


def dh_budget(N: int) -> float:
    """The paper's stopping rule: ``22.5 sqrt(N) + 1.4 log2(N)^2`` Grover rotations."""
    return 22.5 * math.sqrt(N) + 1.4 * math.log2(N) ** 2 if N > 1 else 0.0


class _Values:
    """The comparison value of each state (what the oracle compares with the threshold)."""

    def __init__(self, states: np.ndarray, values: np.ndarray, N_space: int):
        self.states = np.asarray(states, dtype=np.int64)
        self.values = np.asarray(values, dtype=float)
        self.dense = self.states.size == N_space and np.array_equal(self.states[:1], [0]) and self.states.size > 2**16
        if self.dense:  # all states, in index order
            self._arr = self.values
        else:
            self._map = dict(zip(self.states.tolist(), self.values.tolist(), strict=True))

    def __call__(self, state: int) -> float:
        if state < 0:
            return math.inf
        if self.dense:
            return float(self._arr[state])
        return self._map.get(int(state), math.inf)

    def min(self) -> float:
        return float(np.min(self.values))

    def random_state(self, gen: np.random.Generator) -> int:
        return int(self.states[gen.integers(0, self.states.size)])


class RankBackend(QuantumBackend):
    """Exact noiseless statistics of a search space of ``N`` states with distinct costs.

    States are identified with their cost ranks ``0 .. N-1`` (rank 0 the minimum), so
    nothing is evaluated: Dürr–Høyer's oracle-call statistics depend only on ``N`` when
    costs are distinct. This is the ideal backend with ``values = arange(N)``, for spaces
    too large to hold every cost (``paper-H``: 1.05e10 states).
    """

    name = "ideal-rank-model"

    def __init__(self, N: int):
        super().__init__()
        self.N = int(N)
        if self.N < 1:
            raise ValueError(f"N: need at least one state, got {N}")

    def marked_count(self, q_y: float) -> int:
        return int(min(max(math.ceil(q_y), 0), self.N))

    def success_probability(self, q_y: float, rotations: int) -> float:
        t = self.marked_count(q_y)
        if t == 0:
            return 0.0
        return math.sin((2 * rotations + 1) * math.asin(math.sqrt(t / self.N))) ** 2

    def sample(self, q_y: float, rotations: int, rng: np.random.Generator) -> int:
        t = self.marked_count(q_y)
        self.circuits_run += 1
        self.shots += 1
        if t > 0 and (t == self.N or rng.random() < self.success_probability(q_y, rotations)):
            return int(rng.integers(0, t))
        return int(rng.integers(t, self.N))


class _RankValues:
    """The comparison values of :class:`RankBackend`: a state's value is its rank."""

    def __init__(self, N: int):
        self.N = int(N)

    def __call__(self, state: int) -> float:
        return float(state) if state >= 0 else math.inf

    def min(self) -> float:
        return 0.0

    def random_state(self, gen: np.random.Generator) -> int:
        return int(gen.integers(0, self.N))


def make_backend(problem: Problem, layout: IndexLayout, backend: Any = "auto", *, strategy: str = "auto",
                 resolution: float | None = None, max_value_bits: int = 7,
                 max_memory_bytes: int | None = None) -> tuple[QuantumBackend, _Values, dict]:
    """Build the backend and the comparison value of every state it searches.

    For circuit backends the values are the oracle's quantized costs; for ``ideal`` they
    are the same quantized costs when ``resolution`` or ``strategy`` is given, else the
    exact batch costs (the limit of fine resolution, used for the paper's full-size grids).
    """
    info: dict[str, Any] = {}
    name = backend if isinstance(backend, str) else None
    if name == "aer":  # refuse before any cost is evaluated: the index register alone may not fit
        limit = max_memory_bytes if max_memory_bytes is not None else available_memory_bytes() // 2
        nq = layout.num_qubits + 2
        if statevector_bytes(nq) > limit:
            raise MemoryError(
                f"circuit needs at least {nq} qubits ({layout.num_qubits} index + >= 2 value): a statevector of "
                f">= {statevector_bytes(nq) / 2**30:.3g} GiB, over the {limit / 2**30:.3g} GiB allowed; "
                "use backend='ideal' or a smaller instance (levels=...)")
    if name == "auto":
        fits = False
        if layout.num_states <= 2**16:
            quant = problem_cost(problem, layout, strategy, resolution, max_value_bits)
            fits = layout.num_qubits + quant.value_bits <= AUTO_AER_QUBITS
        name = "aer" if fits else "ideal"
        info["backend_auto"] = f"chose {name}"
    if name == "ideal" and resolution is None and strategy == "auto":
        if isinstance(layout, PackedLayout):
            states = layout.states
            vals = problem.cost(states)
        else:
            states = np.arange(problem.space.size, dtype=np.int64)
            vals = np.concatenate([problem.cost_range(a, b) for a, b in problem.space.chunks(1 << 22)])
        info["comparison"] = "exact costs (the limit of fine resolution)"
        return IdealBackend(states, vals), _Values(states, vals, problem.space.size), info
    quant = problem_cost(problem, layout, strategy, resolution, max_value_bits)
    info["quantization"] = quant.describe()
    codes = layout.valid_codes()
    states = layout.state_of_code(codes)
    vals = quant.q_of_codes(codes).astype(float)
    if name == "ideal":
        return IdealBackend(states, vals), _Values(states, vals, problem.space.size), info
    if name == "aer":
        be: QuantumBackend = AerBackend(quant, max_memory_bytes=max_memory_bytes)
    elif name is None:
        be = QiskitBackend(quant, backend, max_memory_bytes=max_memory_bytes)
    else:
        raise ValueError(f"backend: expected 'aer', 'ideal', 'auto' or a Qiskit backend/sampler, got {backend!r}")
    info["resources"] = be.iterate_resources()
    return be, _Values(states, vals, problem.space.size), info


def _run_dh(be: QuantumBackend, value: _Values, N: int, gen: np.random.Generator, lam: float,
            budget: float | None) -> dict:
    if budget is None:
        budget = dh_budget(N)
    cap = math.sqrt(N)
    y = value.random_state(gen)
    fy = value(y)
    nfev = 1
    m = 1.0
    G = 0
    rounds = 0
    history = [{"oracle_calls": 0, "threshold": fy, "state": y}]
    first_found = 0
    while G < budget:
        r = int(gen.integers(0, math.ceil(m - 1) + 1))
        x = be.sample(fy, r, gen)
        rounds += 1
        G += r
        fx = value(x)
        nfev += 1
        if fx < fy:
            y, fy, m = x, fx, 1.0
            first_found = G
            history.append({"oracle_calls": G, "threshold": fy, "state": y})
        else:
            m = min(lam * m, cap)
    return {"state": y, "value": fy, "oracle_calls": G, "rounds": rounds, "nfev": nfev, "history": history,
            "first_found": first_found, "budget": budget, "N": N}


def _result(problem: Problem, method: str, layout: IndexLayout, run: dict, be: QuantumBackend, info: dict,
            seed, wall: float, true_min: float | None) -> SearchResult:
    state = int(run["state"])
    x = problem.space.to_values(np.array([state]))[0]
    fun = problem.accurate_cost(x)
    info = dict(info)
    info.update(be.info())
    info.update({"N": run["N"], "budget": run["budget"], "rounds": run["rounds"],
                 "oracle_calls_to_final_minimum": run["first_found"], "layout": layout.kind,
                 "index_qubits": layout.num_qubits})
    if true_min is not None:
        info["found_true_minimum"] = bool(run["value"] <= true_min)
    return SearchResult(
        problem=problem.name, method=method, x=tuple(x), index=state, fun=fun,
        objective=float(problem.objective(fun)), objective_name=problem.objective_name,
        nfev=run["nfev"], oracle_calls=run["oracle_calls"], circuits_run=be.circuits_run, shots=be.shots,
        seed=seed, wall_time_s=wall, success=bool(math.isfinite(fun)),
        history=tuple({"stage": "durr-hoyer", **h} for h in run["history"]), info=info,
    )


def durr_hoyer(problem: Problem, *, backend: Any = "auto", rng: Any = None, lam: float = 1.34,
               strategy: str = "auto", resolution: float | None = None, max_value_bits: int = 7,
               budget: float | None = None, layout: IndexLayout | None = None,
               max_memory_bytes: int | None = None) -> SearchResult:
    """Method IV: Dürr–Høyer minimum finding over every state of ``problem.space``.

    ``backend``: ``'aer'`` (gate-level circuits on AerSimulator), ``'ideal'`` (exact
    measurement statistics), ``'auto'`` (Aer when the circuit has at most 16 qubits, else
    ideal), or a Qiskit ``BackendV2`` / ``SamplerV2``. ``strategy``: ``table``,
    ``separable`` or ``auto`` (separable when the problem is). ``budget``: Grover rotations
    (default ``22.5 sqrt(N) + 1.4 log2(N)^2``). ``wall_time_s`` excludes building and
    transpiling the circuits.
    """
    if not lam > 1:
        raise ValueError(f"lam: the growth factor must be > 1, got {lam}")
    layout = ProductLayout(problem.space) if layout is None else layout
    seed = seed_of(rng)
    gen = as_generator(rng)
    be, value, info = make_backend(problem, layout, backend, strategy=strategy, resolution=resolution,
                                   max_value_bits=max_value_bits, max_memory_bytes=max_memory_bytes)
    info["lambda"] = lam
    t0 = time.perf_counter()
    run = _run_dh(be, value, layout.num_states, gen, lam, budget)
    wall = time.perf_counter() - t0
    return _result(problem, "durr-hoyer", layout, run, be, info, seed, wall, value.min())


def quantum_random(problem: Problem, n_samples: int | None = None, *, backend: Any = "auto", rng: Any = None,
                   lam: float = 1.34, resolution: float | None = None, max_value_bits: int = 7,
                   budget: float | None = None, max_memory_bytes: int | None = None) -> SearchResult:
    """Method V: Dürr–Høyer over ``n_samples`` states drawn uniformly at random.

    A packed register indexes the subset (``ceil(log2 n)`` qubits); the oracle is a table
    oracle over the subset, whose costs are evaluated classically to compile it
    (``info['oracle_table_evals']``).
    """
    if n_samples is None:
        n_samples = min(int(problem.defaults.get("random", {}).get("samples", 5000)), problem.space.size)
    n = check_positive_int("n_samples", n_samples)
    seed = seed_of(rng)
    gen = as_generator(rng)
    subset = problem.space.sample(n, gen)
    layout = PackedLayout(problem.space, subset)
    res = durr_hoyer(problem, backend=backend, rng=gen, lam=lam, strategy="table" if resolution is not None else "auto",
                     resolution=resolution, max_value_bits=max_value_bits, budget=budget, layout=layout,
                     max_memory_bytes=max_memory_bytes)
    info = dict(res.info, oracle_table_evals=n, subset_size=n, space_N=problem.space.size)
    return res.replace(method="quantum-random", seed=seed, info=info)


def quantum_hybrid(problem: Problem, n_samples: int | None = None, radius: Any = None, step: Any = None, *,
                   backend: Any = "auto", rng: Any = None, lam: float = 1.34, resolution: float | None = None,
                   max_value_bits: int = 7, refine_budget: int = 10**6,
                   max_memory_bytes: int | None = None) -> SearchResult:
    """Method VI: Method V, then Dürr–Høyer over the refined grid around its result.

    The refinement is the classical hybrid's (:func:`qtraj.classical.hybrid`): the
    preset's windows (Example F's on ``paper-A``) or the generic default.
    """
    from .classical import _default_refinement

    d = problem.defaults.get("hybrid", {})
    if n_samples is None:
        n_samples = min(int(d.get("samples", 5000)), problem.space.size)
    dr, ds = _default_refinement(problem, refine_budget)
    radius = np.broadcast_to(np.asarray(d.get("radius", dr) if radius is None else radius, dtype=float), (problem.space.ndim,))
    step = np.broadcast_to(np.asarray(d.get("step", ds) if step is None else step, dtype=float), (problem.space.ndim,))
    seed = seed_of(rng)
    gen = as_generator(rng)
    first = quantum_random(problem, n_samples, backend=backend, rng=gen, lam=lam, resolution=resolution,
                           max_value_bits=max_value_bits, max_memory_bytes=max_memory_bytes)
    fine_space = problem.space.refine(first.x, radius, step)
    fine = problem.with_space(fine_space, name=f"{problem.name}/refined")
    second = durr_hoyer(fine, backend=backend, rng=gen, lam=lam, resolution=resolution,
                        max_value_bits=max_value_bits, max_memory_bytes=max_memory_bytes)
    best = second if second.fun <= first.fun else first
    history = (
        {"stage": "quantum-random", "N": first.info["N"], "oracle_calls": first.oracle_calls, "x": list(first.x), "fun": first.fun},
        {"stage": "refined-durr-hoyer", "N": fine_space.size, "levels": list(fine_space.levels),
         "oracle_calls": second.oracle_calls, "x": list(second.x), "fun": second.fun},
    )
    return SearchResult(
        problem=problem.name, method="quantum-hybrid", x=best.x, index=best.index, fun=best.fun,
        objective=best.objective, objective_name=problem.objective_name,
        nfev=first.nfev + second.nfev, oracle_calls=first.oracle_calls + second.oracle_calls,
        circuits_run=first.circuits_run + second.circuits_run, shots=first.shots + second.shots,
        seed=seed, wall_time_s=first.wall_time_s + second.wall_time_s, success=best.success,
        message="" if best is second else "the refined stage did not improve; index refers to the coarse grid",
        history=history,
        info={"backend": second.info.get("backend"), "N": problem.space.size, "refined_N": fine_space.size,
              "stage_info": [first.info, second.info], "index_space": "refined" if best is second else "coarse"},
    )


def calls_summary(found: Any, first_found: Any, spent: Any) -> dict[str, Any]:
    """Per-seed oracle calls -> fraction found, mean / median / p90 / standard error of the calls
    to first find the minimum (over the seeds that found it), mean / median calls spent."""
    found = np.asarray(found, dtype=bool)
    ff = np.asarray(first_found, dtype=float)[found]
    spent = np.asarray(spent, dtype=float)
    return {
        "fraction_found": float(np.mean(found)) if found.size else math.nan,
        "found": int(np.sum(found)),
        "mean_calls_to_find": float(np.mean(ff)) if ff.size else None,
        "median_calls_to_find": float(np.median(ff)) if ff.size else None,
        "p90_calls_to_find": float(np.percentile(ff, 90)) if ff.size else None,
        "sem_calls_to_find": float(np.std(ff, ddof=1) / math.sqrt(ff.size)) if ff.size > 1 else None,
        "mean_calls_spent": float(np.mean(spent)),
        "median_calls_spent": float(np.median(spent)),
    }


@dataclass(frozen=True)
class DHStatistics:
    """Dürr–Høyer over many seeds on one instance (the backend is built once).

    Per seed: ``found`` (the run ended at the minimum of the searched set),
    ``first_found`` (oracle calls, i.e. Grover rotations, spent when the final state was
    first measured), ``spent`` (oracle calls under the stopping rule), ``rounds``
    (circuits run), ``value`` (the final comparison value).
    """

    N: int
    backend: str
    budget: float
    seeds: tuple[int, ...]
    found: np.ndarray
    first_found: np.ndarray
    spent: np.ndarray
    rounds: np.ndarray
    value: np.ndarray
    minimum: float
    histories: tuple[tuple[dict, ...], ...]
    wall_time_s: float
    info: dict

    @property
    def fraction_found(self) -> float:
        return float(np.mean(self.found)) if self.found.size else math.nan

    def summary(self) -> dict[str, Any]:
        """Mean / median oracle calls to first find the minimum (over the seeds that found it),
        the calls spent under the stopping rule, and the fraction of seeds that found it."""
        ff = self.first_found[self.found]
        return {
            "N": self.N, "backend": self.backend, "seeds": len(self.seeds), "budget": self.budget,
            **calls_summary(self.found, self.first_found, self.spent),
            "mean_rounds": float(np.mean(self.rounds)),
            "mean_calls_to_find_over_sqrtN": float(np.mean(ff)) / math.sqrt(self.N) if ff.size else None,
            "wall_time_s": self.wall_time_s,
        }


def _statistics(be: QuantumBackend, value: Any, N: int, seeds: Any, lam: float, budget: float | None,
                keep_histories: int, info: dict, progress: Any = None) -> DHStatistics:
    seeds = tuple(int(s) for s in (range(seeds) if isinstance(seeds, (int, np.integer)) else seeds))
    if not seeds:
        raise ValueError("seeds: need at least one seed")
    minimum = value.min()
    found, ff, spent, rounds, vals, hist = [], [], [], [], [], []
    t0 = time.perf_counter()
    for i, s in enumerate(seeds):
        run = _run_dh(be, value, N, as_generator(s), lam, budget)
        found.append(run["value"] <= minimum)
        ff.append(run["first_found"])
        spent.append(run["oracle_calls"])
        rounds.append(run["rounds"])
        vals.append(run["value"])
        if i < keep_histories:
            hist.append(tuple(run["history"]))
        if progress is not None:
            progress(i + 1, len(seeds))
    return DHStatistics(
        N=N, backend=be.name, budget=dh_budget(N) if budget is None else float(budget), seeds=seeds,
        found=np.array(found, dtype=bool), first_found=np.array(ff, dtype=float), spent=np.array(spent, dtype=float),
        rounds=np.array(rounds, dtype=float), value=np.array(vals, dtype=float), minimum=minimum,
        histories=tuple(hist), wall_time_s=time.perf_counter() - t0, info=info)


def dh_statistics(problem: Problem, seeds: Any = 100, *, backend: Any = "ideal", lam: float = 1.34,
                  strategy: str = "auto", resolution: float | None = None, max_value_bits: int = 7,
                  budget: float | None = None, layout: IndexLayout | None = None, keep_histories: int = 0,
                  progress: Any = None, max_memory_bytes: int | None = None) -> DHStatistics:
    """Method IV over many seeds (``seeds``: a count, meaning ``0 .. seeds-1``, or the seeds).

    Each seed's run is exactly ``durr_hoyer(problem, backend=..., rng=seed)``; the backend
    (the circuits, or every state's cost for ``ideal``) is built once. ``progress``: a
    callable ``(done, total)``.
    """
    if not lam > 1:
        raise ValueError(f"lam: the growth factor must be > 1, got {lam}")
    layout = ProductLayout(problem.space) if layout is None else layout
    be, value, info = make_backend(problem, layout, backend, strategy=strategy, resolution=resolution,
                                   max_value_bits=max_value_bits, max_memory_bytes=max_memory_bytes)
    return _statistics(be, value, layout.num_states, seeds, lam, budget, keep_histories, info, progress)


def rank_model_statistics(N: int, seeds: Any = 100, *, lam: float = 1.34, budget: float | None = None,
                          keep_histories: int = 0, progress: Any = None) -> DHStatistics:
    """Dürr–Høyer's exact statistics on ``N`` states with distinct costs (:class:`RankBackend`).

    No cost is evaluated; use it for spaces the ideal backend cannot hold. It is exact for
    distinct costs only: ties (e.g. many infeasible states of equal cost) change the
    statistics of the real instance.
    """
    N = check_positive_int("N", N)
    return _statistics(RankBackend(N), _RankValues(N), N, seeds, lam, budget, keep_histories,
                       {"model": "distinct costs; states are cost ranks"}, progress)


register_method("durr-hoyer", durr_hoyer)
register_method("quantum-random", quantum_random)
register_method("quantum-hybrid", quantum_hybrid)

