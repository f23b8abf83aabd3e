"""The method table: every search method by name, with its options declared once.

``solve(problem, method, **options)`` is the one entry point. :data:`METHODS` maps a
name to a :class:`Method`: the function that runs it, the paper's method number, the
problem capability it needs (``dp`` needs separable terms, ``exact`` and
``branch-and-bound`` need the family's own search, see
:attr:`qtraj.problems.Problem.capabilities`) and its :class:`Option` declarations. The
``qtraj solve`` command builds its flags from these declarations, and refuses a flag
the chosen method does not take.

Nothing registers itself: to add a method, add a :class:`Method` to the table below
(or, in your own code, call its function directly: every method is a plain function
``f(problem, **options) -> SearchResult``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from ._validation import ArgumentTypeError, check_options
from .classical import dynamic_programming, exhaustive, hybrid, random_search
from .problems.base import CAPABILITIES, Problem
from .problems.registry import get_problem
from .quantum.constants import DEFAULT_LAMBDA, DEFAULT_MAX_VALUE_BITS
from .quantum.minimum_finding import durr_hoyer, quantum_hybrid, quantum_random
from .result import SearchResult

__all__ = ["Option", "Method", "METHODS", "AUTO", "choose_method", "solve"]

#: the value kinds an option may have (how the command line parses it)
KINDS = ("int", "float", "str", "bool", "floats")


@dataclass(frozen=True)
class Option:
    """One keyword option of a method.

    ``name``: the keyword argument; ``kind``: one of :data:`KINDS` (``floats``: one number
    or a comma-separated list); ``flag``: the ``qtraj solve`` flag (``None``: API only);
    ``choices``: the accepted values of a ``str`` option.
    """

    name: str
    kind: str
    help: str
    flag: str | None = ""
    choices: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"Option {self.name!r}: kind must be one of {KINDS}, got {self.kind!r}")
        if self.flag == "":
            object.__setattr__(self, "flag", "--" + self.name.replace("_", "-"))


@dataclass(frozen=True)
class Method:
    """A search method: ``func(problem, **options) -> SearchResult`` and what it accepts."""

    name: str
    func: Callable[..., SearchResult]
    summary: str
    options: tuple[Option, ...] = ()
    paper: str | None = None
    requires: str | None = None
    option_names: frozenset[str] = field(init=False)

    def __post_init__(self) -> None:
        if self.requires is not None and self.requires not in CAPABILITIES:
            raise ValueError(f"Method {self.name!r}: unknown capability {self.requires!r}")
        object.__setattr__(self, "option_names", frozenset(o.name for o in self.options))

    def check(self, problem: Problem, options: Mapping[str, Any]) -> None:
        """Refuse, with one clear message, a problem without the needed capability or an undeclared option."""
        if self.requires is not None and not problem.supports(self.requires):
            having = ", ".join(_classes_with(self.requires)) or "none loaded"
            raise ArgumentTypeError(
                f"method {self.name!r} needs a problem with capability {self.requires!r} ({having}); "
                f"{problem.name!r} ({type(problem).__name__}) declares {sorted(problem.capabilities) or 'none'}")
        unknown = sorted(set(options) - self.option_names)
        if unknown:
            accepted = ", ".join(sorted(self.option_names)) or "none"
            raise TypeError(f"method {self.name!r}: unknown option(s) {unknown}; accepted: {accepted}")
        check_options(dict(options))  # every numeric option's range, in one place (qtraj._validation)


def _classes_with(capability: str) -> list[str]:
    """Names of the loaded Problem classes that declare ``capability`` (for error messages)."""
    # the abstract root is checked here: mypy allows only concrete classes in a list[type[Problem]]
    out: set[str] = {Problem.__name__} if capability in Problem.capabilities else set()
    todo: list[type[Problem]] = Problem.__subclasses__()
    while todo:
        cls = todo.pop()
        todo.extend(cls.__subclasses__())
        if capability in cls.capabilities:
            out.add(cls.__name__)
    return sorted(out)


# ---------------------------------------------------------------- options
def _opt(name: str, kind: str, help: str, flag: str | None = "", choices: tuple[str, ...] | None = None) -> Option:
    return Option(name, kind, help, flag, choices)


_SAMPLES = _opt("n_samples", "int", "states drawn at random (default: the preset's, else min(5000, N))", "--samples")
_SEED = _opt("rng", "int", "random seed (an int; the API also takes a numpy Generator)", "--seed")
_PROGRESS = _opt("progress", "bool", "show a progress bar (default: when the search takes more than ~3 s on a terminal)")
_MAX_SECONDS = _opt("max_seconds", "float", "refuse a search estimated to take longer (seconds)")
_FINALISTS = _opt("finalists", "int", "candidates re-evaluated with the accurate cost")
_RADIUS = _opt("radius", "floats", "hybrid: half-width of the refined window (one number or one per variable)")
_STEP = _opt("step", "floats", "hybrid: step of the refined grid (one number or one per variable)")
_REFINE = _opt("refine_budget", "int", "hybrid: the most refined states when radius/step are not given")
_BACKEND = _opt("backend", "str", "quantum backend: aer (gate-level on AerSimulator), ideal (exact statistics), "
                "generic (a device-like target: Qiskit's GenericBackendV2, routed ISA circuits, noiseless), branches (oracle "
                "arithmetic only: qtraj's exact branch simulator of the same circuits) or auto "
                "(Aer when the circuit has <= 19 qubits, else ideal), or fake_NAME (an IBM calibrated fake device: "
                "routed, with its noise; the 'devices' extra); the API also takes any Qiskit BackendV2 or BaseSamplerV2")
_LAM = _opt("lam", "float", f"Dürr–Høyer's growth factor lambda (> 1; default {DEFAULT_LAMBDA})")
_RESOLUTION = _opt("resolution", "float", "cost units per integer step of the oracle (default: automatic)")
_VALUE_BITS = _opt("max_value_bits", "int", "the most value-register bits of the automatic resolution "
                   f"(default {DEFAULT_MAX_VALUE_BITS})")
_BUDGET = _opt("budget", "str", "Grover rotations before stopping: a number, or 'K sqrt(N)' "
               "(default 22.5 sqrt(N) + 1.4 log2(N)^2)")
_MEMORY = _opt("max_memory_bytes", "int", "refuse circuits whose statevector needs more memory (bytes)")
_NOISE = _opt("noise_model", "str", "noise on Aer: an Aer NoiseModel (API), or on the command line "
              "'depolarizing:P' (two-qubit depolarizing error P on every cx, P/10 on one-qubit gates)", "--noise")
_PASS_MANAGER = _opt("pass_manager", "str", "compiles the circuits for a Qiskit backend or sampler (API only)", flag=None)
_CALLBACK = _opt("callback", "str", "callback(round, threshold, oracle_calls) after every round (API only)", flag=None)
_DEVICE = _opt("device", "str", "where Aer simulates: cpu, or gpu (needs an NVIDIA GPU and qiskit-aer-gpu)",
              choices=("cpu", "gpu"))
_CLIENT = _opt("client", "str", "a dask.distributed.Client to spread the search over (API only; on the command "
               "line: --cluster)", flag=None)
_OPTIONS = _opt("options", "str", "the quantum options as one QuantumOptions record (API only)", flag=None)
_QUANTUM = (_BACKEND, _SEED, _LAM, _RESOLUTION, _VALUE_BITS, _MEMORY, _NOISE, _PASS_MANAGER, _CALLBACK, _PROGRESS,
            _DEVICE)


def _exact(problem: Problem, **options: Any) -> SearchResult:
    return problem.exact_search(**options)


def _branch_and_bound(problem: Problem, **options: Any) -> SearchResult:
    return problem.branch_and_bound(**options)


_TABLE = (
    Method("exhaustive", exhaustive, "every state (the grid's global minimum)", paper="Method I", options=(
        _opt("top_k", "int", "keep the k best states"), _opt("chunk_size", "int", "states per chunk (memory bound)"),
        _PROGRESS, _MAX_SECONDS, _FINALISTS, _CLIENT)),
    Method("random", random_search, "distinct states drawn uniformly (Algorithm 1)", paper="Method II",
           options=(_SAMPLES, _SEED, _FINALISTS)),
    Method("hybrid", hybrid, "random search, then exhaustive search of a refined grid around its best",
           paper="Method III", options=(_SAMPLES, _RADIUS, _STEP, _SEED, _PROGRESS, _MAX_SECONDS, _REFINE)),
    Method("dp", dynamic_programming, "dynamic programming over a chain-separable cost (exact)", requires="separable"),
    Method("durr-hoyer", durr_hoyer, "Dürr–Høyer minimum finding over every state", paper="Method IV", options=(
        *_QUANTUM, _BUDGET,
        _opt("oracle", "str", "threshold oracle: table (from every cost), separable (from the cost's terms), arithmetic "
             "(the cost computed reversibly by the family's circuit, no table; backend aer or branches) or auto",
             choices=("table", "separable", "arithmetic", "auto")),
        _opt("strategy", "str", "the older name of --oracle", choices=("table", "separable", "arithmetic", "auto")),
        _opt("aer_method", "str", "Aer's simulation method for oracle arithmetic: statevector or matrix_product_state "
             "(default: statevector up to 20 qubits, else matrix_product_state)",
             choices=("statevector", "matrix_product_state")),
        _opt("arithmetic_options", "str", "keywords for the family's reversible_cost (a dict; API only)", flag=None),
        _OPTIONS,
        _opt("layout", "str", "the index layout (an IndexLayout; API only)", flag=None))),
    Method("quantum-random", quantum_random, "Dürr–Høyer over states drawn at random", paper="Method V",
           options=(_SAMPLES, *_QUANTUM, _BUDGET, _OPTIONS)),
    Method("quantum-hybrid", quantum_hybrid, "Method V, then Dürr–Høyer over a refined grid", paper="Method VI",
           options=(_SAMPLES, _RADIUS, _STEP, *_QUANTUM, _REFINE, _OPTIONS)),
    Method("exact", _exact, "the problem family's own exact search of the grid", requires="exact", options=(
        _opt("strategy", "str", "exact search strategy (moon landing: bisect, certify or all)",
             choices=("bisect", "certify", "all")),
        _FINALISTS, _opt("seed_tau", "float", "incumbent touchdown time for strategy 'certify'"), _PROGRESS)),
    Method("branch-and-bound", _branch_and_bound, "certified branch and bound over the grid",
           requires="branch-and-bound", options=(
               _opt("chords", "int", "chords of the inscribed polygon bounding the length"),
               _opt("tau", "float", "relative pruning tolerance"),
               _opt("root_depth", "int", "depth of the root split"),
               _opt("capacity", "int", "candidate buffer per root box"),
               _FINALISTS, _opt("incumbent", "floats", "a starting state (its values)"),
               _opt("batches", "int", "root boxes per progress step"), _PROGRESS, _CLIENT)),
)

#: ``polish``: every method takes it; :func:`solve` handles it after the search (qtraj.polish)
_POLISH = _opt("polish", "bool", "after the search, polish the best grid state with a bounded local method "
               "(scipy L-BFGS-B on the same parametrization; reports the grid and the polished optimum)")
_WITH_POLISH: tuple[Method, ...] = tuple(dataclasses.replace(m, options=(*m.options, _POLISH)) for m in _TABLE)

#: method name -> :class:`Method` (read-only)
METHODS: Mapping[str, Method] = MappingProxyType({m.name: m for m in _WITH_POLISH})


#: the method name that lets :func:`choose_method` pick one (the default of :func:`solve` and ``qtraj solve``)
AUTO = "auto"
#: ``auto`` takes the exhaustive search when it is estimated to take at most this many seconds
AUTO_EXHAUSTIVE_SECONDS = 2.0


def _chain_separable(problem: Problem) -> bool:
    """Whether the problem's separable terms are all on one variable or on neighbours ``(k, k+1)`` (dp's case)."""
    if not problem.supports("separable"):
        return False
    sep = problem.separable_terms()
    return sep is not None and all(len(t.variables) == 1 or (len(t.variables) == 2 and t.variables[1] == t.variables[0] + 1)
                                   for t in sep[1])


def choose_method(problem: Problem) -> tuple[str, str]:
    """The method ``auto`` runs on ``problem``, and why: ``(name, reason)``.

    In order: ``exhaustive`` when its estimate (N over the family's ``exhaustive_rate``) is
    at most :data:`AUTO_EXHAUSTIVE_SECONDS`; ``dp`` for a chain-separable cost (exact, its
    tables grow with the levels, not with N); ``exact`` or ``branch-and-bound`` when the
    family declares its own exact search; else ``exhaustive`` (which refuses, with its
    estimate, a search over its time limit). Every choice finds the grid's global minimum.

    >>> choose_method(get_problem("pwl-20"))[0], choose_method(get_problem("paper-moon"))[0]
    ('dp', 'exact')
    """
    from ._limits import fmt_seconds, seconds_for

    est = seconds_for(problem.space.size, problem.exhaustive_rate)
    if est <= AUTO_EXHAUSTIVE_SECONDS:
        return "exhaustive", f"every state, {fmt_seconds(est)} by the estimate"
    if _chain_separable(problem):
        return "dp", "a chain-separable cost: dynamic programming is exact"
    if problem.supports("exact"):
        return "exact", "the family's own exact search"
    if problem.supports("branch-and-bound"):
        return "branch-and-bound", f"certified branch and bound (exhaustive: {fmt_seconds(est)})"
    return "exhaustive", f"every state, {fmt_seconds(est)} by the estimate"


def solve(problem: Problem | str, method: str = AUTO, **options: Any) -> SearchResult:
    """Solve ``problem`` (a :class:`~qtraj.problems.Problem` or a preset name) with ``method``.

    Methods (see :data:`METHODS`): ``auto`` (the default: :func:`choose_method` picks an exact
    method from the problem's capabilities and size; ``info["method_auto"]`` says why), ``exhaustive`` (I), ``random`` (II), ``hybrid`` (III),
    ``durr-hoyer`` (IV), ``quantum-random`` (V), ``quantum-hybrid`` (VI), ``dp``
    (separable problems), ``exact`` and ``branch-and-bound`` (where the family has one).
    Options are the method's (:attr:`Method.options`); an option the method does not
    declare raises ``TypeError`` naming the accepted ones. ``seed=`` is ``rng=`` for every random
    method (an int or a ``numpy.random.Generator``; both given: ``ValueError``). ``polish=True`` (every method)
    polishes the best grid state afterwards with a bounded local method
    (:func:`qtraj.polish.polish_result`): ``x``/``fun`` are then the polished, off-grid
    values and ``x_grid``/``fun_grid`` the grid optimum.
    """
    if isinstance(problem, str):
        problem = get_problem(problem)
    if not isinstance(problem, Problem):
        raise TypeError(f"problem: expected a qtraj Problem or a preset name, got {type(problem).__name__}")
    reason = None
    if method == AUTO:
        method, reason = choose_method(problem)
    try:
        m = METHODS[method]
    except (KeyError, TypeError):
        raise ValueError(f"method: unknown {method!r}; choose from {AUTO}, {', '.join(METHODS)}") from None
    if "seed" in options and "rng" in m.option_names:  # seed= is rng= (SciPy's and Qiskit's name)
        seed = options.pop("seed")
        if seed is not None and options.get("rng") is not None:
            raise ValueError(f"seed, rng: give one of them (they are the same), not both "
                             f"(seed={seed!r}, rng={options['rng']!r})")
        if seed is not None:
            options["rng"] = seed
    try:
        m.check(problem, options)
    except TypeError as exc:
        if reason is None:
            raise
        raise TypeError(f"{exc} (method auto chose {method}: {reason}; name a method to use these options)") from None
    polish = bool(options.pop("polish", False) or False)
    result = m.func(problem, **options)
    if reason is not None:
        result = result.replace(info={**result.info, "method_auto": f"chose {method}: {reason}"})
    if polish:
        from .polish import polish_result

        result = polish_result(problem, result)
    return result
