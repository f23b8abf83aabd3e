"""Bring your own problem: a :class:`~qtraj.problems.base.Problem` from a Python cost and a grid.

:class:`GridProblem` turns any cost function of the free variables into a qtraj problem.
After that every search method (``qtraj.solve``: exhaustive, random, hybrid, dp when the
cost is separable, durr-hoyer, quantum-random, quantum-hybrid), the threshold oracles
(``qtraj.quantum.problem_cost``), the OpenQASM export (``qtraj.export``) and the figures
(``problem.plot``) work on it.

A minimum-time crossing of a river with a current (Zermelo's navigation problem), the
boat's downstream position ``y_k`` at ``D`` interior nodes ``x_k`` being the free
variables, and the time a sum of per-segment times::

    import numpy as np
    import qtraj
    from qtraj.problems.custom import GridProblem, tabulate_term
    from qtraj.space import SearchSpace

    W, V, U = 1.0, 1.0, 0.6                        # river width, boat speed, peak current
    D = 3
    xs = np.linspace(0.0, W, D + 2)                # nodes; y_0 = 0 and y_{D+1} = 0 are fixed

    def segment_time(xa, ya, xb, yb):              # broadcasts over arrays
        dx, dy = xb - xa, yb - ya
        L = np.hypot(dx, dy)
        xm = 0.5 * (xa + xb)
        u = 4 * U * xm * (W - xm) / W**2           # the current, taken at mid-segment
        ground = u * dy / L + np.sqrt(V**2 - (u * dx / L) ** 2)    # speed along the segment
        return L / ground                          # V > U: every heading is feasible

    def crossing_time(y):                          # one state: D values -> a time
        ys = np.concatenate([[0.0], y, [0.0]])
        return float(np.sum(segment_time(xs[:-1], ys[:-1], xs[1:], ys[1:])))

    def terms(space):                              # the same time, segment by segment
        first = tabulate_term(space, (0,), lambda y: segment_time(xs[0], 0.0, xs[1], y))
        last = tabulate_term(space, (D - 1,), lambda y: segment_time(xs[D], y, xs[D + 1], 0.0))
        middle = [tabulate_term(space, (k, k + 1),
                                lambda a, b, k=k: segment_time(xs[k + 1], a, xs[k + 2], b))
                  for k in range(D - 1)]
        return 0.0, [first, *middle, last]

    space = SearchSpace.uniform([-0.5] * D, [0.1] * D, 7, names=["y1", "y2", "y3"])
    boat = GridProblem(crossing_time, space, name="zermelo", separable=terms,
                       objective_name="time",
                       path=lambda y: (xs, np.concatenate([[0.0], y, [0.0]])))
    best = qtraj.solve(boat, "exhaustive")
    assert abs(qtraj.solve(boat, "dp").fun - best.fun) < 1e-12
    found = qtraj.solve(boat, "durr-hoyer", backend="ideal", rng=1)
    boat.plot(best.x, "zermelo.png")

The separable terms are checked against ``cost`` on a sample of states when the problem
is built (they must agree to ``1e-9`` relative), so the separable oracle and dynamic
programming search the same cost as the table oracle and exhaustive search.
``examples/04_bring_your_own_problem.ipynb`` works this example through.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._validation import ArgumentTypeError, check_float
from ..space import SearchSpace
from .base import Problem, Term

__all__ = ["GridProblem", "tabulate_term", "CostFunction", "SeparableFunction", "PathFunction"]

#: ``cost(values)``: one state's values (1-D, length D) -> a float; vectorized: ``(n, D) -> (n,)``
CostFunction = Callable[[np.ndarray], Any]
#: ``separable(space) -> (constant, terms)``: the cost as local terms on ``space``'s grid
SeparableFunction = Callable[[SearchSpace], tuple[float, Sequence[Term]]]
#: ``path(values) -> (xs, ys)``: the trajectory a state stands for, for :meth:`GridProblem.plot`
PathFunction = Callable[[np.ndarray], tuple[Any, Any]]

#: relative tolerance of the separable-terms consistency check
SEPARABLE_RTOL = 1e-9
#: states the consistency check (and the construction-time probe) evaluates
PROBE_STATES = 32


def _check_callable(name: str, value: Any, *, optional: bool = False) -> Any:
    if value is None and optional:
        return None
    if not callable(value):
        what = "a callable or None" if optional else "a callable"
        raise ArgumentTypeError(f"{name}: expected {what}, got {type(value).__name__}")
    return value


def _check_bool(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ArgumentTypeError(f"{name}: expected True or False, got {value!r}")
    return bool(value)


def _check_str(name: str, value: Any) -> str:
    if not isinstance(value, str):
        raise ArgumentTypeError(f"{name}: expected a string, got {type(value).__name__}")
    if not value:
        raise ValueError(f"{name}: must not be empty")
    return value


def tabulate_term(space: SearchSpace, variables: Sequence[int], func: Callable[..., Any]) -> Term:
    """A :class:`~qtraj.problems.base.Term` whose table is ``func`` on the grid of ``variables``.

    ``func`` receives one array per variable, broadcast against each other (shape
    ``(L_i,)`` for one variable; ``(L_i, 1)`` and ``(1, L_j)`` for two), and returns
    the term's values there (``+inf`` where infeasible); numpy expressions broadcast by
    themselves. ``variables``: one position, or two with ``i < j``.
    """
    if not isinstance(space, SearchSpace):
        raise ArgumentTypeError(f"space: expected SearchSpace, got {type(space).__name__}")
    _check_callable("func", func)
    if isinstance(variables, (numbers.Integral, str, bytes)) or not isinstance(variables, (Sequence, np.ndarray)):
        raise ArgumentTypeError(f"variables: expected a tuple of one or two variable positions, got {variables!r}")
    var = tuple(int(v) for v in variables)
    if len(var) not in (1, 2):
        raise ValueError(f"variables: expected one or two variable positions, got {len(var)}")
    if any(not 0 <= v < space.ndim for v in var):
        raise ValueError(f"variables: positions must lie in [0, {space.ndim}), got {var}")
    if len(var) == 2 and not var[0] < var[1]:
        raise ValueError(f"variables: a pair must be ordered i < j, got {var}")
    if len(var) == 1:
        args = [space.values[var[0]]]
    else:
        args = [space.values[var[0]][:, None], space.values[var[1]][None, :]]
    shape = tuple(space.levels[v] for v in var)
    table = np.broadcast_to(np.asarray(func(*args), dtype=float), shape)
    return Term(var, np.array(table))


class GridProblem(Problem):
    """A problem defined by a Python cost function on a grid (a :class:`~qtraj.space.SearchSpace`).

    Parameters
    ----------
    cost:
        The function of the free variables. ``cost(values)`` receives one state's values
        (a read-only 1-D array of length ``D``, in the order of ``space.names``) and
        returns a float, ``+inf`` for an infeasible state; with ``vectorized=True`` it
        receives an ``(n, D)`` array and returns ``n`` floats. NaN is an error (mark
        infeasible states with ``+inf``). With ``maximize=True`` it returns the objective
        to *maximize* and ``-inf`` marks an infeasible state.
    space:
        The grid: ``SearchSpace(values_per_variable, names)`` or ``SearchSpace.uniform``.
    name:
        The problem's name (results and exported files carry it).
    vectorized:
        Whether ``cost`` takes a batch of states. A plain ``cost`` is called once per state
        from a single thread; a vectorized one may be called concurrently on disjoint
        batches by exhaustive search.
    separable:
        Optional ``separable(space) -> (constant, terms)``: the same function written as
        ``constant + sum(terms)``, each term a :class:`~qtraj.problems.base.Term` on one
        variable or on two (``(i, j)`` with ``i < j``), tabulated on ``space``'s grid
        (:func:`tabulate_term` builds them from functions). It is called again for each new
        grid (:meth:`with_space`). Enables dynamic programming (method ``dp``, which needs
        chain terms ``(k, k + 1)``) and the separable oracle. Checked against ``cost`` on a
        sample of states: a mismatch beyond ``1e-9`` relative raises ``ValueError``.
    accurate_cost:
        Optional ``accurate_cost(values) -> float`` for one state (same sign convention as
        ``cost``): a careful re-evaluation the searches use to rank their finalists and to
        report the result, when ``cost`` is a fast approximation of it.
    batch_rtol:
        Relative error bound of ``cost`` against ``accurate_cost`` near the optimum (0 when
        ``cost`` is exact); exhaustive search re-evaluates every state within it.
    objective_name:
        What the objective is called in reports (``"time"``, ``"fuel"``, ``"area"``).
    maximize:
        True when ``cost`` is an objective to maximize; qtraj minimizes its negation and
        reports ``result.objective`` as the function's own value.
    reference:
        Optional facts about the continuous optimum, e.g. ``{"objective": 1.234}``;
        :meth:`describe` and :meth:`report_lines` compare a state with its ``"objective"``.
    path:
        Optional ``path(values) -> (xs, ys)``, the curve a state stands for;
        :meth:`plot` draws it.
    decorate:
        Optional ``decorate(ax)``, called on the matplotlib axes after the path is drawn
        (obstacles, banks, the continuous optimum, axis labels).

    Capabilities are declared from what is given: ``"separable"`` with ``separable``,
    ``"reference"`` with ``reference``, ``"figures"`` with ``path``.

    Example
    -------
    A minimum-fuel hop over a wall: the heights of a path at three interior nodes, fuel ~
    path length, and a wall at ``x = 0.5`` for ``|y| < 0.3`` (the path crosses ``x = 0.5`` at
    the second node, so a state is infeasible when that node is inside the wall)::

        import numpy as np
        import qtraj
        from qtraj.problems.custom import GridProblem
        from qtraj.space import SearchSpace

        xs = np.linspace(0.0, 1.0, 5)

        def fuel(h):                                   # h: heights at xs[1:4]
            ys = np.concatenate([[0.0], h, [0.0]])
            if abs(h[1]) < 0.3:                        # through the wall
                return np.inf
            return float(np.sum(np.hypot(np.diff(xs), np.diff(ys))))

        space = SearchSpace.uniform([-0.6] * 3, [0.6] * 3, 13, names=["h1", "h2", "h3"])
        hop = GridProblem(fuel, space, name="hop", objective_name="fuel",
                          path=lambda h: (xs, np.concatenate([[0.0], h, [0.0]])))
        res = qtraj.solve(hop, "exhaustive")           # also "hybrid", "durr-hoyer", ...
        print(res.objective, res.x)
        hop.plot(res.x, "hop.png")
    """

    exhaustive_rate = 2e5  # a Python callback per state; vectorized costs set 5e6

    def __init__(
        self,
        cost: CostFunction,
        space: SearchSpace,
        *,
        name: str = "custom",
        vectorized: bool = False,
        separable: SeparableFunction | None = None,
        accurate_cost: Callable[[np.ndarray], Any] | None = None,
        batch_rtol: float = 0.0,
        objective_name: str = "cost",
        maximize: bool = False,
        reference: Mapping[str, Any] | None = None,
        path: PathFunction | None = None,
        decorate: Callable[[Any], Any] | None = None,
    ) -> None:
        self._fn = _check_callable("cost", cost)
        if not isinstance(space, SearchSpace):
            raise ArgumentTypeError(f"space: expected SearchSpace, got {type(space).__name__}")
        name = _check_str("name", name)
        self.vectorized = _check_bool("vectorized", vectorized)
        self._separable = _check_callable("separable", separable, optional=True)
        self._accurate = _check_callable("accurate_cost", accurate_cost, optional=True)
        self.batch_rtol = check_float("batch_rtol", batch_rtol, minimum=0.0)
        self.objective_name = _check_str("objective_name", objective_name)
        self.maximize = _check_bool("maximize", maximize)
        if reference is not None and not isinstance(reference, Mapping):
            raise ArgumentTypeError(f"reference: expected a dict or None, got {type(reference).__name__}")
        self._reference = None if reference is None else dict(reference)
        if self._reference is not None and "objective" in self._reference:
            self._reference["objective"] = check_float("reference['objective']", self._reference["objective"])
        self._path = _check_callable("path", path, optional=True)
        self._decorate = _check_callable("decorate", decorate, optional=True)
        if self._decorate is not None and self._path is None:
            raise ValueError("decorate: draws on the path's figure, so it needs path= as well")
        caps = set()
        if self._separable is not None:
            caps.add("separable")
        if self._reference is not None:
            caps.add("reference")
        if self._path is not None:
            caps.add("figures")
        self.capabilities = frozenset(caps)
        self.parallel_inside = not self.vectorized  # a Python callback gains nothing from threads
        self.exhaustive_rate = 5e6 if self.vectorized else 2e5
        super().__init__(name, space)
        self._sign = -1.0 if self.maximize else 1.0
        self._terms: tuple[float, list[Term]] | None = None
        probe = self._probe_states()
        costs = self.cost_values(probe)  # validates what cost returns, with precise messages
        if self._separable is not None:
            self._terms = self._build_terms()
            self._check_terms(probe, costs)

    # ------------------------------------------------------------- the cost
    def _probe_states(self) -> np.ndarray:
        """The states checked at construction: the first, the last and a seeded sample."""
        N = self.space.size
        if N <= PROBE_STATES:
            idx = np.arange(N, dtype=np.int64)
        else:
            rest = self.space.sample(PROBE_STATES - 2, np.random.default_rng(0))
            idx = np.concatenate([np.array([0, N - 1], dtype=rest.dtype), rest])
        return self.space.to_values(idx)

    def _scalar(self, r: Any, row: np.ndarray) -> float:
        if isinstance(r, (float, int)) and not isinstance(r, bool):
            return float(r)
        a = np.asarray(r)
        if a.ndim != 0:
            raise ArgumentTypeError(
                f"cost: expected a number for one state, got an array of shape {a.shape} at {row.tolist()}; "
                "pass vectorized=True if cost takes an (n, D) batch")
        if a.dtype.kind not in "fiu":
            raise ArgumentTypeError(f"cost: expected a real number, got {type(r).__name__} at {row.tolist()}")
        return float(a)

    def _evaluate(self, fn: Callable[[np.ndarray], Any], values: np.ndarray) -> np.ndarray:
        v = np.array(values, dtype=float)
        if v.ndim != 2 or v.shape[1] != self.space.ndim:
            raise ValueError(f"values: expected shape (n, {self.space.ndim}), got {v.shape}")
        v.setflags(write=False)
        if self.vectorized:
            a = np.asarray(fn(v))
            if a.dtype.kind not in "fiu":
                raise ArgumentTypeError(f"cost: expected real numbers, got dtype {a.dtype}")
            if a.shape != (v.shape[0],):
                raise ValueError(
                    f"cost: with vectorized=True it must return one value per row, shape ({v.shape[0]},) "
                    f"for a batch of shape {v.shape}; got shape {a.shape}")
            out = a.astype(float)
        else:
            out = np.fromiter((self._scalar(fn(row), row) for row in v), dtype=float, count=v.shape[0])
        bad = np.isnan(out) | (out == (math.inf if self.maximize else -math.inf))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            what = "NaN" if np.isnan(out[i]) else ("+inf" if self.maximize else "-inf")
            mark = "-inf" if self.maximize else "+inf"
            raise ValueError(f"cost: returned {what} at {v[i].tolist()}; mark an infeasible state with {mark}")
        return np.asarray(self._sign * out)

    def cost_values(self, values: np.ndarray) -> np.ndarray:
        """Cost of states given by their values ``(n, D)`` (minimized; ``+inf`` infeasible)."""
        return self._evaluate(self._fn, values)

    def accurate_cost(self, values: Any) -> float:
        """``accurate_cost`` of one state when given, else the batch cost."""
        v = np.asarray(values, dtype=float).reshape(1, -1)
        if self._accurate is None:
            return float(self.cost_values(v)[0])
        fn = self._accurate
        r = self._scalar(fn(np.array(v[0])), v[0])
        if math.isnan(r) or r == (math.inf if self.maximize else -math.inf):
            mark = "-inf" if self.maximize else "+inf"
            raise ValueError(f"accurate_cost: returned {r} at {v[0].tolist()}; mark an infeasible state with {mark}")
        return self._sign * r

    # ------------------------------------------------------------ structure
    def with_space(self, space: SearchSpace, name: str | None = None) -> GridProblem:
        """The same functions on another grid of the same variables (hybrid methods refine grids)."""
        if not isinstance(space, SearchSpace):
            raise ArgumentTypeError(f"space: expected SearchSpace, got {type(space).__name__}")
        if space.ndim != self.space.ndim:
            raise ValueError(f"space: expected {self.space.ndim} variables, got {space.ndim}")
        return GridProblem(
            self._fn, space, name=self.name if name is None else name, vectorized=self.vectorized,
            separable=self._separable, accurate_cost=self._accurate, batch_rtol=self.batch_rtol,
            objective_name=self.objective_name, maximize=self.maximize, reference=self._reference,
            path=self._path, decorate=self._decorate)

    def _build_terms(self) -> tuple[float, list[Term]]:
        fn = self._separable
        assert fn is not None
        got = fn(self.space)
        if not isinstance(got, tuple) or len(got) != 2:
            raise ArgumentTypeError(f"separable: expected it to return (constant, terms), got {type(got).__name__}")
        constant, raw = got
        if isinstance(constant, bool) or not isinstance(constant, numbers.Real):
            raise ArgumentTypeError(f"separable: the constant must be a number, got {constant!r}")
        if not math.isfinite(float(constant)):
            raise ValueError(f"separable: the constant must be finite, got {constant!r}")
        if isinstance(raw, (str, bytes)) or not isinstance(raw, (Sequence, np.ndarray)):
            raise ArgumentTypeError(f"separable: the terms must be a list of Term, got {type(raw).__name__}")
        D, levels = self.space.ndim, self.space.levels
        worst = math.inf if self.maximize else -math.inf
        terms = []
        for n, t in enumerate(raw):
            if not isinstance(t, Term):
                raise ArgumentTypeError(f"separable: terms[{n}] is a {type(t).__name__}, expected a Term")
            var = t.variables
            if any(not 0 <= v < D for v in var):
                raise ValueError(f"separable: terms[{n}] is on variables {var}, outside 0..{D - 1}")
            if len(var) == 2 and not var[0] < var[1]:
                raise ValueError(f"separable: terms[{n}] is on variables {var}; a pair must be ordered i < j")
            shape = tuple(levels[v] for v in var)
            if t.table.shape != shape:
                raise ValueError(f"separable: terms[{n}] on variables {var} has a table of shape "
                                 f"{t.table.shape}; this grid needs {shape}")
            if np.isnan(t.table).any() or (t.table == worst).any():
                wrong, mark = ("+inf", "-inf") if self.maximize else ("-inf", "+inf")
                raise ValueError(f"separable: terms[{n}] on variables {var} has NaN or {wrong} entries; "
                                 f"mark infeasible entries with {mark}")
            terms.append(Term(var, self._sign * t.table))
        return self._sign * float(constant), terms

    def _terms_cost(self, values: np.ndarray) -> np.ndarray:
        assert self._terms is not None
        const, terms = self._terms
        d = self.space.digits_of_values(values)
        out = np.full(d.shape[0], const)
        for t in terms:
            out = out + t.table[tuple(d[:, v] for v in t.variables)]
        return out

    def _check_terms(self, values: np.ndarray, costs: np.ndarray) -> None:
        """The separable terms must reproduce ``cost`` (to 1e-9 relative) on the probe states."""
        sep = self._terms_cost(values)
        same_inf = np.isinf(sep) == np.isinf(costs)
        fin = np.isfinite(sep) & np.isfinite(costs)
        close = np.ones_like(same_inf)
        close[fin] = np.abs(sep[fin] - costs[fin]) <= SEPARABLE_RTOL * np.maximum(
            np.maximum(np.abs(sep[fin]), np.abs(costs[fin])), 1e-300)
        ok = same_inf & close
        if not ok.all():
            i = int(np.flatnonzero(~ok)[0])
            raise ValueError(
                f"separable: the terms do not reproduce cost at {values[i].tolist()}: "
                f"constant + sum(terms) = {self._sign * sep[i]!r}, cost = {self._sign * costs[i]!r} "
                f"({int((~ok).sum())} of {ok.size} sampled states differ beyond {SEPARABLE_RTOL:g} relative)")

    def separable_terms(self) -> tuple[float, list[Term]] | None:
        """``(constant, terms)`` of the cost (minimized: negated when ``maximize``), or None."""
        if self._terms is None:
            return None
        const, terms = self._terms
        return const, list(terms)

    # --------------------------------------------------------------- reports
    def reference(self) -> dict[str, Any]:
        """The ``reference`` given at construction (empty when none)."""
        return {} if self._reference is None else dict(self._reference)

    def _state(self, values: Any) -> np.ndarray:
        v = np.asarray(getattr(values, "x", values), dtype=float).reshape(-1)
        if v.size != self.space.ndim:
            raise ValueError(f"values: expected {self.space.ndim} values, got {v.size}")
        return v

    def describe(self, values: Any) -> dict[str, Any]:
        """The state's objective and, with a reference objective, its error against it."""
        v = self._state(values)
        obj = float(self.objective(self.accurate_cost(v)))
        out: dict[str, Any] = {self.objective_name: obj, "feasible": bool(math.isfinite(obj))}
        ref = (self._reference or {}).get("objective")
        if ref is not None and math.isfinite(obj):
            out["reference_" + self.objective_name] = ref
            out["error_percent"] = 100.0 * (obj - ref) / abs(ref) if ref != 0 else math.nan
        return out

    def report_lines(self, values: Any) -> list[tuple[str, str]]:
        d = self.describe(values)
        if "error_percent" not in d:
            return []
        ref = d["reference_" + self.objective_name]
        return [("reference", f"{self.objective_name} {ref:.10g} (continuous optimum); "
                              f"this state {d['error_percent']:+.4g} %")]

    def plot(self, values: Any, path: str | os.PathLike[str]) -> list[Path]:
        """Draw ``path(values)`` and save it as PNG (``path``: a file, or a folder for ``<name>.png``)."""
        if self._path is None:
            raise NotImplementedError(f"{self.name}: no figures defined (give GridProblem(..., path=...))")
        from matplotlib.figure import Figure

        from ._figures import canvas, save_figure

        v = self._state(values)
        xs, ys = self._path(v)
        fig = Figure(figsize=(6.4, 4.0))
        canvas(fig)
        ax = fig.add_subplot(111)
        obj = float(self.objective(self.accurate_cost(v)))
        ax.plot(np.asarray(xs, dtype=float), np.asarray(ys, dtype=float), "o-", ms=4,
                label=f"{self.name}: {self.objective_name} = {obj:.6g}")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        if self._decorate is not None:
            self._decorate(ax)
        ax.legend()
        p = Path(path)
        if str(path).endswith(os.sep) or p.is_dir():
            p = p / ("".join(c if c.isalnum() or c in "-_" else "_" for c in self.name) + ".png")
        return [save_figure(fig, p)]
