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

import dataclasses
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._limits import check_memory, fmt_count
from .._two_stage import two_stage
from .._validation import (
    ArgumentTypeError,
    accepts_seed,
    as_generator,
    check_float,
    check_positive_int,
    seeded,
)
from ..problems.base import Problem
from ..result import RunClock, SearchResult, from_finalists
from .constants import DEFAULT_LAMBDA, DEFAULT_MAX_VALUE_BITS
from .devices import fake_device, is_fake_device_name
from .encoding import (
    NoFeasibleState,
    QuantizedCost,
    check_problem_circuit,
    check_quantized_circuit,
    problem_cost,
)
from .layout import IndexLayout, PackedLayout, ProductLayout
from .options import QuantumOptions
from .samplers import (
    AerBackend,
    IdealBackend,
    QiskitBackend,
    QuantumBackend,
    aer_device,
)

__all__ = ["durr_hoyer", "quantum_random", "quantum_hybrid", "dh_budget", "parse_budget", "prepare_search", "run_durr_hoyer",
           "Comparison", "RankComparison", "LazyComparison", "SearchSetup", "DHRun", "AUTO_AER_QUBITS", "QuantumOptions"]

#: the largest circuit ``backend="auto"`` hands to Aer, in qubits (index + value); above it, the
#: ideal backend. Measured here (2 shared cores): a whole Dürr–Høyer run of ``paper-A --levels 6``
#: (1,296 states, 19 qubits) takes about a minute on Aer (``benchmarks/bench_aer_sizes.py``)
AUTO_AER_QUBITS = 19

_BACKEND_NAMES = ("aer", "ideal", "generic", "branches", "auto")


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


class LazyComparison:
    """The comparison values of the arithmetic oracle, computed only for the states measured.

    A state's value is the integer the family's reversible circuit writes into its cost
    register (:meth:`~qtraj.reversible.ReversibleCost.emulate`, ``+inf`` where ``valid = 0``):
    exactly what the oracle compares with the threshold. No table is built: each distinct
    state is emulated once (:attr:`evaluated` holds them, in the order first seen), so the
    classical side of Dürr–Høyer evaluates only the candidates it measures. :meth:`min` is
    unknown (``nan``) without a table.
    """

    def __init__(self, problem: Problem, rc: Any, N: int):
        self.space = problem.space
        self.rc = rc
        self.N = int(N)
        self.evaluated: dict[int, float] = {}

    def __call__(self, state: int) -> float:
        if state < 0:
            return math.inf
        s = int(state)
        v = self.evaluated.get(s)
        if v is None:
            digits = [int(d) for d in self.space.digits(np.array([s], dtype=np.int64))[0]]
            q = self.rc.emulate(digits)
            v = math.inf if q is None else float(q)
            self.evaluated[s] = v
        return v

    def min(self) -> float:
        return math.nan

    def random_state(self, gen: np.random.Generator) -> int:
        return int(gen.integers(0, self.N))


@dataclass(frozen=True)
class SearchSetup:
    """What Dürr–Høyer's loop needs, built in one step: the sampler and the compared values.

    ``quantization``: the oracle's quantized cost (``None`` when the ideal backend compares
    exact costs); ``backend_auto``: what ``backend="auto"`` chose; ``resources``: the
    Grover iterate's transpiled resources for circuit backends; ``phases_s``: the seconds
    spent tabulating the costs (``tabulation``) and building the sampler and its circuits
    (``build``); ``tabulated``: the cost evaluations the tabulation made (the states the
    register indexes).
    """

    sampler: QuantumBackend
    comparison: Comparison | RankComparison | LazyComparison
    quantization: QuantizedCost | None = None
    backend_auto: str | None = None
    resources: dict[str, Any] | None = None
    phases_s: dict[str, float] = field(default_factory=dict)
    tabulated: int = 0
    arithmetic: dict[str, Any] | None = None

    def info(self) -> dict[str, Any]:
        """The result's ``info`` entries describing the backend and the comparison."""
        out: dict[str, Any] = {}
        if self.backend_auto is not None:
            out["backend_auto"] = self.backend_auto
        if self.arithmetic is not None:
            out["oracle"] = "arithmetic"
            out["arithmetic"] = self.arithmetic
            out["cost_table"] = ("none built: the oracle computes the cost reversibly; only the measured "
                                 "candidates are evaluated classically")
        elif self.quantization is None:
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
                   resolution: float | None = None, max_value_bits: int = DEFAULT_MAX_VALUE_BITS,
                   max_memory_bytes: int | None = None, noise_model: Any = None,
                   pass_manager: Any = None, device: str = "cpu", aer_method: str | None = None,
                   arithmetic_options: Any = None) -> SearchSetup:
    """Validate the backend, quantize the costs once, build the sampler and the compared values.

    ``strategy="arithmetic"`` (the oracle; see :func:`durr_hoyer`) quantizes nothing: the
    family's reversible circuit computes the cost (:func:`_prepare_arithmetic`).

    For circuit backends the values are the oracle's quantized costs; for ``ideal`` they
    are the same quantized costs when ``resolution`` or ``strategy`` is given, else the
    exact batch costs (the limit of fine resolution, used for the paper's full-size grids).
    ``auto`` takes Aer when the circuit has at most :data:`AUTO_AER_QUBITS` qubits.
    ``noise_model`` (an Aer ``NoiseModel``) needs backend ``aer``; ``pass_manager`` compiles
    the circuits for a Qiskit backend or sampler. ``device``: ``cpu`` or ``gpu`` (Aer on an
    NVIDIA GPU, needs ``qiskit-aer-gpu``; refused at once when missing; ``auto`` then means ``aer``).
    """
    t_start = time.perf_counter()
    if strategy == "arithmetic":
        setup = _prepare_arithmetic(problem, layout, backend, max_memory_bytes=max_memory_bytes, noise_model=noise_model,
                                    pass_manager=pass_manager, device=device, aer_method=aer_method,
                                    resolution=resolution, options=arithmetic_options)
        return dataclasses.replace(setup, phases_s={"build": time.perf_counter() - t_start})
    if aer_method is not None:
        raise ValueError(f"aer_method: applies to oracle 'arithmetic' (the table and separable oracles run on Aer's "
                         f"statevector), got aer_method={aer_method!r} with oracle {strategy!r}")
    if is_fake_device_name(backend):
        backend = fake_device(backend)
    name = _check_backend(backend)
    if name == "branches":
        raise ValueError("backend 'branches': the branch simulator runs the arithmetic oracle's circuits (oracle "
                         "'arithmetic'); the table and separable oracles run on 'aer', 'ideal' or a Qiskit backend")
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
        return _timed(SearchSetup(IdealBackend(states, vals), Comparison(states, vals, problem.space.size, N), None,
                                  auto), t_start, time.perf_counter(), N)
    if quant is None:
        quant = problem_cost(problem, layout, strategy, resolution, max_value_bits)
    if name != "ideal":
        check_quantized_circuit(quant, statevector=name == "aer", limit=max_memory_bytes,
                                hint="use backend='ideal' or a smaller instance (levels=...)")
    codes = layout.valid_codes()
    states = layout.state_of_code(codes)
    vals = quant.q_of_codes(codes).astype(float)
    comparison = Comparison(states, vals, problem.space.size, N)
    t_tab = time.perf_counter()
    if name == "ideal":
        return _timed(SearchSetup(IdealBackend(states, vals), comparison, quant, auto), t_start, t_tab, N)
    if name == "aer":
        be: AerBackend | QiskitBackend = AerBackend(quant, max_memory_bytes=max_memory_bytes, noise_model=noise_model,
                                                    device=dev)
    elif name == "generic":
        from qiskit.providers.fake_provider import GenericBackendV2

        device = GenericBackendV2(layout.num_qubits + quant.value_bits, seed=0, noise_info=False)
        be = QiskitBackend(quant, device, max_memory_bytes=max_memory_bytes, pass_manager=pass_manager)
    else:
        be = QiskitBackend(quant, backend, max_memory_bytes=max_memory_bytes, pass_manager=pass_manager)
    return _timed(SearchSetup(be, comparison, quant, auto, be.iterate_resources()), t_start, t_tab, N)


def _timed(setup: SearchSetup, t_start: float, t_tab: float, tabulated: int) -> SearchSetup:
    """``setup`` with its account: tabulation from ``t_start`` to ``t_tab``, build from then to now."""
    return dataclasses.replace(setup, phases_s={"tabulation": t_tab - t_start, "build": time.perf_counter() - t_tab},
                               tabulated=int(tabulated))


def _prepare_arithmetic(problem: Problem, layout: IndexLayout, backend: Any, *, max_memory_bytes: int | None,
                        noise_model: Any, pass_manager: Any, device: str, aer_method: str | None,
                        resolution: float | None, options: Any) -> SearchSetup:
    """The sampler and the lazy comparison of the arithmetic oracle: no cost is tabulated."""
    from .arithmetic import arithmetic_cost, product_layout_of
    from .arithmetic_aer import ArithmeticAerBackend
    from .branches import ArithmeticBranchBackend

    if not (isinstance(backend, str) and backend in ("aer", "auto", "branches")):
        raise ValueError(f"oracle 'arithmetic': runs its circuits on backend 'aer' (statevector or matrix_product_state) "
                         f"or 'branches' (qtraj's exact branch simulator); got backend={backend!r} (the ideal backend "
                         "needs every state's cost: use oracle 'table')")
    if backend == "branches" and (aer_method is not None or aer_device(device) != "CPU"):
        raise ValueError("backend 'branches': aer_method and device apply to backend 'aer'")
    if noise_model is not None:
        raise ValueError("oracle 'arithmetic': noise_model is not supported (a noisy 100-qubit circuit has no MPS form); "
                         "use oracle 'table' or 'separable'")
    if pass_manager is not None:
        raise ValueError("oracle 'arithmetic': pass_manager applies to a Qiskit backend or sampler, not to backend 'aer'")
    if resolution is not None:
        raise ValueError("oracle 'arithmetic': resolution does not apply (the fixed-point width is the family's); "
                         "pass the family's options instead")
    rc = arithmetic_cost(problem, options)
    lay = product_layout_of(rc, layout)
    be: QuantumBackend
    if backend == "branches":
        be = ArithmeticBranchBackend(rc, lay)
    else:
        be = ArithmeticAerBackend(rc, lay, aer_method, max_memory_bytes=max_memory_bytes, device=aer_device(device))
    info = {"reversible_cost": dict(rc.info()), "word_bits": int(rc.word_bits), "fraction_bits": int(rc.fraction_bits),
            "threshold": "a register of word_bits + 1 qubits loaded by X gates at the start of each round's circuit; "
                         "one compiled iterate serves every round"}
    auto = "chose aer (oracle 'arithmetic')" if backend == "auto" else None
    return SearchSetup(be, LazyComparison(problem, rc, lay.num_states), None, auto, None, arithmetic=info)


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


def run_durr_hoyer(sampler: QuantumBackend, comparison: Comparison | RankComparison | LazyComparison, rng: Any = None, *,
                   lam: float = DEFAULT_LAMBDA, budget: float | str | None = None,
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


@accepts_seed
def durr_hoyer(problem: Problem, *, backend: Any = "auto", rng: Any = None, lam: float = DEFAULT_LAMBDA,
               strategy: str | None = None, resolution: float | None = None, max_value_bits: int = DEFAULT_MAX_VALUE_BITS,
               budget: float | str | None = None, layout: IndexLayout | None = None,
               max_memory_bytes: int | None = None, noise_model: Any = None, pass_manager: Any = None,
               callback: Callable[[int, float, int], object] | None = None,
               progress: bool | None = None, device: str = "cpu", oracle: str = "auto",
               aer_method: str | None = None, arithmetic_options: Any = None,
               options: QuantumOptions | None = None) -> SearchResult:
    """Method IV: Dürr–Høyer minimum finding over every state of ``problem.space``.

    ``backend``: ``'aer'`` (gate-level circuits on AerSimulator), ``'ideal'`` (exact
    measurement statistics), ``'auto'`` (Aer when the circuit has at most
    :data:`AUTO_AER_QUBITS` = 19 qubits, else ideal), or a Qiskit ``BackendV2`` / ``BaseSamplerV2``
    (compiled by ``pass_manager``, default a preset pass manager for the backend's target).
    ``oracle`` (``strategy`` is its older name): ``table``, ``separable``, ``arithmetic`` or
    ``auto`` (separable when the problem is, else table). ``budget``: Grover rotations, or
    ``"K sqrt(N)"`` (default ``22.5 sqrt(N) + 1.4 log2(N)^2``). ``noise_model``: an Aer
    ``NoiseModel`` (backend ``aer``). ``callback(round, threshold, oracle_calls)`` after every
    round; ``progress``: a progress bar over the budget on stderr (default: on a terminal, once
    a run has taken 2 s). ``device``: ``cpu`` or ``gpu`` (Aer on an NVIDIA GPU; needs
    ``qiskit-aer-gpu``). ``options``: the same options as one
    :class:`~qtraj.quantum.options.QuantumOptions` (then give none of them as keywords).
    ``wall_time_s`` is the whole run: tabulating the N costs the oracle (or the ideal backend)
    needs, building and transpiling the circuits, the rounds and the finalists, split in
    ``info["phases_s"]``; ``nfev`` counts the N tabulated costs and the measured states'
    look-ups (``info["cost_evals"]``: ``tabulation``, ``search``).

    **The arithmetic oracle** (``oracle="arithmetic"``, problems with the capability
    ``"arithmetic"``): the family's reversible circuit computes the fixed-point cost from the
    index register (:mod:`qtraj.quantum.arithmetic`) and no cost is tabulated. The circuits
    run on Aer (``backend`` ``aer`` or ``auto``); ``aer_method``: ``statevector``,
    ``matrix_product_state`` or ``None`` (statevector up to
    :data:`~qtraj.quantum.arithmetic_aer.STATEVECTOR_MAX_QUBITS` qubits, MPS beyond).
    ``arithmetic_options``: keywords for ``problem.reversible_cost``. The classical side
    evaluates only the candidates it measures: each distinct measured state once in fixed
    point (the next threshold) and once with the float cost (the answer), so ``nfev`` is the
    number of distinct candidates; the answer is the candidate with the best float cost, and
    ``info['fixed_point_ranking']`` says where the fixed-point order of the candidates
    disagrees with the float order.

    Without a feasible state the result has ``success=False`` and ``fun = inf``: when the
    oracle's values (every indexed state's cost) hold no feasible one, the message is
    "no feasible state exists on this grid" (for ``layout``'s subset, Method V: "no feasible
    state found among the n sampled states (of N = ...)"), and no circuit is run when every
    state is infeasible (no oracle could mark one); a run that merely ended on an infeasible
    state says it found none among the states it measured.
    """
    opts = QuantumOptions.build(options, strategy, backend=backend, lam=lam, oracle=oracle, resolution=resolution,
                                max_value_bits=max_value_bits, max_memory_bytes=max_memory_bytes,
                                noise_model=noise_model, pass_manager=pass_manager, callback=callback,
                                progress=progress, device=device, aer_method=aer_method,
                                arithmetic_options=arithmetic_options)
    return _durr_hoyer(problem, opts, rng=rng, budget=budget, layout=layout)


def _durr_hoyer(problem: Problem, opts: QuantumOptions, *, rng: Any = None, budget: float | str | None = None,
                layout: IndexLayout | None = None) -> SearchResult:
    """:func:`durr_hoyer` with its options as one record."""
    clock = RunClock()
    layout = ProductLayout(problem.space) if layout is None else layout
    seed, gen = seeded(rng)
    try:
        setup = prepare_search(problem, layout, opts.backend, strategy=opts.oracle, resolution=opts.resolution,
                               max_value_bits=opts.max_value_bits, max_memory_bytes=opts.max_memory_bytes,
                               noise_model=opts.noise_model, pass_manager=opts.pass_manager, device=opts.device,
                               aer_method=opts.aer_method, arithmetic_options=opts.arithmetic_options)
    except NoFeasibleState:  # the quantization proved every indexed state infeasible: nothing to run
        first = int(layout.state_of_code(layout.valid_codes()[:1])[0])
        clock.add("tabulation", clock.elapsed())
        return from_finalists(
            problem, "durr-hoyer", [math.inf], index=[first], nfev=layout.num_states, clock=clock, seed=seed,
            cost_evals={"tabulation": layout.num_states},
            info={"N": layout.num_states, "layout": layout.kind, "index_qubits": layout.num_qubits,
                  "oracle": "not built: every state it would index is infeasible"},
            searched=layout.num_states)
    for phase, seconds in setup.phases_s.items():
        clock.add(phase, seconds)
    total = parse_budget(budget, layout.num_states)
    t0 = time.perf_counter()
    with clock.phase("search"), _progress_bar(opts.progress, total, f"durr-hoyer {problem.name}", opts.callback) as cb:
        run = run_durr_hoyer(setup.sampler, setup.comparison, gen, lam=opts.lam, budget=total, callback=cb)
    wall = time.perf_counter() - t0
    be = setup.sampler
    info = {**setup.info(), "lambda": opts.lam, **be.info(), "N": run.N, "budget": run.budget, "rounds": run.rounds,
            "oracle_calls_to_final_minimum": run.first_found, "layout": layout.kind,
            "index_qubits": layout.num_qubits}
    if isinstance(setup.comparison, LazyComparison):
        return _arithmetic_result(problem, setup.comparison, run, info, seed=seed, be=be, clock=clock, search_wall=wall)
    info["found_true_minimum"] = bool(run.value <= setup.comparison.min())
    # the compared values cover every state the register indexes: none finite proves that none of
    # them is feasible; otherwise a run ending on an infeasible state saw only the states it measured
    table_infeasible = not math.isfinite(setup.comparison.min())
    return from_finalists(
        problem, "durr-hoyer", [run.value], index=[int(run.state)], nfev=setup.tabulated + run.nfev, clock=clock,
        cost_evals={"tabulation": setup.tabulated, "search": run.nfev}, seed=seed,
        history=tuple({"stage": "durr-hoyer", **h} for h in run.history), info=info,
        oracle_calls=run.oracle_calls, circuits_run=be.circuits_run, shots=be.shots,
        searched=layout.num_states if table_infeasible else min(run.nfev, problem.space.size - 1))


def fixed_point_ranking(states: Any, fixed: Any, floats: Any, limit: int = 10) -> dict[str, Any]:
    """Where the fixed-point order of ``states`` disagrees with their float costs.

    ``discordant_pairs``: pairs ranked one way by the fixed-point values and the other way
    by the float costs (``+inf`` for infeasible; a fixed-point tie between different float
    costs counts too); ``examples``: up to ``limit`` of them as ``[state_a, state_b]`` with
    ``a`` the fixed-point smaller (or tied, first seen).
    """
    st = np.asarray(states, dtype=np.int64)
    fx = np.asarray(fixed, dtype=float)
    fl = np.asarray(floats, dtype=float)
    examples: list[list[int]] = []
    count = 0
    for i in range(st.size):
        for j in range(i + 1, st.size):
            a, b = (i, j) if fx[i] <= fx[j] else (j, i)
            if fx[a] == fx[b] == math.inf:
                continue
            if (fx[a] < fx[b] and fl[a] > fl[b]) or (fx[a] == fx[b] and fl[a] != fl[b]):
                count += 1
                if len(examples) < limit:
                    examples.append([int(st[a]), int(st[b])])
    best_fixed = int(st[int(np.argmin(fx))]) if st.size else None
    best_float = int(st[int(np.argmin(fl))]) if st.size else None
    return {"candidates": int(st.size), "discordant_pairs": count, "examples": examples,
            "fixed_point_best": best_fixed, "float_best": best_float,
            "agree_on_best": bool(best_fixed == best_float or (st.size and fl[st == best_fixed][0] == np.min(fl)))}


def _arithmetic_result(problem: Problem, comp: LazyComparison, run: DHRun, info: dict[str, Any], *, seed: int | None,
                       be: QuantumBackend, clock: RunClock, search_wall: float) -> SearchResult:
    """The result of an arithmetic-oracle run: only the measured candidates evaluated (see :func:`durr_hoyer`)."""
    states = np.array(list(comp.evaluated), dtype=np.int64)
    fixed = np.array([comp.evaluated[int(s)] for s in states], dtype=float)
    with clock.phase("search"):  # the float cost of each measured candidate: the answer is the float-best
        floats = np.asarray(problem.cost(states), dtype=float)
    ranking = fixed_point_ranking(states, fixed, floats)
    k = int(states.size)
    info = {**info, "fixed_point_evals": k, "float_cost_evals": k, "accurate_cost_evals": k,
            "fixed_point_ranking": ranking, "durr_hoyer_state": int(run.state),
            "found_true_minimum": None,
            "found_true_minimum_note": "unknown without a cost table: compare with method 'exhaustive'",
            "search_time_s": search_wall}
    message = ""
    if not ranking["agree_on_best"]:
        message = (f"fixed point and float cost disagree on the best of the {k} measured candidates: Dürr–Høyer's "
                   f"state {ranking['fixed_point_best']} (fixed point), the answer state {ranking['float_best']} "
                   "(float cost)")
    return from_finalists(
        problem, "durr-hoyer", floats, index=states, nfev=k, clock=clock, cost_evals={"search": k}, seed=seed,
        history=tuple({"stage": "durr-hoyer", **h} for h in run.history), info=info, message=message,
        oracle_calls=run.oracle_calls, circuits_run=be.circuits_run, shots=be.shots,
        searched=min(k, problem.space.size - 1))


@accepts_seed
def quantum_random(problem: Problem, n_samples: int | None = None, *, backend: Any = "auto", rng: Any = None,
                   lam: float = DEFAULT_LAMBDA, resolution: float | None = None, max_value_bits: int = DEFAULT_MAX_VALUE_BITS,
                   budget: float | str | None = None, max_memory_bytes: int | None = None,
                   noise_model: Any = None, pass_manager: Any = None,
                   callback: Callable[[int, float, int], object] | None = None,
                   progress: bool | None = None, device: str = "cpu",
                   options: QuantumOptions | None = None) -> SearchResult:
    """Method V: Dürr–Høyer over ``n_samples`` states drawn uniformly at random.

    A packed register indexes the subset (``ceil(log2 n)`` qubits); the oracle is a table
    oracle over the subset, whose costs are evaluated classically to compile it
    (``info['oracle_table_evals']``). ``options``: the quantum options as one
    :class:`~qtraj.quantum.options.QuantumOptions` (see :func:`durr_hoyer`).
    """
    opts = QuantumOptions.build(options, backend=backend, lam=lam, resolution=resolution,
                                max_value_bits=max_value_bits, max_memory_bytes=max_memory_bytes,
                                noise_model=noise_model, pass_manager=pass_manager, callback=callback,
                                progress=progress, device=device)
    return _quantum_random(problem, n_samples, opts, rng=rng, budget=budget)


def _quantum_random(problem: Problem, n_samples: int | None, opts: QuantumOptions, *, rng: Any = None,
                    budget: float | str | None = None) -> SearchResult:
    t0 = time.perf_counter()
    if opts.oracle not in ("auto", "table"):
        raise ValueError(f"oracle {opts.oracle!r}: Method V indexes a random subset with a table oracle (oracle 'table')")
    n = check_positive_int("n_samples", problem.search_defaults.n_samples(n_samples, problem.space.size))
    seed, gen = seeded(rng)
    subset = problem.space.sample(n, gen)
    layout = PackedLayout(problem.space, subset)
    sub = opts.replace(oracle="table" if opts.resolution is not None else "auto")
    t_sample = time.perf_counter() - t0
    res = _durr_hoyer(problem, sub, rng=gen, budget=budget, layout=layout)
    info = dict(res.info, oracle_table_evals=n, subset_size=n, space_N=problem.space.size,
                phases_s={"sample": t_sample, **res.info["phases_s"]})
    return res.replace(method="quantum-random", seed=seed, info=info, wall_time_s=res.wall_time_s + t_sample)


@accepts_seed
def quantum_hybrid(problem: Problem, n_samples: int | None = None, radius: Any = None, step: Any = None, *,
                   backend: Any = "auto", rng: Any = None, lam: float = DEFAULT_LAMBDA, resolution: float | None = None,
                   max_value_bits: int = DEFAULT_MAX_VALUE_BITS, refine_budget: int = 10**6,
                   max_memory_bytes: int | None = None, noise_model: Any = None, pass_manager: Any = None,
                   callback: Callable[[int, float, int], object] | None = None,
                   progress: bool | None = None, device: str = "cpu",
                   options: QuantumOptions | None = None) -> SearchResult:
    """Method VI: Method V, then Dürr–Høyer over the refined grid around its result.

    The refinement is the classical hybrid's (:func:`qtraj.classical.hybrid`, through the
    shared two-stage driver): the preset's windows (Example F's on ``paper-A``) or the
    generic default. ``options``: the quantum options as one
    :class:`~qtraj.quantum.options.QuantumOptions` (see :func:`durr_hoyer`).
    """
    opts = QuantumOptions.build(options, backend=backend, lam=lam, resolution=resolution,
                                max_value_bits=max_value_bits, max_memory_bytes=max_memory_bytes,
                                noise_model=noise_model, pass_manager=pass_manager, callback=callback,
                                progress=progress, device=device)

    def first(p: Problem, n: int, gen: np.random.Generator) -> SearchResult:
        return _quantum_random(p, n, opts, rng=gen)

    def second(fine: Problem, gen: np.random.Generator) -> SearchResult:
        return _durr_hoyer(fine, opts, rng=gen)

    return two_stage(problem, "quantum-hybrid", first, second, n_samples=n_samples, radius=radius, step=step,
                     refine_budget=refine_budget, rng=rng, stage_names=("quantum-random", "refined-durr-hoyer"))
