"""One frozen result type for every search method (classical and quantum).

Modelled on ``scipy.optimize.OptimizeResult``: ``x`` and ``fun`` mean what they
mean there (``fun`` is the *minimized* cost); ``objective`` is the physical
quantity (a time, an area, a final mass), which for maximization problems is
``-fun``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from ._limits import fmt_count
from .space import SearchSpace

__all__ = ["SearchResult", "RunClock", "from_finalists", "combine_stages", "to_jsonable", "NO_FEASIBLE_STATE",
           "NO_FEASIBLE_FOUND", "no_feasible_message"]

#: ``message`` of a result without a feasible state from a search that covered its whole grid
#: (exhaustive, dp, exact, branch-and-bound; Dürr–Høyer, whose oracle holds every state's cost;
#: random search drawing all N states): no state of the grid is feasible. Every message about
#: infeasibility starts with ``"no feasible state"``.
NO_FEASIBLE_STATE = "no feasible state exists on this grid"
#: ``message`` (a format string) of a result without a feasible state from a search that saw
#: only ``n`` of the grid's ``N`` states (random search, Method V's subset, a Dürr–Høyer run
#: that stopped before finding one): a feasible state may still exist among the others.
NO_FEASIBLE_FOUND = "no feasible state found among the {n:,} sampled states (of N = {N:,})"


class RunClock:
    """The wall time of one run, from the call to the answer, and the seconds of each phase.

    Every method starts one when it is called and reports :meth:`elapsed` as the result's
    ``wall_time_s`` and :attr:`phases` as ``info["phases_s"]`` (``tabulation``: the costs an
    oracle or a simulation tabulates, and dp's tables; ``build``: circuits built and
    transpiled; ``search``: the search or the simulated rounds; ``finalists``: the accurate
    re-evaluation of the best candidates; ``polish``). Phases never overlap, so their sum is
    at most the wall time.

    >>> clock = RunClock()
    >>> with clock.phase("search"):
    ...     pass
    >>> sorted(clock.phases) == ["search"] and clock.elapsed() >= clock.phases["search"]
    True
    """

    def __init__(self) -> None:
        self.start = time.perf_counter()
        self.phases: dict[str, float] = {}

    @contextlib.contextmanager
    def phase(self, name: str) -> Iterator[None]:
        """Time the block as phase ``name`` (added to the phase's earlier time)."""
        t = time.perf_counter()
        try:
            yield
        finally:
            self.add(name, time.perf_counter() - t)

    def add(self, name: str, seconds: float) -> None:
        """Add ``seconds`` to phase ``name``."""
        self.phases[name] = self.phases.get(name, 0.0) + float(seconds)

    def elapsed(self) -> float:
        """Seconds since the clock started."""
        return time.perf_counter() - self.start


def no_feasible_message(searched: int | None, N: int) -> str:
    """The message of a result without a feasible state: :data:`NO_FEASIBLE_STATE` when the
    search covered all ``N`` states (``searched`` is None or at least ``N``), else
    :data:`NO_FEASIBLE_FOUND` for the ``searched`` states it saw."""
    if searched is None or searched >= N:
        return NO_FEASIBLE_STATE
    text = NO_FEASIBLE_FOUND.format(n=int(searched), N=int(N))
    return text.replace(" 1 sampled states ", " 1 sampled state ") if searched == 1 else text


def to_jsonable(obj: Any, nonfinite: str = "string") -> Any:
    """Plain JSON types; non-finite floats as ``"inf"``/``"-inf"``/``"nan"`` (round trip with
    :func:`_unfloat`) or, with ``nonfinite="null"``, as ``None``."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v, nonfinite) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v, nonfinite) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist(), nonfinite)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        if np.isfinite(f):
            return f
        if nonfinite == "null":
            return None
        return "inf" if f > 0 else ("-inf" if f < 0 else "nan")
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    return obj


def _unfloat(v: Any) -> Any:
    if isinstance(v, str) and v in ("inf", "-inf", "nan"):
        return float(v)
    return v


def _load_float(name: str, v: Any, *, finite_nonnegative: bool = False) -> float:
    """A float field as :func:`to_jsonable` writes it (a number, or ``"inf"``/``"-inf"``/``"nan"``)."""
    v = _unfloat(v)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{name}: expected a number (or 'inf', '-inf', 'nan'), got {v!r}")
    f = float(v)
    if finite_nonnegative and not (math.isfinite(f) and f >= 0):
        raise ValueError(f"{name}: expected a finite number >= 0, got {v!r}")
    return f


def _load_floats(name: str, v: Any) -> tuple[float, ...]:
    if not isinstance(v, list):
        raise ValueError(f"{name}: expected a list of numbers, got {v!r}")
    return tuple(_load_float(f"{name}[{i}]", e) for i, e in enumerate(v))


def _load_int(name: str, v: Any, *, optional: bool = False) -> int | None:
    """A count or index field: an integer >= 0 (``None`` too when ``optional``)."""
    if v is None and optional:
        return None
    if isinstance(v, bool) or not isinstance(v, int):
        raise ValueError(f"{name}: expected an integer >= 0{' or null' if optional else ''}, got {v!r}")
    if v < 0:
        raise ValueError(f"{name}: expected an integer >= 0, got {v}")
    return v


def _load_fields(d: Any, fields: Sequence[dataclasses.Field[Any]]) -> dict[str, Any]:
    """Every field of a :meth:`SearchResult.to_dict` record, type- and range-checked."""
    if not isinstance(d, dict):
        raise ValueError(f"SearchResult: expected a JSON object, got {type(d).__name__}")
    names = {f.name for f in fields}
    unknown = set(d) - names
    if unknown:
        raise ValueError(f"unknown SearchResult fields: {sorted(unknown)}")
    required = [f.name for f in fields
                if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    missing = [n for n in required if n not in d]
    if missing:
        raise ValueError(f"SearchResult: missing required field(s) {missing}")
    kw: dict[str, Any] = {}
    for name, v in d.items():
        if name in ("problem", "method", "objective_name", "message"):
            if not isinstance(v, str):
                raise ValueError(f"{name}: expected a string, got {v!r}")
            kw[name] = v
        elif name == "x":
            kw[name] = _load_floats(name, v)
        elif name == "x_grid":
            kw[name] = None if v is None else _load_floats(name, v)
        elif name == "names":
            if not isinstance(v, list) or not all(isinstance(e, str) for e in v):
                raise ValueError(f"names: expected a list of strings, got {v!r}")
            kw[name] = tuple(v)
        elif name in ("fun", "objective"):
            kw[name] = _load_float(name, v)
        elif name == "fun_grid":
            kw[name] = None if v is None else _load_float(name, v)
        elif name == "wall_time_s":
            kw[name] = _load_float(name, v, finite_nonnegative=True)
        elif name in ("index", "nfev", "oracle_calls", "circuits_run", "shots"):
            kw[name] = _load_int(name, v)
        elif name == "seed":
            kw[name] = _load_int(name, v, optional=True)
        elif name == "success":
            if not isinstance(v, bool):
                raise ValueError(f"success: expected true or false, got {v!r}")
            kw[name] = v
        elif name == "history":
            if not isinstance(v, list) or not all(isinstance(h, dict) for h in v):
                raise ValueError(f"history: expected a list of objects, got {v!r}")
            kw[name] = tuple(v)
        elif name == "info":
            if not isinstance(v, dict):
                raise ValueError(f"info: expected an object, got {v!r}")
            kw[name] = v
        else:  # a field added to SearchResult without a loader here
            raise AssertionError(f"SearchResult field {name!r} has no JSON loader")
    return kw


@dataclass(frozen=True, eq=False)
class SearchResult:
    """The outcome of a search.

    Attributes
    ----------
    problem, method:
        Names of the problem (preset) and of the method (``exhaustive``, ``random``,
        ``hybrid``, ``dp``, ``durr-hoyer``, ``quantum-random``, ``quantum-hybrid``).
    x:
        Values of the free variables at the best state found, in node order: a read-only
        float ``numpy.ndarray``, as ``scipy.optimize.OptimizeResult.x`` (so
        ``problem.cost_values(result.x[None])`` or, for a QUBO read from qiskit-optimization,
        ``qp.objective.evaluate(result.x)`` take it as it is). :attr:`x_named` maps the
        variables' names to the same values.
    index:
        Index of that state in ``space`` (the final stage's space for hybrid methods).
    fun:
        The minimized cost at ``x`` (accurately re-evaluated; ``+inf`` if infeasible).
    objective, objective_name:
        The physical objective (travel time, area, final mass) and its name.
    nfev:
        Every batch cost evaluation the run made: the states a search evaluates, and also the
        N costs that a table oracle, a separable oracle's comparison values or the ideal
        backend tabulates before any circuit runs, dp's table entries, and polish's
        evaluations. ``info["cost_evals"]`` splits it by phase (its values sum to ``nfev``);
        the accurate re-evaluation of the few finalists is ``info["finalists_reevaluated"]``.
    oracle_calls:
        Grover rotations (applications of the threshold oracle); 0 for classical methods.
    circuits_run, shots:
        Quantum circuits executed and shots taken (0 for classical methods).
    seed:
        The integer seed, when one was given.
    wall_time_s:
        Wall time of the whole run, from the call to the answer: tabulation, circuit building
        and transpilation, simulation or search, the finalists' re-evaluation and polish.
        ``info["phases_s"]`` splits it by phase (:class:`RunClock`; the phases sum to at most
        ``wall_time_s``).
    history:
        Method-specific record: stages of a hybrid method, the threshold history of
        Durr-Hoyer, the top-k list of an exhaustive search.
    info:
        Anything else worth keeping (backend, circuit resources, the space size).
    x_grid, fun_grid:
        Set only by ``polish=True`` (:mod:`qtraj.polish`): the grid optimum the local
        polish started from (``x``, ``fun`` and ``objective`` are then the polished,
        off-grid values, and ``index`` is still the grid state's); ``None`` otherwise.
    names:
        The free variables' names, one per entry of ``x`` (the space's; empty when unknown).

    Two results are equal when every field is (``x`` and ``x_grid`` element by element).
    """

    problem: str
    method: str
    x: np.ndarray
    index: int
    fun: float
    objective: float
    objective_name: str
    nfev: int
    oracle_calls: int = 0
    circuits_run: int = 0
    shots: int = 0
    seed: int | None = None
    wall_time_s: float = 0.0
    success: bool = True
    message: str = ""
    history: tuple[dict[str, Any], ...] = field(default_factory=tuple)
    info: dict[str, Any] = field(default_factory=dict)
    x_grid: np.ndarray | None = None
    fun_grid: float | None = None
    names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", _frozen_floats(self.x))
        if self.x_grid is not None:
            object.__setattr__(self, "x_grid", _frozen_floats(self.x_grid))
        object.__setattr__(self, "names", tuple(str(n) for n in self.names))
        if self.names and len(self.names) != self.x.size:
            raise ValueError(f"names: expected {self.x.size} names (one per value of x), got {len(self.names)}")
        if self.fun_grid is not None:
            object.__setattr__(self, "fun_grid", float(self.fun_grid))
        object.__setattr__(self, "index", int(self.index))
        object.__setattr__(self, "history", tuple(self.history))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SearchResult):
            return NotImplemented
        for f in dataclasses.fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if a is None or b is None or not np.array_equal(a, b):
                    return False
            elif not (a is b or a == b):
                return False
        return True

    __hash__ = None  # type: ignore[assignment]  # mutable fields (info, x): unhashable, as before

    # scipy-style conveniences
    @property
    def nit(self) -> int:
        return len(self.history)

    @property
    def x_named(self) -> dict[str, float]:
        """``{name: value}`` for every free variable (``x0, x1, ...`` when the names are unknown)."""
        names = self.names or tuple(f"x{i}" for i in range(self.x.size))
        return {n: float(v) for n, v in zip(names, self.x.tolist(), strict=True)}

    def replace(self, **changes: Any) -> SearchResult:
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        out: dict[str, Any] = to_jsonable(d)
        return out

    def to_json(self, **kwargs: Any) -> str:
        return json.dumps(self.to_dict(), **kwargs)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SearchResult:
        """The result a :meth:`to_dict` record describes; every field's type and range is checked
        (``ValueError`` naming the field: a missing or unknown field, ``nfev: "lots"``, ``shots: -5``)."""
        return cls(**_load_fields(d, dataclasses.fields(cls)))

    @classmethod
    def from_json(cls, s: str | bytes) -> SearchResult:
        """The result a :meth:`to_json` string describes (checked as :meth:`from_dict`)."""
        if not isinstance(s, (str, bytes, bytearray)):
            raise ValueError(f"SearchResult JSON: expected a string, got {type(s).__name__}")
        try:
            d = json.loads(s)
        except json.JSONDecodeError as e:
            raise ValueError(f"SearchResult JSON: not valid JSON ({e})") from None
        return cls.from_dict(d)

    def summary(self) -> str:
        """A readable multi-line summary."""
        lines = [
            f"problem     {self.problem}",
            f"method      {self.method}",
            f"x           ({', '.join(f'{v:.6g}' for v in self.x)})",
            f"{self.objective_name:<11} {self.objective:.12g}",
            f"cost evals  {self.nfev:,}{_breakdown(self.info.get('cost_evals'), '{:,}')}",
        ]
        if self.oracle_calls or self.method in ("durr-hoyer", "quantum-random", "quantum-hybrid"):
            lines.append(f"oracle calls {self.oracle_calls:,}  (circuits {self.circuits_run:,}, shots {self.shots:,})")
        if self.seed is not None:
            lines.append(f"seed        {self.seed}")
        lines.append(f"wall time   {self.wall_time_s:.3f} s{_breakdown(self.info.get('phases_s'), '{:.3f} s')}")
        for k, v in self.info.items():
            if isinstance(v, bool) or isinstance(v, (float, str)):
                lines.append(f"{k:<11} {v}")
            elif isinstance(v, int):  # counts in one notation (a 113-digit N prints as 7.19e+112)
                lines.append(f"{k:<11} {fmt_count(v)}")
        if self.message:
            lines.append(self.message)
        return "\n".join(lines)


def _frozen_floats(values: Any) -> np.ndarray:
    """``values`` as a new read-only 1-d float array."""
    a = np.array(values, dtype=float).reshape(-1)
    a.setflags(write=False)
    return a


def _breakdown(parts: Any, fmt: str) -> str:
    """``" (tabulation 1, search 2)"``: a phase breakdown (``info["cost_evals"]`` or
    ``info["phases_s"]``) beside its total; empty when there is at most one phase."""
    if not isinstance(parts, Mapping) or len(parts) < 2:
        return ""
    return " (" + ", ".join(f"{k} {fmt.format(v)}" for k, v in parts.items()) + ")"


class _Ranked(Protocol):
    """What :func:`from_finalists` needs of a problem (any :class:`~qtraj.problems.Problem`)."""

    name: str
    space: SearchSpace
    objective_name: str

    def accurate_cost(self, values: Any) -> float: ...

    def objective(self, cost: Any) -> Any: ...


def from_finalists(
    problem: _Ranked,
    method: str,
    batch_cost: Any,
    *,
    index: Any = None,
    digits: Any = None,
    finalists: int | None = None,
    nfev: int,
    wall_time_s: float | None = None,
    clock: RunClock | None = None,
    cost_evals: Mapping[str, int] | None = None,
    seed: int | None = None,
    history: Sequence[dict[str, Any]] = (),
    info: dict[str, Any] | None = None,
    message: str = "",
    oracle_calls: int = 0,
    circuits_run: int = 0,
    shots: int = 0,
    searched: int | None = None,
) -> SearchResult:
    """The one way a search turns its candidates into a :class:`SearchResult`.

    Candidates are states of ``problem.space`` given by ``index`` or by ``digits``
    (shape ``(n, D)``), with their batch costs. With ``finalists`` the ``finalists``
    cheapest by batch cost are kept (stable order), else all, in the order given. Each is
    re-evaluated with ``problem.accurate_cost`` (non-finite batch costs stay ``+inf``);
    the best accurate cost wins, ties to the earlier candidate. When more than one
    candidate is ranked, a ``{"stage": "finalists", "top": [...]}`` record (accurate
    order) ends the history.

    No candidate, or none feasible, gives ``success=False``, ``fun = inf`` and the message
    :func:`no_feasible_message` (unless ``message`` is given): ``searched`` is the number of
    the grid's states the search saw (None: all of them, so "no feasible state exists on
    this grid"; fewer than N: "no feasible state found among the n sampled states (of N =
    ...)"). ``x`` and ``index`` are then still a state of the grid: the first candidate (by
    batch cost), or the grid's first state (every digit 0) when there is no candidate.

    The account: with ``clock`` (the :class:`RunClock` the method started when called) the
    re-evaluation is its ``finalists`` phase and ``wall_time_s`` is the clock's elapsed time at
    the end; else ``wall_time_s`` is the search's time and the re-evaluation's is added to it.
    ``info["phases_s"]`` gets the phases (``{"search": wall_time_s, ...}`` without a clock)
    and ``info["cost_evals"]`` the evaluations by phase (``cost_evals``, whose values must
    sum to ``nfev``; default ``{"search": nfev}``).
    """
    if (clock is None) == (wall_time_s is None):
        raise TypeError("from_finalists: give exactly one of wall_time_s= or clock=")
    evals = {"search": int(nfev)} if cost_evals is None else {k: int(v) for k, v in cost_evals.items()}
    if sum(evals.values()) != int(nfev):
        raise ValueError(f"from_finalists: cost_evals {evals} do not sum to nfev = {int(nfev):,}")
    if clock is None:
        clock = RunClock()
        clock.start -= float(wall_time_s or 0.0)
        clock.add("search", float(wall_time_s or 0.0))
    with clock.phase("finalists"):
        res = _rank_finalists(problem, method, batch_cost, index=index, digits=digits, finalists=finalists,
                              nfev=nfev, seed=seed, history=history, info=info, message=message,
                              oracle_calls=oracle_calls, circuits_run=circuits_run, shots=shots, searched=searched)
    res.info["phases_s"] = dict(clock.phases)
    res.info["cost_evals"] = evals
    return res.replace(wall_time_s=max(clock.elapsed(), sum(clock.phases.values())))


def _rank_finalists(problem: _Ranked, method: str, batch_cost: Any, *, index: Any, digits: Any,
                    finalists: int | None, nfev: int, seed: int | None, history: Sequence[dict[str, Any]],
                    info: dict[str, Any] | None, message: str, oracle_calls: int, circuits_run: int, shots: int,
                    searched: int | None) -> SearchResult:
    """:func:`from_finalists` without the account (``wall_time_s`` is set by the caller)."""
    wall_time_s = 0.0
    space = problem.space
    cost = np.atleast_1d(np.asarray(batch_cost, dtype=float))
    if (index is None) == (digits is None):
        raise TypeError("from_finalists: give exactly one of index= or digits=")
    if digits is not None:
        dig = np.asarray(digits, dtype=np.int64).reshape(-1, space.ndim)
        idx = np.array([int(space.index(d)) for d in dig], dtype=object if not space.small else np.int64)
        values = space.values_of_digits(dig) if dig.size else np.empty((0, space.ndim))
    else:
        idx = np.atleast_1d(np.asarray(index))
        values = space.to_values(idx) if idx.size else np.empty((0, space.ndim))
    if idx.shape[0] != cost.shape[0]:
        raise ValueError(f"from_finalists: {idx.shape[0]} candidates but {cost.shape[0]} batch costs")
    order = np.argsort(cost, kind="stable")[:finalists] if finalists is not None else np.arange(cost.size)
    info = dict(info or {})
    info.setdefault("N", space.size)
    hist = tuple(history)
    if order.size == 0:
        first = space.values_of_digits(np.zeros(space.ndim, dtype=np.int64))
        return SearchResult(
            problem=problem.name, method=method, x=first, names=tuple(space.names), index=0, fun=math.inf,
            objective=float(problem.objective(math.inf)), objective_name=problem.objective_name,
            nfev=int(nfev), oracle_calls=oracle_calls, circuits_run=circuits_run, shots=shots, seed=seed,
            wall_time_s=wall_time_s, success=False, message=message or no_feasible_message(searched, space.size),
            history=hist, info=info)
    vals = values[order]
    batch = cost[order]
    accurate = np.array([problem.accurate_cost(v) if np.isfinite(c) else math.inf for v, c in zip(vals, batch, strict=True)])
    rank = np.argsort(accurate, kind="stable")
    best = int(rank[0])
    fun = float(accurate[best])
    if order.size > 1:
        info["finalists_reevaluated"] = int(order.size)
        hist = hist + ({
            "stage": "finalists",
            "top": [{"index": int(idx[order[r]]), "x": vals[r].tolist(), "fun": float(accurate[r]),
                     "batch_fun": float(batch[r])} for r in rank],
        },)
    feasible = bool(np.isfinite(fun))
    return SearchResult(
        problem=problem.name, method=method, x=vals[best], names=tuple(space.names), index=int(idx[order[best]]), fun=fun,
        objective=float(problem.objective(fun)), objective_name=problem.objective_name,
        nfev=int(nfev), oracle_calls=int(oracle_calls), circuits_run=int(circuits_run), shots=int(shots),
        seed=seed, wall_time_s=float(wall_time_s), success=feasible,
        message=message or ("" if feasible else no_feasible_message(searched, space.size)), history=hist, info=info)


def _on_grid(space: SearchSpace, x: Sequence[float] | np.ndarray) -> bool:
    """Whether the values ``x`` are a state of ``space``."""
    try:
        space.digits_of_values(np.asarray(x, dtype=float))
    except ValueError:
        return False
    return True


def combine_stages(first: SearchResult, second: SearchResult, *, problem: str, method: str,
                   seed: int | None, history: Sequence[dict[str, Any]], info: dict[str, Any],
                   coarse_space: SearchSpace | None = None, refined_space: SearchSpace | None = None,
                   wall_time_s: float | None = None, phases_s: Mapping[str, float] | None = None) -> SearchResult:
    """The result of a two-stage search: the better stage's state (the refined one on ties),
    every count summed over both stages.

    ``info['index_space']`` says which grid ``index`` refers to (``"coarse"``: the original
    grid, ``"refined"``: the refined one). With ``coarse_space`` given, ``info['on_original_grid']``
    says whether ``x`` is a state of the original grid (a refined state may coincide with one:
    its index there is ``info['original_index']``); when it is not, the message says that
    ``x`` is a state of the refined grid (the refined grid's spec is the caller's, e.g.
    ``info['refined_grid']``). When neither stage found a feasible state the first stage's
    state is returned (a state of the original grid) and the message is the first stage's
    no-feasible message, followed by "; none on the refined grid around the first stage's state
    (M states) either".

    The account: ``info["cost_evals"]`` and ``info["phases_s"]`` sum the stages' by phase (plus
    ``phases_s``, the driver's own phases, e.g. building the refined grid); ``wall_time_s`` is
    the driver's end-to-end time (default: the sum of the stages' wall times).
    """
    feasible = math.isfinite(first.fun) or math.isfinite(second.fun)
    best = second if feasible and second.fun <= first.fun else first
    extra: dict[str, Any] = {"index_space": "refined" if best is second else "coarse"}
    on_original = True if best is first else (None if coarse_space is None else _on_grid(coarse_space, best.x))
    if on_original is not None:
        extra["on_original_grid"] = on_original
    if best is second and on_original and coarse_space is not None:
        extra["original_index"] = int(coarse_space.index_of_values(np.asarray(best.x, dtype=float)))
    M = int(refined_space.size if refined_space is not None else second.info.get("N", 0))
    if not feasible:
        message = (f"{first.message or NO_FEASIBLE_FOUND.format(n=first.nfev, N=first.info.get('N', 0))}; none on "
                   f"the refined grid around the first stage's state ({M:,} state{'s' if M != 1 else ''}) either")
    elif best is first:
        message = "the refined stage did not improve on the first; index refers to the coarse grid"
    elif on_original is False:
        levels = " x ".join(map(str, refined_space.levels)) if refined_space is not None else "?"
        message = (f"x is a state of the refined grid ({levels} = {M:,} states, inside the original bounds), "
                   "not of the original grid; index refers to the refined grid")
    else:
        message = ""
    phases: dict[str, float] = {}
    evals: dict[str, int] = {}
    for stage in (first, second):
        for k, v in stage.info.get("phases_s", {"search": stage.wall_time_s}).items():
            phases[k] = phases.get(k, 0.0) + float(v)
        for k, n in stage.info.get("cost_evals", {"search": stage.nfev}).items():
            evals[k] = evals.get(k, 0) + int(n)
    for k, v in (phases_s or {}).items():
        phases[k] = phases.get(k, 0.0) + float(v)
    wall = first.wall_time_s + second.wall_time_s + sum((phases_s or {}).values())
    extra.update(phases_s=phases, cost_evals=evals)
    return SearchResult(
        problem=problem, method=method, x=best.x, names=best.names, index=best.index, fun=best.fun, objective=best.objective,
        objective_name=best.objective_name, nfev=first.nfev + second.nfev,
        oracle_calls=first.oracle_calls + second.oracle_calls, circuits_run=first.circuits_run + second.circuits_run,
        shots=first.shots + second.shots, seed=seed, wall_time_s=max(wall, wall_time_s or 0.0),
        success=best.success, message=message, history=tuple(history), info={**info, **extra})

