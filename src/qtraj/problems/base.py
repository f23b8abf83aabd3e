"""The problem interface every search method works against.

A :class:`Problem` couples physics (a functional, boundary conditions, constraints,
and the continuous reference optimum where one is known) with a discretization,
a :class:`~qtraj.space.SearchSpace`. Search methods only ever see

* ``problem.space``: the N states;
* ``problem.cost(index)`` / ``problem.cost_values(values)``: the batch cost, to be
  minimized, ``+inf`` where infeasible;
* ``problem.cost_range(start, stop)``: the cost of consecutive states (the
  exhaustive search's hot path; problems override it with compiled code);
* ``problem.accurate_cost(values)``: a careful re-evaluation of one state, used to
  rank the finalists and to report the result;
* ``problem.objective(cost)``: the physical objective (time, area, final mass);
* ``problem.with_space(space)``: the same physics on another grid (hybrid methods);
* ``problem.separable_terms()``: the cost as a sum of local terms, or ``None``.

**Optional capabilities** are declared, never sniffed: :attr:`Problem.capabilities`
names what a family offers beyond the cost, and generic code (the method table, the
CLI, plotting) uses a capability only through that declaration:

``"separable"``
    :meth:`Problem.separable_terms` returns the cost as local terms (dynamic
    programming, the separable oracle).
``"exact"``
    :meth:`Problem.exact_search` is a problem-specific exact search (method ``exact``).
``"branch-and-bound"``
    :meth:`Problem.branch_and_bound` is a certified branch and bound (method
    ``branch-and-bound``).
``"reference"``
    :meth:`Problem.reference` gives the continuous optimum.
``"figures"``
    :meth:`Problem.plot` saves the family's figures of a state.
``"arithmetic"``
    :meth:`Problem.reversible_cost` builds the circuit that computes the cost from the
    index register in fixed point (:class:`qtraj.reversible.ReversibleCost`): the
    arithmetic oracle, no classical table; :meth:`Problem.arithmetic_model` prices it
    (:class:`qtraj.reversible.model.ArithmeticModel`) where it is too large to build.

:class:`SearchDefaults` holds what a preset records about the paper's own procedure
(Example F's refinement windows, the sample counts): method parameters that default to
it, in one typed place.
"""

from __future__ import annotations

import abc
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..result import SearchResult
from ..space import SearchSpace

if TYPE_CHECKING:
    from ..reversible.model import ArithmeticModel


@dataclass(frozen=True)
class PaperRecord:
    """What the paper reports for a preset, kept beside qtraj's own numbers."""

    example: str
    size: str | int | None = None  # the paper's count of states, as printed
    objective: float | None = None  # the paper's optimum (time, area, mass)
    error_percent: float | None = None
    x: tuple[float, ...] | None = None  # the paper's optimal free-variable values
    rmse: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    notes: str = ""


@dataclass(frozen=True)
class Term:
    """One local term of a separable cost: ``table[d_i]`` or ``table[d_i, d_j]``.

    ``variables`` holds one or two variable positions (``i < j``); ``table`` has shape
    ``(L_i,)`` or ``(L_i, L_j)`` and may contain ``+inf`` (infeasible combinations).
    """

    variables: tuple[int, ...]
    table: np.ndarray

    def __post_init__(self) -> None:
        t = np.asarray(self.table, dtype=float)
        if len(self.variables) not in (1, 2) or t.ndim != len(self.variables):
            raise ValueError("Term: one or two variables, and a table of matching rank")
        t.setflags(write=False)
        object.__setattr__(self, "table", t)
        object.__setattr__(self, "variables", tuple(int(v) for v in self.variables))


#: every capability name a problem may declare
CAPABILITIES = frozenset({"separable", "exact", "branch-and-bound", "reference", "figures", "arithmetic"})


@dataclass(frozen=True)
class SearchDefaults:
    """Defaults of the sampling methods that a preset records (the paper's procedure).

    ``samples``: states drawn by the random and hybrid methods (II, III, V, VI);
    ``radius``, ``step``: the refined grid of the hybrid methods (per variable or one
    number); ``None`` means the generic default.
    """

    samples: int = 5000
    radius: float | tuple[float, ...] | None = None
    step: float | tuple[float, ...] | None = None

    def n_samples(self, n_samples: int | None, N: int) -> int:
        """``n_samples`` when given, else ``min(samples, N)``."""
        return min(int(self.samples), int(N)) if n_samples is None else n_samples


class Problem(abc.ABC):
    """A discretized trajectory / calculus-of-variations problem (cost minimized).

    Subclasses implement :meth:`cost_values` and :meth:`with_space`; everything else has
    a working default. Optional capabilities are declared in :attr:`capabilities`.
    """

    #: the optional capabilities this family implements (see the module docstring)
    capabilities: frozenset[str] = frozenset()

    #: name of the physical objective ("time", "area", "final mass")
    objective_name: str = "cost"
    #: True when the physical objective is maximized (cost = -objective)
    maximize: bool = False
    #: a rough states-per-second figure for exhaustive search, for up-front refusals
    exhaustive_rate: float = 2e6
    #: relative error bound of the batch cost against ``accurate_cost`` for near-optimal
    #: states (0 when the batch cost is exact); exhaustive search checks that its
    #: finalists cover every state within this margin of the best
    batch_rtol: float = 0.0
    #: True when ``cost_range`` already uses all cores (compiled kernels)
    parallel_inside: bool = False
    #: True when :meth:`cost_and_gradient` gives exact derivatives (polish uses them)
    has_gradient: bool = False

    def __init__(self, name: str, space: SearchSpace, paper: PaperRecord | None = None):
        if not isinstance(space, SearchSpace):
            raise TypeError(f"space: expected SearchSpace, got {type(space).__name__}")
        self.name = str(name)
        self.space = space
        self.paper = paper
        #: sampling-method defaults recorded by a preset (the paper's procedure)
        self.search_defaults = SearchDefaults()
        unknown = set(self.capabilities) - CAPABILITIES
        if unknown:
            raise TypeError(f"{type(self).__name__}.capabilities: unknown {sorted(unknown)}; known: {sorted(CAPABILITIES)}")

    def supports(self, capability: str) -> bool:
        """True when this problem declares ``capability`` (see :data:`CAPABILITIES`)."""
        return capability in self.capabilities

    # ---------------------------------------------------------------- the cost
    @abc.abstractmethod
    def cost_values(self, values: np.ndarray) -> np.ndarray:
        """Batch cost of states given by their variable values, shape ``(n, D)`` -> ``(n,)``."""

    def cost(self, index: Any) -> np.ndarray:
        """Batch cost of states given by their indices."""
        idx = np.atleast_1d(np.asarray(index, dtype=object if not self.space.small else None))
        return self.cost_values(self.space.to_values(idx))

    def cost_range(self, start: int, stop: int) -> np.ndarray:
        """Cost of the consecutive states ``start .. stop-1`` (override for speed)."""
        return self.cost_values(self.space.values_of_digits(self.space.digits_range(start, stop)))

    def range_topk(self, start: int, stop: int, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The ``k`` cheapest states among ``start .. stop-1``: ``(indices, costs)``.

        Default: :meth:`cost_range` and a partial sort; compiled problems keep the k best
        inside the kernel and never allocate the ``stop - start`` costs.
        """
        costs = self.cost_range(start, stop)
        k = min(k, costs.size)
        part = np.argpartition(costs, k - 1)[:k] if k < costs.size else np.arange(costs.size)
        return part.astype(np.int64) + start, costs[part]

    def accurate_cost(self, values: Any) -> float:
        """Careful cost of one state (default: the batch cost)."""
        v = np.asarray(values, dtype=float).reshape(1, -1)
        return float(self.cost_values(v)[0])

    def cost_and_gradient(self, values: Any) -> tuple[float, np.ndarray]:
        """One state's smooth cost (the batch cost, or a fixed quadrature of it) and its exact
        gradient, ``(+inf, zeros)`` where infeasible; only where :attr:`has_gradient` is True.
        :func:`qtraj.polish.polish_result` optimizes it, then reports the accurate cost."""
        raise NotImplementedError(f"{self.name}: no exact gradient (has_gradient is False)")

    def objective(self, cost: Any) -> Any:
        """Physical objective from the cost (``-cost`` for maximization problems)."""
        return -np.asarray(cost) if self.maximize else np.asarray(cost)

    def cost_from_objective(self, objective: Any) -> Any:
        return -np.asarray(objective) if self.maximize else np.asarray(objective)

    # ------------------------------------------------------------- structure
    @abc.abstractmethod
    def with_space(self, space: SearchSpace, name: str | None = None) -> Problem:
        """The same physics on another grid of the same variables."""

    def separable_terms(self) -> tuple[float, list[Term]] | None:
        """``(constant, terms)`` with ``cost = constant + sum(terms)``, or None if not separable."""
        return None

    def describe(self, values: Any) -> dict[str, Any]:
        """Problem-specific facts about a state (coefficients, errors against the reference)."""
        return {}

    def report_lines(self, values: Any) -> list[tuple[str, str]]:
        """``(label, text)`` pairs that ``qtraj solve`` prints about a state (default: none)."""
        return []

    def reference(self) -> dict[str, Any]:
        """The continuous optimum where one is known (``{"objective": ..., ...}``; capability ``"reference"``)."""
        return {}

    # ------------------------------------------------- optional capabilities
    def exact_search(self, **options: Any) -> SearchResult:
        """The family's own exact search of the grid (capability ``"exact"``)."""
        raise NotImplementedError(f"{self.name}: no problem-specific exact search (capability 'exact')")

    def branch_and_bound(self, **options: Any) -> SearchResult:
        """A certified branch and bound over the grid (capability ``"branch-and-bound"``)."""
        raise NotImplementedError(f"{self.name}: no branch and bound (capability 'branch-and-bound')")

    def reversible_cost(self, **options: Any) -> Any:
        """The cost as a reversible fixed-point circuit (capability ``"arithmetic"``): a
        :class:`qtraj.reversible.ReversibleCost`. Families without one raise ``ValueError`` saying why."""
        raise ValueError(f"{self.name}: no reversible (arithmetic) cost for {type(self).__name__} (capability 'arithmetic')")

    def arithmetic_model(self) -> ArithmeticModel:
        """The cost model of this problem's reversible oracle (capability ``"arithmetic"``): a
        :class:`qtraj.reversible.model.ArithmeticModel` (Toffolis per call, the fixed-point width).
        Families without one raise ``ValueError`` saying why."""
        raise ValueError(f"{self.name}: no arithmetic cost model for {type(self).__name__} (capability 'arithmetic')")

    def plot(self, values: Any, path: str | os.PathLike[str]) -> list[Path]:
        """Save the family's figures of the state ``values`` as PNG files (capability ``"figures"``)."""
        raise NotImplementedError(f"{self.name}: no figures defined (capability 'figures')")

    def plot_files(self, path: str | os.PathLike[str]) -> list[Path]:
        """Every file :meth:`plot` writes for ``path`` (checked before a search; default: ``path``)."""
        return [Path(path)]

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, N={self.space.size:,})"


@dataclass(frozen=True)
class Preset:
    name: str
    description: str
    build: Callable[..., Problem]
    overrides: tuple[str, ...]
    paper: PaperRecord | None = None
    family: str = "brachistochrone"
    tags: tuple[str, ...] = field(default_factory=tuple)

    def __call__(self, **overrides: Any) -> Problem:
        bad = set(overrides) - set(self.overrides)
        if bad:
            raise ValueError(
                f"{self.name}: unknown override(s) {sorted(bad)}; accepted: {list(self.overrides)}"
            )
        return self.build(**{k: v for k, v in overrides.items() if v is not None})
