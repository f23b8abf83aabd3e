"""Quadratic unconstrained binary optimization: ``f(x) = c + sum_i h_i x_i + sum_{i<j} J_ij x_i x_j``.

Not one of the paper's problems: the common ground with Grover Adaptive Search
(qiskit-optimization's ``GroverOptimizer``) for side-by-side benchmarks, and a plain
separable cost (terms on one or two variables) for the separable oracle.

:meth:`QUBOProblem.from_quadratic_program` reads a qiskit-optimization
``QuadraticProgram`` (the optional extra ``pip install qtraj[optimization]``); for integer
variables and constraints, :class:`qtraj.optimization.DurrHoyerOptimizer` converts and maps
back.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..space import SearchSpace
from .base import Problem, Term


class QUBOProblem(Problem):
    """Minimize (or, with ``maximize=True``, maximize) ``x^T Q x + h.x + c`` over ``x in {0,1}^n``.

    ``Q`` is stored strictly upper triangular; :meth:`from_quadratic_program` reads a
    qiskit-optimization ``QuadraticProgram``.
    """

    capabilities = frozenset({"separable"})
    objective_name = "f"
    exhaustive_rate = 5e6

    def __init__(self, linear: Any, quadratic: Any, constant: float = 0.0, name: str = "qubo", *,
                 maximize: bool = False, names: Sequence[str] | None = None):
        """``f(x) = constant + linear.x + x^T quadratic x``; minimized, or maximized with ``maximize=True``.

        The diagonal of ``quadratic`` is folded into ``linear`` (``x_i^2 = x_i`` for binary
        ``x``) and its lower triangle onto the upper. ``self.h``, ``self.J``, ``self.c``
        hold the coefficients of the *cost* that qtraj minimizes: ``f``'s, or ``-f``'s when
        ``maximize`` (then ``result.objective`` reports ``f`` itself). ``names``: one per
        variable (default ``x0, x1, ...``).
        """
        h = np.asarray(linear, dtype=float).reshape(-1)
        J = np.asarray(quadratic, dtype=float)
        n = h.size
        if J.shape != (n, n):
            raise ValueError(f"quadratic: expected shape ({n}, {n}), got {J.shape}")
        if not (np.all(np.isfinite(h)) and np.all(np.isfinite(J)) and np.isfinite(constant)):
            raise ValueError("linear, quadratic, constant: coefficients must be finite")
        h = h + np.diag(J)  # binary variables: x_i^2 = x_i
        J = np.triu(J, 1) + np.tril(J, -1).T  # fold the lower triangle onto the upper
        if not isinstance(maximize, (bool, np.bool_)):
            raise TypeError(f"maximize: expected True or False, got {maximize!r}")
        self.maximize = bool(maximize)
        sign = -1.0 if self.maximize else 1.0
        self.h = sign * h
        self.J = sign * J
        self.c = sign * float(constant)
        space = SearchSpace([[0.0, 1.0]] * n, names=[f"x{i}" for i in range(n)] if names is None else names)
        super().__init__(name, space)

    @classmethod
    def from_quadratic_program(cls, qp: Any, name: str | None = None) -> QUBOProblem:
        """The QUBO of a qiskit-optimization ``QuadraticProgram`` (binary variables, no constraints).

        Variable names and the objective's sense carry over: a maximization becomes
        ``maximize=True`` (qtraj minimizes ``-f``; ``result.objective`` is the program's own
        objective value, ``qp.objective.evaluate(result.x)``). Integer or continuous variables
        and constraints are refused: convert them first with
        ``qiskit_optimization.converters.QuadraticProgramToQubo``, or solve the program with
        :class:`qtraj.optimization.DurrHoyerOptimizer`, which converts and maps back. Needs the
        optional extra ``pip install qtraj[optimization]``.

        Examples
        --------
        >>> import qtraj
        >>> from qiskit_optimization import QuadraticProgram
        >>> qp = QuadraticProgram("maxcut-ish")
        >>> for v in "abc":
        ...     _ = qp.binary_var(v)
        >>> qp.maximize(linear={"a": 1, "b": 2}, quadratic={("a", "b"): -3, ("b", "c"): 1})
        >>> prob = qtraj.QUBOProblem.from_quadratic_program(qp)
        >>> res = qtraj.solve(prob, "durr-hoyer", backend="ideal", seed=0)
        >>> res.x_named                      # result.x is an ndarray in the program's variable order
        {'a': 0.0, 'b': 1.0, 'c': 1.0}
        >>> res.objective, float(qp.objective.evaluate(res.x))   # the program's own (maximized) objective
        (3.0, 3.0)
        """
        try:
            from qiskit_optimization import QuadraticProgram
            from qiskit_optimization.problems import QuadraticObjective, VarType
        except ImportError:  # pragma: no cover - depends on the environment
            raise ImportError("QUBOProblem.from_quadratic_program needs qiskit-optimization: "
                              "pip install qtraj[optimization]") from None
        if not isinstance(qp, QuadraticProgram):
            raise TypeError(f"qp: expected a qiskit_optimization QuadraticProgram, got {type(qp).__name__}")
        fix = "convert it first with qiskit_optimization.converters.QuadraticProgramToQubo().convert(qp)"
        if qp.get_num_vars() == 0:
            raise ValueError("qp: the program has no variables")
        other = [f"{v.name} ({v.vartype.name.lower()})" for v in qp.variables if v.vartype != VarType.BINARY]
        if other:
            raise ValueError(f"qp: only binary variables can be read as a QUBO, got {', '.join(other)}; {fix}")
        n_cons = qp.get_num_linear_constraints() + qp.get_num_quadratic_constraints()
        if n_cons:
            raise ValueError(f"qp: a QUBO is unconstrained, but the program has {n_cons} constraint(s); {fix}")
        obj = qp.objective
        n = qp.get_num_vars()
        linear = obj.linear.to_array()
        quadratic = obj.quadratic.to_array() if obj.quadratic.coefficients.nnz else np.zeros((n, n))
        return cls(linear, quadratic, float(obj.constant), name=name or qp.name or "qubo",
                   maximize=obj.sense == QuadraticObjective.Sense.MAXIMIZE,
                   names=[v.name for v in qp.variables])

    @classmethod
    def random(cls, n: int, rng: Any = None, low: int = -10, high: int = 10) -> QUBOProblem:
        """Integer coefficients drawn uniformly from ``[low, high]`` (a dense random QUBO)."""
        g = np.random.default_rng(rng)
        return cls(g.integers(low, high + 1, size=n), np.triu(g.integers(low, high + 1, size=(n, n)), 1), 0.0, name=f"qubo-{n}")

    def cost_values(self, values: np.ndarray) -> np.ndarray:
        x = np.asarray(values, dtype=float)
        out: np.ndarray = self.c + x @ self.h + np.einsum("ni,ij,nj->n", x, self.J, x)
        return out

    def with_space(self, space: SearchSpace, name: str | None = None) -> Problem:
        raise ValueError("a QUBO's space is fixed to {0, 1}^n")

    def separable_terms(self) -> tuple[float, list[Term]]:
        n = self.h.size
        terms = [Term((i,), np.array([0.0, self.h[i]])) for i in range(n)]
        for i in range(n):
            for j in range(i + 1, n):
                if self.J[i, j] != 0:
                    terms.append(Term((i, j), np.array([[0.0, 0.0], [0.0, self.J[i, j]]])))
        return self.c, terms
