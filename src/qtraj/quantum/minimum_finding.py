"""Dürr–Høyer quantum minimum finding: Methods IV-VI of the paper (Section 5).

Algorithm 2 of the paper (Dürr & Høyer, *A quantum algorithm for finding the minimum*,
1996; Boyer, Brassard, Høyer, Tapp 1998 for the search with unknown marked count)::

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
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._limits import check_memory, fmt_count
from .._two_stage import two_stage
from .._validation import ArgumentTypeError, as_generator, check_float, check_positive_int, seeded
from ..problems.base import Problem
from ..result import SearchResult, from_finalists
from .devices import fake_device, is_fake_device_name
from .encoding import (
    NoFeasibleState,
    QuantizedCost,
    check_problem_circuit,
    check_quantized_circuit,
    problem_cost,
)
from .layout import IndexLayout, PackedLayout, ProductLayout
from .samplers import (
    AerBackend,
    IdealBackend,
    QiskitBackend,
    QuantumBackend,
    aer_device,
)

__all__ = ["durr_hoyer", "quantum_random", "quantum_hybrid", "dh_budget", "parse_budget", "prepare_search", "run_durr_hoyer",
           "Comparison", "RankComparison", "SearchSetup", "DHRun", "AUTO_AER_QUBITS"]

#: the largest circuit ``backend="auto"`` hands to Aer, in qubits (index + value); above it, the
#: ideal backend. Measured here (2 shared cores): a whole Dürr–Høyer run of ``paper-A --levels 6``
#: (1,296 states, 19 qubits) takes about a minute on Aer (``benchmarks/bench_aer_sizes.py``)
AUTO_AER_QUBITS = 19

_BACKEND_NAMES = ("aer", "ideal", "generic", "auto")


def dh_budget(N: float) -> float:
    """The paper's stopping rule: ``22.5 sqrt(N) + 1.4 log2(N)^2`` Grover rotations."""
    return 22.5 * math.sqrt(N) + 1.4 * math.log2(N) ** 2 if N > 1 else 0.0


class Comparison:
    """The comparison value of each searched state: what the oracle compares with the threshold.

    ``states[i]`` is a state of the space and ``values[i]`` its value (the quantized cost,
    or the exact batch cost in the limit of fine resolution); ``N`` is the number of
    states the register indexes. Calling it with a state gives that state's value
    (``+inf`` for an unused code, ``-1``).
    """

    def __init__(self, states: Any, values: Any, N_space: int, N: int | None = None):
        st = np.asarray(states)
        self.states = st if st.dtype == object else st.astype(np.int64)  # object: indices past int64
        self.values = np.asarray(values, dtype=float)
        self.N = int(self.states.size if N is None else N)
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
        return float(self._map.get(int(state), math.inf))

    def min(self) -> float:
        return float(np.min(self.values))

    def random_state(self, gen: np.random.Generator) -> int:
        return int(self.states[gen.integers(0, self.states.size)])


class RankComparison:
    """The comparison values of :class:`~qtraj.quantum.samplers.RankBackend`: a state's value is its rank."""

    def __init__(self, N: int):
        self.N = int(N)

    def __call__(self, state: int) -> float:
        return float(state) if state >= 0 else math.inf

    def min(self) -> float:
        return 0.0

    def random_state(self, gen: np.random.Generator) -> int:
        return int(gen.integers(0, self.N))


@dataclass(frozen=True)
class SearchSetup:
    """What Dürr–Høyer's loop needs, built in one step: the sampler and the compared values.

    ``quantization``: the oracle's quantized cost (``None`` when the ideal backend compares
    exact costs); ``backend_auto``: what ``backend="auto"`` chose; ``resources``: the
    Grover iterate's transpiled resources for circuit backends.
    """

    sampler: QuantumBackend
    comparison: Comparison | RankComparison
    quantization: QuantizedCost | None = None
    backend_auto: str | None = None
    resources: dict[str, Any] | None = None

    def info(self) -> dict[str, Any]:
        """The result's ``info`` entries describing the backend and the comparison."""
        out: dict[str, Any] = {}
        if self.backend_auto is not None:
            out["backend_auto"] = self.backend_auto
        if self.quantization is None:
            out["comparison"] = "exact costs (the limit of fine resolution)"
        else:
            out["quantization"] = self.quantization.describe()
        if self.resources is not None:
            out["resources"] = self.resources
        return out


def _check_backend(backend: Any) -> str | None:
    """The backend's name (``aer``, ``ideal``, ``auto``), or ``None`` for a Qiskit ``BackendV2`` or
    ``BaseSamplerV2``; refuses anything else."""
    from qiskit.primitives import BaseSamplerV2
    from qiskit.providers import BackendV2

    if isinstance(backend, str):
        if backend not in _BACKEND_NAMES:
            raise ValueError(f"backend: expected 'aer', 'ideal', 'auto', 'generic', a fake device name (fake_guadalupe, "
                             f"...), a qiskit BackendV2 or a BaseSamplerV2, got {backend!r}")
        return backend
    if not isinstance(backend, (BackendV2, BaseSamplerV2)):
        raise ArgumentTypeError(
            f"backend: expected 'aer', 'ideal', 'auto', a qiskit BackendV2 or a BaseSamplerV2, got {type(backend).__name__}")
    return None


def parse_budget(budget: float | str | None, N: int) -> float:
    """The stopping rule's budget in Grover rotations: ``None`` (the paper's
    ``22.5 sqrt(N) + 1.4 log2(N)^2``), a number of rotations, or a string ``"K sqrt(N)"``
    (also ``"Ksqrt(N)"``, ``"K*sqrt(N)"``, ``"KsqrtN"``): K times the square root of the number
    of states searched."""
    if budget is None:
        return dh_budget(N)
    if isinstance(budget, str):
        text = budget.replace(" ", "").replace("*", "")
        for suffix in ("sqrt(N)", "sqrtN"):
            if text.endswith(suffix):
                try:
                    k = float(text[: -len(suffix)] or 1.0)
                except ValueError:
                    break
                if not (math.isfinite(k) and k >= 0):
                    break
                budget = k * math.sqrt(N)
                break
        if isinstance(budget, str):
            try:
                budget = float(text)
            except ValueError:
                raise ValueError(f"budget: expected rotations (a number >= 0) or 'K sqrt(N)', got {budget!r}") from None
    b = check_float("budget", budget, minimum=0.0)
    cap = max(1e6, 1e4 * dh_budget(N))  # the run ends only at its budget: bound the work it may ask for
    if b > cap:
        raise ValueError(f"budget: at most {cap:.3g} Grover rotations (10^4 times the paper's rule) for N = "
                         f"{N:,} states, got {b:.3g}")
    return b


def prepare_search(problem: Problem, layout: IndexLayout, backend: Any = "auto", *, strategy: str = "auto",
                   resolution: float | None = None, max_value_bits: int = 7,
                   max_memory_bytes: int | None = None, noise_model: Any = None,
                   pass_manager: Any = None, device: str = "cpu") -> SearchSetup:
    """Validate the backend, quantize the costs once, build the sampler and the compared values.

    For circuit backends the values are the oracle's quantized costs; for ``ideal`` they
    are the same quantized costs when ``resolution`` or ``strategy`` is given, else the
    exact batch costs (the limit of fine resolution, used for the paper's full-size grids).
    ``auto`` takes Aer when the circuit has at most :data:`AUTO_AER_QUBITS` qubits.
    ``noise_model`` (an Aer ``NoiseModel``) needs backend ``aer``; ``pass_manager`` compiles
    the circuits for a Qiskit backend or sampler. ``device``: ``cpu`` or ``gpu`` (Aer on an
    NVIDIA GPU, needs ``qiskit-aer-gpu``; refused at once when missing; ``auto`` then means ``aer``).
    """
    if is_fake_device_name(backend):
        backend = fake_device(backend)
    name = _check_backend(backend)
    dev = aer_device(device)
    if dev == "GPU":
        if name == "auto":
            name = "aer"
        if name != "aer":
            raise ValueError(f"device gpu: applies to backend 'aer', not backend={backend!r}")
    if noise_model is not None and name not in ("aer", "auto"):
        raise ValueError(f"noise_model: needs backend='aer' (got {backend!r}); for a device, pass the device")
    if pass_manager is not None and name not in (None, "generic"):
        raise ValueError(f"pass_manager: applies to a Qiskit backend or sampler, not backend={backend!r}")
    if name in ("aer", "generic", None):  # refuse before any cost is evaluated or any gate built
        check_problem_circuit(problem, layout, strategy, resolution, max_value_bits, statevector=name == "aer",
                              limit=max_memory_bytes, hint="use backend='ideal', a smaller instance (levels=...) "
                              "or fewer value bits (max_value_bits=...)")
    quant: QuantizedCost | None = None
    auto: str | None = None
    if name == "auto":
        fits = False
        if layout.num_states <= 2**16:
            quant = problem_cost(problem, layout, strategy, resolution, max_value_bits)
            fits = layout.num_qubits + quant.value_bits <= AUTO_AER_QUBITS
        name = "aer" if fits or noise_model is not None else "ideal"
        auto = f"chose {name}"
    N = layout.num_states
    if name == "ideal":  # the states, their values, the sort order and its sorted copies: ~48 bytes a state
        check_memory(f"backend='ideal' over N = {fmt_count(N)} states", 48 * N,
                     hint="use method 'quantum-random' (a subset) or a smaller instance (levels=...)")
    if name == "ideal" and resolution is None and strategy == "auto":
        if isinstance(layout, PackedLayout):
            states = layout.states
            vals = problem.cost(states)
        else:
            states = np.arange(problem.space.size, dtype=np.int64)
            vals = np.concatenate([problem.cost_range(a, b) for a, b in problem.space.chunks(1 << 22)])
        return SearchSetup(IdealBackend(states, vals), Comparison(states, vals, problem.space.size, N), None, auto)
    if quant is None:
        quant = problem_cost(problem, layout, strategy, resolution, max_value_bits)
    if name != "ideal":
        check_quantized_circuit(quant, statevector=name == "aer", limit=max_memory_bytes,
                                hint="use backend='ideal' or a smaller instance (levels=...)")
    codes = layout.valid_codes()
    states = layout.state_of_code(codes)
    vals = quant.q_of_codes(codes).astype(float)
    comparison = Comparison(states, vals, problem.space.size, N)
    if name == "ideal":
        return SearchSetup(IdealBackend(states, vals), comparison, quant, auto)
    if name == "aer":
        be: AerBackend | QiskitBackend = AerBackend(quant, max_memory_bytes=max_memory_bytes, noise_model=noise_model,
                                                    device=dev)
    elif name == "generic":
        from qiskit.providers.fake_provider import GenericBackendV2

        device = GenericBackendV2(layout.num_qubits + quant.value_bits, seed=0, noise_info=False)
        be = QiskitBackend(quant, device, max_memory_bytes=max_memory_bytes, pass_manager=pass_manager)
    else:
        be = QiskitBackend(quant, backend, max_memory_bytes=max_memory_bytes, pass_manager=pass_manager)
    return SearchSetup(be, comparison, quant, auto, be.iterate_resources())


@dataclass(frozen=True)
class DHRun:
    """One Dürr–Høyer run (Algorithm 2): the final state and what it spent.

    ``oracle_calls``: Grover rotations under the stopping rule; ``first_found``: rotations
    spent when the final state was first measured; ``rounds``: circuits run; ``nfev``:
    comparison values looked up; ``history``: the threshold after each improvement.
    """

    state: int
    value: float
    oracle_calls: int
    rounds: int
    nfev: int
    first_found: int
    budget: float
    N: int
    history: tuple[dict[str, Any], ...] = field(default_factory=tuple)


def run_durr_hoyer(sampler: QuantumBackend, comparison: Comparison | RankComparison, rng: Any = None, *,
                   lam: float = 1.34, budget: float | str | None = None,
                   callback: Callable[[int, float, int], object] | None = None) -> DHRun:
    """Algorithm 2 of the paper with ``sampler`` measuring ``A G_y^r |0>`` and ``comparison``
    giving each measured state's value (see the module docstring).

    ``budget``: see :func:`parse_budget`. ``callback(round, threshold, oracle_calls)`` is
    called after every round (the threshold is the comparison value of the running best).
    """
    if not lam > 1:
        raise ValueError(f"lam: the growth factor must be > 1, got {lam}")
    gen = as_generator(rng)
    N = comparison.N
    budget = parse_budget(budget, N)
    cap = math.sqrt(N)
    y = comparison.random_state(gen)
    fy = comparison(y)
    nfev = 1
    m = 1.0
    G = 0
    rounds = 0
    history = [{"oracle_calls": 0, "threshold": fy, "state": y}]
    first_found = 0
    while G < budget:
        r = int(gen.integers(0, math.ceil(m - 1) + 1))
        x = sampler.sample(fy, r, gen)
        rounds += 1
        G += r
        fx = comparison(x)
        nfev += 1
        if fx < fy:
            y, fy, m = x, fx, 1.0
            first_found = G
            history.append({"oracle_calls": G, "threshold": fy, "state": y})
        else:
            m = min(lam * m, cap)
        if callback is not None:
            callback(rounds, fy, G)
    return DHRun(state=y, value=fy, oracle_calls=G, rounds=rounds, nfev=nfev, first_found=first_found,
                 budget=float(budget), N=N, history=tuple(history))


class _progress_bar:
    """A tqdm bar over the budget's oracle calls, chained before the user's callback; shown when
    ``progress`` is True, or when it is None, stderr is a terminal and the run has taken 2 s."""

    def __init__(self, progress: bool | None, total: float, desc: str,
                 callback: Callable[[int, float, int], object] | None):
        self.callback = callback
        self.bar: Any = None
        want = bool(progress) if progress is not None else sys.stderr.isatty()
        if want:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=int(math.ceil(total)), unit="calls", desc=desc, file=sys.stderr,
                            delay=0 if progress else 2.0)

    def __enter__(self) -> Callable[[int, float, int], object] | None:
        if self.bar is None:
            return self.callback
        bar, user = self.bar, self.callback

        def cb(round_: int, threshold: float, calls: int) -> None:
            bar.update(max(0, min(calls, bar.total) - bar.n))
            if user is not None:
                user(round_, threshold, calls)

        return cb

    def __exit__(self, *exc: object) -> None:
        if self.bar is not None:
            self.bar.close()


def durr_hoyer(problem: Problem, *, backend: Any = "auto", rng: Any = None, lam: float = 1.34,
               strategy: str = "auto", resolution: float | None = None, max_value_bits: int = 7,
               budget: float | str | None = None, layout: IndexLayout | None = None,
               max_memory_bytes: int | None = None, noise_model: Any = None, pass_manager: Any = None,
               callback: Callable[[int, float, int], object] | None = None,
               progress: bool | None = None, device: str = "cpu") -> SearchResult:
    """Method IV: Dürr–Høyer minimum finding over every state of ``problem.space``.

    ``backend``: ``'aer'`` (gate-level circuits on AerSimulator), ``'ideal'`` (exact
    measurement statistics), ``'auto'`` (Aer when the circuit has at most 16 qubits, else
    ideal), or a Qiskit ``BackendV2`` / ``BaseSamplerV2`` (compiled by ``pass_manager``, default
    a preset pass manager for the backend's target). ``strategy``: ``table``, ``separable`` or
    ``auto`` (separable when the problem is). ``budget``: Grover rotations, or ``"K sqrt(N)"``
    (default ``22.5 sqrt(N) + 1.4 log2(N)^2``). ``noise_model``: an Aer ``NoiseModel`` (backend
    ``aer``). ``callback(round, threshold, oracle_calls)`` after every round; ``progress``: a
    progress bar over the budget on stderr (default: on a terminal, once a run has taken 2 s).
    ``device``: ``cpu`` or ``gpu`` (Aer on an NVIDIA GPU; needs ``qiskit-aer-gpu``).
    ``wall_time_s`` excludes building and transpiling the circuits.

    Without a feasible state the result has ``success=False`` and ``fun = inf``: when the
    oracle's values (every indexed state's cost) hold no feasible one, the message is
    "no feasible state exists on this grid" (for ``layout``'s subset, Method V: "no feasible
    state found among the n sampled states (of N = ...)"), and no circuit is run when every
    state is infeasible (no oracle could mark one); a run that merely ended on an infeasible
    state says it found none among the states it measured.
    """
    if not lam > 1:
        raise ValueError(f"lam: the growth factor must be > 1, got {lam}")
    layout = ProductLayout(problem.space) if layout is None else layout
    seed, gen = seeded(rng)
    try:
        setup = prepare_search(problem, layout, backend, strategy=strategy, resolution=resolution,
                               max_value_bits=max_value_bits, max_memory_bytes=max_memory_bytes,
                               noise_model=noise_model, pass_manager=pass_manager, device=device)
    except NoFeasibleState:  # the quantization proved every indexed state infeasible: nothing to run
        first = int(layout.state_of_code(layout.valid_codes()[:1])[0])
        return from_finalists(
            problem, "durr-hoyer", [math.inf], index=[first], nfev=layout.num_states, wall_time_s=0.0, seed=seed,
            info={"N": layout.num_states, "layout": layout.kind, "index_qubits": layout.num_qubits,
                  "oracle": "not built: every state it would index is infeasible"},
            searched=layout.num_states)
    total = parse_budget(budget, layout.num_states)
    t0 = time.perf_counter()
    with _progress_bar(progress, total, f"durr-hoyer {problem.name}", callback) as cb:
        run = run_durr_hoyer(setup.sampler, setup.comparison, gen, lam=lam, budget=total, callback=cb)
    wall = time.perf_counter() - t0
    be = setup.sampler
    info = {**setup.info(), "lambda": lam, **be.info(), "N": run.N, "budget": run.budget, "rounds": run.rounds,
            "oracle_calls_to_final_minimum": run.first_found, "layout": layout.kind,
            "index_qubits": layout.num_qubits, "found_true_minimum": bool(run.value <= setup.comparison.min())}
    # the compared values cover every state the register indexes: none finite proves that none of
    # them is feasible; otherwise a run ending on an infeasible state saw only the states it measured
    table_infeasible = not math.isfinite(setup.comparison.min())
    return from_finalists(
        problem, "durr-hoyer", [run.value], index=[int(run.state)], nfev=run.nfev, wall_time_s=wall, seed=seed,
        history=tuple({"stage": "durr-hoyer", **h} for h in run.history), info=info,
        oracle_calls=run.oracle_calls, circuits_run=be.circuits_run, shots=be.shots,
        searched=layout.num_states if table_infeasible else min(run.nfev, problem.space.size - 1))


def quantum_random(problem: Problem, n_samples: int | None = None, *, backend: Any = "auto", rng: Any = None,
                   lam: float = 1.34, resolution: float | None = None, max_value_bits: int = 7,
                   budget: float | str | None = None, max_memory_bytes: int | None = None,
                   noise_model: Any = None, pass_manager: Any = None,
                   callback: Callable[[int, float, int], object] | None = None,
                   progress: bool | None = None, device: str = "cpu") -> SearchResult:
    """Method V: Dürr–Høyer over ``n_samples`` states drawn uniformly at random.

    A packed register indexes the subset (``ceil(log2 n)`` qubits); the oracle is a table
    oracle over the subset, whose costs are evaluated classically to compile it
    (``info['oracle_table_evals']``).
    """
    n = check_positive_int("n_samples", problem.search_defaults.n_samples(n_samples, problem.space.size))
    seed, gen = seeded(rng)
    subset = problem.space.sample(n, gen)
    layout = PackedLayout(problem.space, subset)
    res = durr_hoyer(problem, backend=backend, rng=gen, lam=lam, strategy="table" if resolution is not None else "auto",
                     resolution=resolution, max_value_bits=max_value_bits, budget=budget, layout=layout,
                     max_memory_bytes=max_memory_bytes, noise_model=noise_model, pass_manager=pass_manager,
                     callback=callback, progress=progress, device=device)
    info = dict(res.info, oracle_table_evals=n, subset_size=n, space_N=problem.space.size)
    return res.replace(method="quantum-random", seed=seed, info=info)


def quantum_hybrid(problem: Problem, n_samples: int | None = None, radius: Any = None, step: Any = None, *,
                   backend: Any = "auto", rng: Any = None, lam: float = 1.34, resolution: float | None = None,
                   max_value_bits: int = 7, refine_budget: int = 10**6,
                   max_memory_bytes: int | None = None, noise_model: Any = None, pass_manager: Any = None,
                   callback: Callable[[int, float, int], object] | None = None,
                   progress: bool | None = None, device: str = "cpu") -> SearchResult:
    """Method VI: Method V, then Dürr–Høyer over the refined grid around its result.

    The refinement is the classical hybrid's (:func:`qtraj.classical.hybrid`, through the
    shared two-stage driver): the preset's windows (Example F's on ``paper-A``) or the
    generic default.
    """

    def first(p: Problem, n: int, gen: np.random.Generator) -> SearchResult:
        return quantum_random(p, n, backend=backend, rng=gen, lam=lam, resolution=resolution,
                              max_value_bits=max_value_bits, max_memory_bytes=max_memory_bytes,
                              noise_model=noise_model, pass_manager=pass_manager, callback=callback, progress=progress,
                              device=device)

    def second(fine: Problem, gen: np.random.Generator) -> SearchResult:
        return durr_hoyer(fine, backend=backend, rng=gen, lam=lam, resolution=resolution,
                          max_value_bits=max_value_bits, max_memory_bytes=max_memory_bytes,
                          noise_model=noise_model, pass_manager=pass_manager, callback=callback, progress=progress,
                              device=device)

    return two_stage(problem, "quantum-hybrid", first, second, n_samples=n_samples, radius=radius, step=step,
                     refine_budget=refine_budget, rng=rng, stage_names=("quantum-random", "refined-durr-hoyer"))
