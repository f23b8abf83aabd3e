"""A drop-in for qiskit-optimization users: :class:`DurrHoyerOptimizer`, an ``OptimizationAlgorithm``.

``DurrHoyerOptimizer(...).solve(qp)`` takes the ``QuadraticProgram`` that
``GroverOptimizer(...).solve(qp)`` takes and returns the same kind of
``OptimizationResult`` (``x`` in the program's own variables, ``fval``, ``status``,
``samples``)::

    from qiskit_optimization.algorithms import GroverOptimizer
    from qtraj.optimization import DurrHoyerOptimizer

    # result = GroverOptimizer(6, num_iterations=10, sampler=sampler).solve(qp)
    result = DurrHoyerOptimizer(6, num_iterations=10, sampler=sampler).solve(qp)

The program is converted as ``GroverOptimizer`` converts it (``converters=``, default
``QuadraticProgramToQubo(penalty=penalty)``: integer variables to binaries, constraints to
penalties, maximization to minimization), read as a :class:`~qtraj.problems.QUBOProblem`
(:meth:`~qtraj.problems.QUBOProblem.from_quadratic_program`), searched by qtraj's Dürr–Høyer
(:func:`~qtraj.quantum.durr_hoyer`: the paper's Algorithm 2 and stopping rule) and
interpreted back through the converters.

This module needs the optional extra ``pip install qtraj[optimization]`` (importing it
without qiskit-optimization raises ``ImportError`` with that line); ``import qtraj`` never
imports it.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np

from ._validation import ArgumentTypeError, check_int
from .problems.qubo import QUBOProblem
from .quantum.constants import DEFAULT_LAMBDA, DEFAULT_MAX_VALUE_BITS
from .quantum.encoding import problem_cost
from .quantum.layout import ProductLayout
from .quantum.minimum_finding import durr_hoyer
from .result import SearchResult

try:
    from qiskit_optimization.algorithms import (
        OptimizationAlgorithm,
        OptimizationResult,
        OptimizationResultStatus,
        SolutionSample,
    )
    from qiskit_optimization.converters import QuadraticProgramToQubo
    from qiskit_optimization.problems import QuadraticProgram
except ImportError:  # pragma: no cover - depends on the environment
    raise ImportError("qtraj.optimization needs qiskit-optimization: pip install qtraj[optimization]") from None

__all__ = ["DurrHoyerOptimizer", "DurrHoyerOptimizationResult"]

#: the fewest value qubits qtraj's oracle has (one step above the minimum and the sign)
_MIN_VALUE_QUBITS = 3


class DurrHoyerOptimizationResult(OptimizationResult):
    """``OptimizationResult`` of :class:`DurrHoyerOptimizer`, with qtraj's account of the run.

    Besides ``x``, ``fval``, ``variables``, ``status`` and ``samples`` (qiskit-optimization's):
    ``raw_samples`` (the same states in the QUBO's binary variables), ``intermediate_fval``
    (the minimization QUBO's value at the answer, as ``GroverOptimizationResult``'s),
    ``n_input_qubits`` (index qubits), ``n_output_qubits`` (value qubits of the oracle; 0
    when the ideal backend compared exact costs), ``oracle_calls`` (Grover rotations) and
    ``search_result``, qtraj's :class:`~qtraj.result.SearchResult` of the QUBO search.
    """

    def __init__(self, x: Any, fval: float, variables: Any, status: Any, *, samples: Any = None,
                 raw_samples: list[Any] | None = None, intermediate_fval: float = 0.0,
                 n_input_qubits: int = 0, n_output_qubits: int = 0, search_result: SearchResult | None = None):
        super().__init__(x=x, fval=fval, variables=variables, status=status, raw_results=search_result,
                         samples=samples)
        self.raw_samples = raw_samples
        self.intermediate_fval = intermediate_fval
        self.n_input_qubits = n_input_qubits
        self.n_output_qubits = n_output_qubits
        self.search_result = search_result
        self.oracle_calls = 0 if search_result is None else search_result.oracle_calls


class DurrHoyerOptimizer(OptimizationAlgorithm):
    """Dürr–Høyer minimum finding (qtraj) as a qiskit-optimization ``OptimizationAlgorithm``.

    The constructor mirrors ``GroverOptimizer``'s, so swapping one for the other is one line.

    Parameters
    ----------
    num_value_qubits
        ``GroverOptimizer``'s first argument. qtraj sizes the value register itself, from the
        exact range of the quantized costs, so it never wraps; this number is the most value
        qubits the *automatic* resolution may use (``max_value_bits``, at least 3): costs
        that need more are quantized more coarsely, the costliest states saturating, while
        the minimum stays isolated. Default :data:`~qtraj.quantum.DEFAULT_MAX_VALUE_BITS`.
    num_iterations
        Accepted for the one-line swap and not used: ``GroverOptimizer`` stops after
        ``num_iterations`` rounds without improvement; Dürr–Høyer stops on its rotation
        budget (``budget=``, default the paper's ``22.5 sqrt(N) + 1.4 log2(N)^2``), which bounds
        its failure probability.
    converters
        A ``QuadraticProgramConverter`` or a list of them, applied in order (default
        ``QuadraticProgramToQubo(penalty=penalty)``); ``TypeError`` for anything else.
    penalty
        The penalty factor of the default ``QuadraticProgramToQubo``.
    sampler
        Where the circuits run: any ``BaseSamplerV2`` (Aer's, ``StatevectorSampler``, a
        runtime sampler) or ``BackendV2``, or qtraj's ``"aer"`` (gate-level on AerSimulator),
        ``"ideal"`` (exact measurement statistics), ``"auto"`` (the default: Aer up to
        :data:`~qtraj.quantum.AUTO_AER_QUBITS` qubits, else ideal), ``"generic"`` or a fake
        device name.
    pass_manager
        Compiles the circuits for a ``BaseSamplerV2``/``BackendV2`` (default: a preset pass
        manager, see :class:`~qtraj.quantum.QiskitBackend`).
    seed
        An int or a ``numpy.random.Generator`` for Dürr–Høyer's random choices. ``None``
        draws the seed from ``qiskit_optimization.utils.algorithm_globals.random``, so
        ``algorithm_globals.random_seed = 1`` makes runs repeatable as with ``GroverOptimizer``.
        A seeded sampler (``SamplerV2(seed=...)``) is reseeded from it every round.
    lam, budget, strategy, resolution, max_value_bits, max_memory_bytes, noise_model
        :func:`~qtraj.quantum.durr_hoyer`'s. ``strategy="auto"`` (the default) takes the
        separable oracle when the QUBO's costs fit ``max_value_bits`` value qubits exactly,
        else the table oracle, whose automatic resolution respects ``max_value_bits`` (a
        penalty of 1e5 on 3 variables: 7 value qubits, not 21).

    Examples
    --------
    >>> from qiskit_optimization import QuadraticProgram
    >>> from qtraj.optimization import DurrHoyerOptimizer
    >>> qp = QuadraticProgram()
    >>> _ = qp.integer_var(0, 3, "x"); _ = qp.binary_var("y")
    >>> qp.minimize(linear={"x": 1, "y": 2})
    >>> _ = qp.linear_constraint(linear={"x": 1, "y": 1}, sense=">=", rhs=1)
    >>> result = DurrHoyerOptimizer(sampler="ideal", seed=1).solve(qp)
    >>> result.x.tolist(), float(result.fval), result.status.name
    ([1.0, 0.0], 1.0, 'SUCCESS')
    """

    def __init__(self, num_value_qubits: int | None = None, num_iterations: int | None = None,
                 converters: Any = None, penalty: float | None = None, sampler: Any = None,
                 pass_manager: Any = None, *, seed: Any = None, lam: float = DEFAULT_LAMBDA,
                 budget: float | str | None = None, strategy: str = "auto", resolution: float | None = None,
                 max_value_bits: int | None = None, max_memory_bytes: int | None = None,
                 noise_model: Any = None) -> None:
        if num_value_qubits is not None and max_value_bits is not None:
            raise ValueError("num_value_qubits, max_value_bits: give one of them (the same cap), not both")
        if num_value_qubits is not None:
            max_value_bits = max(_MIN_VALUE_QUBITS, check_int("num_value_qubits", num_value_qubits, 1))
        self._max_value_bits = check_int("max_value_bits", DEFAULT_MAX_VALUE_BITS if max_value_bits is None
                                         else max_value_bits, _MIN_VALUE_QUBITS)
        if num_iterations is not None:
            check_int("num_iterations", num_iterations, 1)
        self.num_iterations = num_iterations
        if strategy not in ("auto", "table", "separable"):
            raise ValueError(f"strategy: expected 'table', 'separable' or 'auto', got {strategy!r}")
        if seed is not None and not isinstance(seed, np.random.Generator) and (
                isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0):
            raise ArgumentTypeError(f"seed: expected a non-negative int, a numpy Generator or None, got {seed!r}")
        self._converters = self._prepare_converters(converters, penalty)
        self._sampler = "auto" if sampler is None else sampler
        self._pass_manager = pass_manager
        self._seed = seed
        self._options: dict[str, Any] = {"lam": lam, "budget": budget, "max_memory_bytes": max_memory_bytes,
                                         "noise_model": noise_model}
        self._strategy = strategy
        self._resolution = resolution

    @property
    def sampler(self) -> Any:
        """Where the circuits run (a ``BaseSamplerV2``, a ``BackendV2`` or a qtraj backend name)."""
        return self._sampler

    @sampler.setter
    def sampler(self, sampler: Any) -> None:
        self._sampler = "auto" if sampler is None else sampler

    def get_compatibility_msg(self, problem: QuadraticProgram) -> str:
        """Why ``problem`` cannot be converted to a QUBO (empty when it can), as ``GroverOptimizer``'s."""
        msg: str = QuadraticProgramToQubo.get_compatibility_msg(problem)
        return msg

    def _oracle(self, qubo: QUBOProblem) -> tuple[str, float | None]:
        """The oracle compilation and resolution: separable when exact within the value-qubit cap, else table."""
        if self._strategy != "auto":
            return self._strategy, self._resolution
        if self._resolution is not None:
            return "table", self._resolution
        try:
            sep = problem_cost(qubo, ProductLayout(qubo.space), "separable", None, self._max_value_bits)
        except ValueError:  # a separable quantization that refuses this spread: the table oracle does not
            return "table", None
        if sep.value_bits <= self._max_value_bits:
            return "separable", sep.resolution
        return "table", None

    def _seed_for_run(self) -> Any:
        if self._seed is not None:
            return self._seed
        from qiskit_optimization.utils import algorithm_globals

        return int(algorithm_globals.random.integers(0, 2**63 - 1))

    def solve(self, problem: QuadraticProgram) -> DurrHoyerOptimizationResult:
        """Minimize (or maximize) ``problem`` with Dürr–Høyer; the result is in ``problem``'s variables.

        Parameters
        ----------
        problem
            A ``QuadraticProgram`` that ``QuadraticProgramToQubo`` can convert (binary and
            bounded integer variables, linear constraints).

        Returns
        -------
        DurrHoyerOptimizationResult
            ``x`` (an ndarray in ``problem``'s variables), ``fval`` (``problem``'s objective at
            ``x``), ``status`` (``SUCCESS``, or ``INFEASIBLE`` when ``x`` violates a constraint:
            a penalty too small), ``samples``: the distinct states the run accepted as
            thresholds (its improvement history), interpreted back and sorted as
            qiskit-optimization sorts them (feasible first, best first), each with the same
            weight (``probability`` 1/k: Dürr–Høyer measures one state per round and keeps
            no distribution), ``raw_samples``: the same in the QUBO's variables.

        Raises
        ------
        QiskitOptimizationError
            When the program cannot be converted to a QUBO (continuous variables, ...).
        """
        if not isinstance(problem, QuadraticProgram):
            raise ArgumentTypeError(f"problem: expected a qiskit_optimization QuadraticProgram, "
                                    f"got {type(problem).__name__}")
        self._verify_compatibility(problem)
        qp_qubo = self._convert(problem, self._converters)
        qubo = QUBOProblem.from_quadratic_program(qp_qubo)
        strategy, resolution = self._oracle(qubo)
        extra = {} if self._pass_manager is None else {"pass_manager": self._pass_manager}
        res = durr_hoyer(qubo, backend=self._sampler, rng=self._seed_for_run(), strategy=strategy,
                         resolution=resolution, max_value_bits=self._max_value_bits, progress=False,
                         **self._options, **extra)
        x_qubo = np.asarray(res.x, dtype=float)
        raw = self._raw_samples(qubo, qp_qubo, res)
        samples, _ = self._interpret_samples(problem, raw, self._converters)
        quant = res.info.get("quantization")
        value_qubits = int(quant["value_bits"]) if isinstance(quant, dict) else 0
        result = self._interpret(
            x=x_qubo, problem=problem, converters=self._converters, result_class=DurrHoyerOptimizationResult,
            samples=samples, raw_samples=raw, intermediate_fval=float(qp_qubo.objective.evaluate(x_qubo)),
            n_input_qubits=int(res.info.get("index_qubits", qubo.space.ndim)), n_output_qubits=value_qubits,
            search_result=res)
        assert isinstance(result, DurrHoyerOptimizationResult)  # the result_class given
        return result

    @staticmethod
    def _raw_samples(qubo: QUBOProblem, qp_qubo: QuadraticProgram, res: SearchResult) -> list[Any]:
        """The distinct accepted thresholds (the answer first), as ``SolutionSample``s of the QUBO."""
        states: list[int] = [int(res.index)]
        for h in res.history:
            s = h.get("state")
            if h.get("stage") == "durr-hoyer" and isinstance(s, int) and s >= 0 and s not in states:
                states.append(s)
        values: Sequence[np.ndarray] = list(qubo.space.to_values(np.asarray(states, dtype=np.int64)))
        p = 1.0 / len(values)
        out = [SolutionSample(x=np.asarray(v, dtype=float), fval=float(qp_qubo.objective.evaluate(v)), probability=p,
                              status=OptimizationResultStatus.SUCCESS) for v in values]
        out.sort(key=lambda s: s.fval * qp_qubo.objective.sense.value)
        return out
