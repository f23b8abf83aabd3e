"""qiskit-algorithms interop: qtraj's threshold oracle and Grover iterate as an ``AmplificationProblem``.

* :func:`amplification_problem`: the whole ``qiskit_algorithms.AmplificationProblem`` of a
  cost and a threshold (oracle, state preparation on the index qubits, the iterate as
  ``grover_operator``, ``objective_qubits``, ``is_good_state``, ``post_processing``), ready
  for ``Grover(...).amplify`` with every ``iterations`` form it accepts;
* :func:`marking_cost`, :func:`marking_oracle`: an oracle that marks given bitstrings (or
  states of a layout) in one call;
* :func:`grover_iterations`: the powers ``Grover`` would try for an ancilla-free oracle.

**Grover's cap on tries counts the ancillas.** With the default iterations, an iterator or
a growth rate, ``Grover.amplify`` tries at most ``max(10, 2**oracle.num_qubits)`` powers,
and ``oracle.num_qubits`` includes qtraj's value qubits: 5 index qubits and 3 value qubits
allow 256 tries where an ancilla-free oracle on the same 5 qubits allows 32. The power cap
(``ceil(2**(n/2))``) reads ``grover_operator.reflection_qubits`` and is right. Pass
``iterations=grover_iterations(problem, ...)`` (a list: tried in order, no cap of its own)
to get exactly the tries the peer expects.

Bit order: ``Grover`` measures ``objective_qubits`` (the index qubits ``0 .. n-1``) into a
register whose bitstring is Qiskit's, most significant first: ``int(bits, 2)`` is the index
code (for a product layout, variable 0's digit in the lowest bits).

Needs the optional extra ``pip install qtraj[algorithms]`` for :func:`amplification_problem`
only; the other functions build plain Qiskit circuits.
"""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Iterable, Iterator
from typing import Any

import numpy as np
from qiskit.circuit import QuantumCircuit

from .._validation import ArgumentTypeError, check_float, check_int
from ..problems.base import Problem
from ..space import SearchSpace
from .encoding import QuantizedCost, problem_cost, table_cost
from .grover import grover_iterate, state_preparation
from .layout import IndexLayout, ProductLayout
from .oracles import _check_threshold, threshold_oracle

__all__ = ["amplification_problem", "marking_cost", "marking_oracle", "grover_iterations", "GROWTH_RATE"]

#: ``qiskit_algorithms.Grover``'s default growth rate of the power (``iterations=None``)
GROWTH_RATE = 1.2


def _marked_codes(marked: Iterable[Any], num_qubits: int | None, layout: IndexLayout | None) -> tuple[IndexLayout, np.ndarray]:
    """The layout and the marked states of ``marked`` (bitstrings or integers)."""
    if isinstance(marked, (str, bytes)) or not isinstance(marked, Iterable):
        raise ArgumentTypeError(f"marked: expected a list of bitstrings or integers, got {marked!r}")
    items = list(marked)
    if not items:
        raise ValueError("marked: expected at least one bitstring or state, got none")
    if all(isinstance(b, str) for b in items):
        widths = {len(b) for b in items}
        bad = [b for b in items if not b or set(b) - {"0", "1"}]
        if bad or len(widths) != 1:
            raise ValueError(f"marked: bitstrings of one length, of 0 and 1 only, got {items!r}")
        n = widths.pop()
        if num_qubits is not None and check_int("num_qubits", num_qubits, 1) != n:
            raise ValueError(f"num_qubits: {num_qubits} does not match the bitstrings' length {n}")
        if layout is not None:
            if layout.num_qubits != n:
                raise ValueError(f"marked: bitstrings of {n} bits, but the layout has {layout.num_qubits} index qubits")
            states = layout.state_of_code(np.array([int(b, 2) for b in items], dtype=np.int64))
            if np.any(states < 0):
                raise ValueError("marked: a bitstring is an unused code of the layout (no state)")
            return layout, states
        values = [int(b, 2) for b in items]
    elif all(isinstance(b, numbers.Integral) and not isinstance(b, (bool, np.bool_)) for b in items):
        values = [int(b) for b in items]
        if layout is not None:
            if num_qubits is not None:
                raise ValueError("num_qubits: give num_qubits or layout, not both")
            N = layout.space.size
            bad = [v for v in values if not 0 <= v < N]
            if bad:
                raise ValueError(f"marked: states must lie in [0, {N - 1}] (the layout's space), got {bad}")
            states = np.array(values, dtype=np.int64)
            if np.any(layout.code_of_state(states) < 0):
                raise ValueError("marked: a state the layout does not index")
            return layout, states
        if num_qubits is None:
            raise ValueError("num_qubits: required with integer states (or give layout=, or bitstrings)")
        n = check_int("num_qubits", num_qubits, 1)
        bad = [v for v in values if not 0 <= v < 2**n]
        if bad:
            raise ValueError(f"marked: states must lie in [0, {2**n - 1}] on {n} qubits, got {bad}")
    else:
        raise ArgumentTypeError(f"marked: expected bitstrings (str) or integers, not a mix, got {items!r}")
    if layout is not None:
        raise AssertionError("unreachable: layouts handled above")
    if n > 24:
        raise ValueError(f"num_qubits: at most 24 for a marking oracle (a table of 2**n costs), got {n}")
    space = SearchSpace([np.arange(2**n, dtype=float)], names=["x"])
    return ProductLayout(space), np.array(values, dtype=np.int64)


def marking_cost(marked: Iterable[Any], num_qubits: int | None = None, *,
                 layout: IndexLayout | None = None) -> QuantizedCost:
    """A table cost that is 0 on the ``marked`` states and 1 elsewhere: threshold 1 marks exactly them.

    Parameters
    ----------
    marked
        Bitstrings in Qiskit's order (``"011"``: qubits 0 and 1 are 1; all of one length), or
        integers: index codes on ``num_qubits`` qubits, or, with ``layout``, states of
        ``layout.space``.
    num_qubits
        The index qubits (with integer ``marked`` and no ``layout``; implied by bitstrings).
    layout
        An index layout whose states ``marked`` names (default: one register of
        ``num_qubits`` qubits, every code a state).

    Returns
    -------
    QuantizedCost
        ``q = 0`` on the marked states, ``1`` on the others, so that
        ``threshold_oracle(cost, 1)`` is ``(-1)^[x marked]`` on the index register.

    Examples
    --------
    >>> from qtraj.quantum import marking_cost
    >>> c = marking_cost(["011", "110"])
    >>> [int(i) for i in c.marked(1).nonzero()[0]]
    [3, 6]
    """
    lay, states = _marked_codes(marked, num_qubits, layout)
    codes = lay.valid_codes()
    costs = np.where(np.isin(lay.state_of_code(codes), states), 0.0, 1.0)
    return table_cost(lay, costs, resolution=1.0)


def marking_oracle(marked: Iterable[Any], num_qubits: int | None = None, *,
                   layout: IndexLayout | None = None) -> QuantumCircuit:
    """The phase oracle ``|x>|0> -> (-1)^[x marked] |x>|0>`` in one call.

    ``threshold_oracle(marking_cost(marked, num_qubits, layout=layout), 1)``: the index
    register, then the value qubits (ancillas, returned to ``|0>``). Arguments as
    :func:`marking_cost`.

    Examples
    --------
    >>> from qtraj.quantum import marking_oracle
    >>> oracle = marking_oracle(["11"])
    >>> oracle.num_qubits  # 2 index qubits and 3 value qubits
    5
    """
    return threshold_oracle(marking_cost(marked, num_qubits, layout=layout), 1)


def _as_cost(cost: QuantizedCost | Problem) -> QuantizedCost:
    if isinstance(cost, QuantizedCost):
        return cost
    if isinstance(cost, Problem):
        return problem_cost(cost)
    raise ArgumentTypeError(f"cost: expected a QuantizedCost or a qtraj Problem, got {type(cost).__name__}")


def amplification_problem(cost: QuantizedCost | Problem, threshold: int | None = None, *,
                          from_cost: float | None = None, prep: QuantumCircuit | None = None) -> Any:
    """The ``qiskit_algorithms.AmplificationProblem`` of searching for ``q(x) < q_y``.

    Parameters
    ----------
    cost
        A :class:`~qtraj.quantum.encoding.QuantizedCost` (:func:`~qtraj.quantum.problem_cost`,
        :func:`marking_cost`) or a qtraj :class:`~qtraj.problems.Problem` (quantized with
        :func:`~qtraj.quantum.problem_cost`'s defaults).
    threshold
        The integer threshold ``q_y``; or give ``from_cost=y``, a cost (quantized by
        :meth:`QuantizedCost.q_of_cost`).
    from_cost
        A threshold in cost units instead of ``threshold``.
    prep
        The state preparation on the index qubits (default
        :func:`~qtraj.quantum.state_preparation`: uniform over the N states).

    Returns
    -------
    qiskit_algorithms.AmplificationProblem
        ``oracle``: :func:`~qtraj.quantum.threshold_oracle` (index qubits, then value qubits);
        ``state_preparation``: ``prep`` (it acts on the oracle's first ``n`` qubits);
        ``grover_operator``: :func:`~qtraj.quantum.grover_iterate`, which reflects about the
        index qubits only (qiskit's default would reflect the value qubits too);
        ``objective_qubits``: the index qubits ``0 .. n-1``; ``is_good_state(bits)``: whether
        the oracle marks the measured code; ``post_processing(bits)``: the state of the space
        that code indexes (``-1`` for an unused code), so ``GroverResult.assignment`` is a state.

    Notes
    -----
    Every ``iterations`` form of ``Grover`` works: ``None`` (growth rate 1.2), an int, a list,
    an iterator, ``growth_rate=``. The default, an iterator or a growth rate stop at
    ``max(10, 2**oracle.num_qubits)`` tries, which counts the value qubits; see the module
    docstring and :func:`grover_iterations` for the peer's cap on the index qubits alone.

    Examples
    --------
    >>> from qiskit.primitives import StatevectorSampler
    >>> from qiskit_algorithms import Grover
    >>> from qtraj.quantum import amplification_problem, marking_cost
    >>> problem = amplification_problem(marking_cost(["101"]), 1)
    >>> result = Grover(sampler=StatevectorSampler(seed=1)).amplify(problem)
    >>> result.top_measurement, bool(result.oracle_evaluation), int(result.assignment)
    ('101', True, 5)
    """
    try:
        from qiskit_algorithms import AmplificationProblem
    except ImportError:  # pragma: no cover - depends on the environment
        raise ImportError("amplification_problem needs qiskit-algorithms: pip install qtraj[algorithms]") from None
    c = _as_cost(cost)
    if (threshold is None) == (from_cost is None):
        raise ValueError("amplification_problem: give exactly one of threshold (integer q_y) or from_cost")
    if from_cost is not None:
        threshold = c.q_of_cost(from_cost)
    assert threshold is not None  # exactly one of threshold and from_cost, checked above
    q_y = _check_threshold(c, threshold)
    if not isinstance(q_y, int):
        raise ArgumentTypeError(f"threshold: expected an integer q_y, got a Parameter {q_y!r}")
    layout = c.layout
    n = layout.num_qubits
    a = state_preparation(layout) if prep is None else prep
    if a.num_qubits != n:
        raise ValueError(f"prep: expected {n} qubits (the index register), got {a.num_qubits}")

    def code_of(bits: str) -> int:
        if len(bits) != n or set(bits) - {"0", "1"}:
            raise ValueError(f"bits: expected {n} characters 0/1 (the index qubits, Qiskit's order), got {bits!r}")
        return int(bits, 2)

    def is_good_state(bits: str) -> bool:
        code = np.array([code_of(bits)], dtype=np.int64)
        return bool(layout.state_of_code(code)[0] >= 0 and c.q_of_codes(code)[0] < q_y)

    def post_processing(bits: str) -> int:
        return int(layout.state_of_code(np.array([code_of(bits)], dtype=np.int64))[0])

    return AmplificationProblem(
        oracle=threshold_oracle(c, q_y), state_preparation=a, grover_operator=grover_iterate(c, q_y, a),
        objective_qubits=list(range(n)), is_good_state=is_good_state, post_processing=post_processing)


def _index_qubits(of: Any) -> int:
    if isinstance(of, numbers.Integral) and not isinstance(of, bool):
        return check_int("num_index_qubits", of, 1)
    if isinstance(of, QuantizedCost):
        n: int = of.layout.num_qubits
        return n
    if isinstance(of, Problem):
        return ProductLayout(of.space).num_qubits
    reflect = getattr(getattr(of, "grover_operator", None), "reflection_qubits", None)
    if reflect is not None:  # an AmplificationProblem
        return len(reflect)
    raise ArgumentTypeError("problem: expected an AmplificationProblem, a QuantizedCost, a Problem or a number of "
                            f"index qubits, got {type(of).__name__}")


def grover_iterations(problem: Any, iterations: int | list[int] | Iterator[int] | None = None, *,
                      growth_rate: float | None = None) -> list[int]:
    """The powers ``qiskit_algorithms.Grover`` would try for an oracle without ancillas.

    Parameters
    ----------
    problem
        What the search runs over: an ``AmplificationProblem`` (its ``grover_operator``'s
        ``reflection_qubits``), a :class:`~qtraj.quantum.encoding.QuantizedCost`, a qtraj
        ``Problem`` or the number ``n`` of index qubits.
    iterations, growth_rate
        ``Grover``'s own arguments, in the same forms: ``None`` (growth rate 1.2), an int,
        a list, an iterator; or a ``growth_rate > 1``.

    Returns
    -------
    list of int
        An int ``r`` gives ``[r]`` and a list is returned as given (Grover tries those
        without a cap). An iterator or a growth rate gives its powers up to Grover's caps
        computed on the ``n`` index qubits: at most ``max(10, 2**n)`` tries, stopping at the
        first power above ``ceil(2**(n/2))``. Pass the list as ``Grover(iterations=...)``.

    Examples
    --------
    >>> import itertools
    >>> from qtraj.quantum import grover_iterations
    >>> grover_iterations(3)             # Grover's default growth rate 1.2, power cap ceil(2**1.5) = 3
    [1, 1, 1, 2, 2, 2, 3]
    >>> len(grover_iterations(5, itertools.repeat(0)))   # 2**5 tries, not 2**(5 + value qubits)
    32
    """
    n = _index_qubits(problem)
    if growth_rate is not None and iterations is not None:
        raise ValueError("iterations, growth_rate: pass one of them, not both (as Grover)")
    if isinstance(iterations, numbers.Integral) and not isinstance(iterations, bool):
        return [int(iterations)]
    if isinstance(iterations, list):
        return [int(check_int("iterations[i]", r, 0)) for r in iterations]
    if iterations is None:
        rate = check_float("growth_rate", GROWTH_RATE if growth_rate is None else growth_rate, minimum=1.0,
                           open_minimum=True)
        source: Iterator[int] = (int(rate**k) for k in itertools.count(1))
    elif isinstance(iterations, Iterator):
        source = iterations
    else:
        raise ArgumentTypeError(f"iterations: expected None, an int, a list or an iterator, got {type(iterations).__name__}")
    max_tries = max(10, 2**n)
    max_power = math.ceil(2 ** (n / 2))
    out: list[int] = []
    for power in itertools.islice(source, max_tries):
        if power > max_power:
            break
        out.append(int(power))
    return out
