"""qtraj: global trajectory optimization by discrete search, classical and quantum.

The public API (everything re-exported here)::

    import qtraj
    prob = qtraj.get_problem("paper-A")        # a preset of the paper
    res = qtraj.solve(prob, "exhaustive")      # Method I
    print(res.objective, res.x)

See the README for the full tour.
"""

from . import circuits
from .circuits import (
    diffusion,
    grover_iterate,
    problem_cost,
    resources,
    search_circuit,
    state_preparation,
    threshold_oracle,
)
from .classical import ExhaustiveTooLarge, dynamic_programming, exhaustive, hybrid, random_search
from .durr_hoyer import (
    dh_budget,
    dh_statistics,
    durr_hoyer,
    quantum_hybrid,
    quantum_random,
    rank_model_statistics,
)
from .problems import (
    PRESETS,
    Brachistochrone,
    Cycloid,
    PaperRecord,
    PiecewiseLinearBrachistochrone,
    PolynomialBrachistochrone,
    Problem,
    Term,
    coefficient_family,
    get_problem,
    lagrange_family,
    list_presets,
)
from .results import SearchResult
from .solve import METHODS, solve
from .space import SearchSpace

__version__ = "0.1.0"

__all__ = [
    "SearchSpace", "SearchResult", "Problem", "Term", "PaperRecord",
    "Brachistochrone", "Cycloid", "PolynomialBrachistochrone", "PiecewiseLinearBrachistochrone",
    "lagrange_family", "coefficient_family", "get_problem", "list_presets", "PRESETS",
    "exhaustive", "random_search", "hybrid", "dynamic_programming", "ExhaustiveTooLarge",
    "solve", "METHODS", "__version__", "circuits", "state_preparation", "threshold_oracle",
    "diffusion", "grover_iterate", "search_circuit", "resources", "problem_cost",
    "durr_hoyer", "quantum_random", "quantum_hybrid", "dh_statistics", "rank_model_statistics", "dh_budget",
]
