"""qtraj: global trajectory optimization by discrete search, classical and quantum.

The public API (everything re-exported here)::

    import qtraj
    prob = qtraj.get_problem("paper-A")        # a preset of the paper
    res = qtraj.solve(prob, "exhaustive")      # Method I
    print(res.objective, res.x)

Subpackages, in the order data flows: :mod:`qtraj.space` (the N states) ->
:mod:`qtraj.problems` (families, presets, bring your own) -> :mod:`qtraj.classical` |
:mod:`qtraj.quantum` (circuits, samplers, Dürr–Høyer) -> :mod:`qtraj.estimation` (what a quantum
search costs, beside the classical one) -> :mod:`qtraj.result` ->
:mod:`qtraj.methods` (the method table, ``solve``) -> :mod:`qtraj.plotting`,
:mod:`qtraj.reproduce`, :mod:`qtraj.cli`. No function shadows a submodule.
:mod:`qtraj.optimization` (the extra ``optimization``: ``DurrHoyerOptimizer``, a drop-in for
qiskit-optimization's ``GroverOptimizer``) is imported only when asked for.
"""

from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as _version
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the names below load lazily (PEP 562): ``import qtraj`` itself is instant
    from .classical import (
        ExhaustiveTooLarge,
        dynamic_programming,
        exhaustive,
        hybrid,
        random_search,
    )
    from .estimation import estimate_resources
    from .methods import METHODS, Method, Option, solve
    from .plotting import plot_result
    from .problems import (
        CAPABILITIES,
        PRESETS,
        Brachistochrone,
        Cycloid,
        GridProblem,
        Isoperimetric,
        IsoperimetricLagrange,
        MoonLanding,
        MoonPhysics,
        PaperRecord,
        PiecewiseLinearBrachistochrone,
        PolynomialBrachistochrone,
        Preset,
        Problem,
        QUBOProblem,
        SearchDefaults,
        Semicircle,
        Term,
        coefficient_family,
        get_problem,
        lagrange_family,
        list_presets,
        tabulate_term,
    )
    from .quantum import (
        DEFAULT_LAMBDA,
        DEFAULT_MAX_VALUE_BITS,
        AerBackend,
        DHRun,
        DHStatistics,
        DiffusionGate,
        FaultTolerantModel,
        GroverIterateGate,
        IdealBackend,
        QuantizedCost,
        RankBackend,
        ThresholdOracleGate,
        amplification_problem,
        decode_counts,
        dh_budget,
        dh_statistics,
        diffusion,
        durr_hoyer,
        export,
        grover_iterate,
        grover_iterations,
        marking_cost,
        marking_oracle,
        problem_cost,
        quantum_hybrid,
        quantum_random,
        rank_model_statistics,
        resources,
        search_circuit,
        state_preparation,
        threshold_oracle,
    )
    from .result import SearchResult
    from .space import SearchSpace

#: the public submodules, importable as attributes of the package
_SUBMODULES = frozenset({"space", "result", "problems", "classical", "quantum", "estimation", "methods", "polish",
                         "plotting", "reproduce", "cli", "optimization"})

#: public name -> the submodule that defines it (imported on first use)
_LAZY: dict[str, str] = {
    **dict.fromkeys(['ExhaustiveTooLarge', 'dynamic_programming', 'exhaustive', 'hybrid', 'random_search'], "classical"),
    **dict.fromkeys(['METHODS', 'Method', 'Option', 'solve'], "methods"),
    **dict.fromkeys(['CAPABILITIES', 'PRESETS', 'Brachistochrone', 'Cycloid', 'GridProblem', 'Isoperimetric', 'IsoperimetricLagrange', 'MoonLanding', 'MoonPhysics', 'PaperRecord', 'PiecewiseLinearBrachistochrone', 'PolynomialBrachistochrone', 'Preset', 'Problem', 'QUBOProblem', 'SearchDefaults', 'Semicircle', 'Term', 'coefficient_family', 'get_problem', 'lagrange_family', 'list_presets', 'tabulate_term'], "problems"),
    **dict.fromkeys(['DEFAULT_LAMBDA', 'DEFAULT_MAX_VALUE_BITS', 'AerBackend', 'DHRun', 'DHStatistics', 'DiffusionGate', 'FaultTolerantModel', 'GroverIterateGate', 'IdealBackend', 'QuantizedCost', 'RankBackend', 'ThresholdOracleGate', 'amplification_problem', 'decode_counts', 'dh_budget', 'dh_statistics', 'diffusion', 'durr_hoyer', 'export', 'grover_iterate', 'grover_iterations', 'marking_cost', 'marking_oracle', 'problem_cost', 'quantum_hybrid', 'quantum_random', 'rank_model_statistics', 'resources', 'search_circuit', 'state_preparation', 'threshold_oracle'], "quantum"),
    **dict.fromkeys(['estimate_resources'], "estimation"),
    **dict.fromkeys(['plot_result'], "plotting"),
    **dict.fromkeys(['SearchResult'], "result"),
    **dict.fromkeys(['SearchSpace'], "space"),
}


def __getattr__(name: str) -> Any:
    """Import a public name's submodule on first use (``qtraj.solve``, ``qtraj.get_problem``, ...)."""
    from importlib import import_module

    if name in _SUBMODULES:  # ``import qtraj; qtraj.quantum.samplers``, as with an eager package
        return import_module(f"qtraj.{name}")
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'qtraj' has no attribute {name!r}")
    value = getattr(import_module(f"qtraj.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


try:
    __version__ = _version("qtraj")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without installing
    __version__ = "0+unknown"

__all__ = [
    # the states and the result
    "SearchSpace", "SearchResult",
    # problems
    "Problem", "SearchDefaults", "CAPABILITIES", "Term", "PaperRecord", "Preset", "PRESETS", "get_problem",
    "list_presets", "Brachistochrone", "Cycloid", "PolynomialBrachistochrone", "PiecewiseLinearBrachistochrone",
    "lagrange_family", "coefficient_family", "Isoperimetric", "IsoperimetricLagrange", "Semicircle",
    "MoonLanding", "MoonPhysics", "QUBOProblem", "GridProblem", "tabulate_term",
    # methods
    "solve", "METHODS", "Method", "Option", "exhaustive", "random_search", "hybrid", "dynamic_programming",
    "ExhaustiveTooLarge", "durr_hoyer", "quantum_random", "quantum_hybrid",
    # quantum circuits and statistics
    "state_preparation", "threshold_oracle", "diffusion", "grover_iterate", "ThresholdOracleGate", "DiffusionGate",
    "GroverIterateGate", "search_circuit", "resources",
    "problem_cost", "QuantizedCost", "export", "decode_counts", "AerBackend", "IdealBackend", "RankBackend", "DHRun",
    "DHStatistics", "dh_statistics", "rank_model_statistics", "dh_budget", "DEFAULT_LAMBDA", "DEFAULT_MAX_VALUE_BITS",
    # qiskit-algorithms interop (qtraj.optimization: the qiskit-optimization drop-in)
    "amplification_problem", "marking_cost", "marking_oracle", "grover_iterations",
    # figures
    "plot_result",
    # what a quantum search costs
    "estimate_resources", "FaultTolerantModel",
    "__version__",
]
