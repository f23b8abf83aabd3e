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

__all__ = ["durr_hoyer", "quantum_random", "quantum_hybrid", "dh_budget", "make_backend"]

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
    y = int(value.states[gen.integers(0, value.states.size)])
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


register_method("durr-hoyer", durr_hoyer)
register_method("quantum-random", quantum_random)
register_method("quantum-hybrid", quantum_hybrid)

