"""Quadratic unconstrained binary optimization: ``f(x) = c + sum_i h_i x_i + sum_{i<j} J_ij x_i x_j``.

Not one of the paper's problems: the common ground with Grover Adaptive Search
(qiskit-optimization's ``GroverOptimizer``) for side-by-side benchmarks, and a plain
separable cost (terms on one or two variables) for the separable oracle.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..space import SearchSpace
from .base import Problem, Term


class QUBOProblem(Problem):
    """Minimize ``x^T Q x + h.x + c`` over ``x in {0,1}^n`` (``Q`` strictly upper triangular)."""

    objective_name = "f"
    exhaustive_rate = 5e6

    def __init__(self, linear: Any, quadratic: Any, constant: float = 0.0, name: str = "qubo"):
        h = np.asarray(linear, dtype=float).reshape(-1)
        J = np.asarray(quadratic, dtype=float)
        n = h.size
        if J.shape != (n, n):
            raise ValueError(f"quadratic: expected shape ({n}, {n}), got {J.shape}")
        J = np.triu(J, 1) + np.tril(J, -1).T  # fold the lower triangle onto the upper
        self.h = h
        self.J = J
        self.c = float(constant)
        space = SearchSpace([[0.0, 1.0]] * n, names=[f"x{i}" for i in range(n)])
        super().__init__(name, space)

    @classmethod
    def random(cls, n: int, rng: Any = None, low: int = -10, high: int = 10) -> QUBOProblem:
        """Integer coefficients drawn uniformly from ``[low, high]`` (a dense random QUBO)."""
        g = np.random.default_rng(rng)
        return cls(g.integers(low, high + 1, size=n), np.triu(g.integers(low, high + 1, size=(n, n)), 1), 0.0, name=f"qubo-{n}")

    def cost_values(self, values: np.ndarray) -> np.ndarray:
        x = np.asarray(values, dtype=float)
        return self.c + x @ self.h + np.einsum("ni,ij,nj->n", x, self.J, x)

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
