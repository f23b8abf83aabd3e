"""Integer costs for the threshold oracles.

Costs are quantized to integers with a stated ``resolution``:
``cost ~= offset + resolution * q``. The oracle for threshold ``q_y`` marks the codes with
``q(code) < q_y``. Infeasible states and unused codes get a *penalty* integer that is
never below any threshold, so they are never marked; thresholds run from the
cheapest quantized cost to ``q_hi`` (= the largest feasible quantized cost + 1, the
threshold that stands for ``y = +inf``).

The value register must hold ``v = q(code) - q_y`` for every code and every threshold
the oracle accepts (``q_lo - 1 <= q_y <= q_hi``) in two's complement without wrapping;
:attr:`QuantizedCost.value_bits` is computed from the exact range of ``v`` (not guessed).
Integer costs are kept within ``+-2**53`` (exact in a float), so no step count overflows.

Two representations share that contract:

* ``table``: ``q`` for every code of the index register (any cost function);
* ``separable``: ``q = sum_t q_t(digits of the term's variables)`` over terms on one or
  two variables (tables extended to every code of their registers, unused codes
  penalized). The oracle compiles each term separately, so gates grow with the terms'
  table sizes, never with N.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .._limits import SizeLimitError, check_circuit_size, check_memory, fmt_count
from .._validation import ArgumentTypeError, check_float, check_int
from ..problems.base import Problem, Term
from .constants import DEFAULT_MAX_VALUE_BITS
from .layout import IndexLayout, PackedLayout, ProductLayout

#: the largest integer cost (in steps) a quantization may produce: exact in a float64
_MAX_STEPS = 2**53

#: fewest value qubits an automatic resolution can aim at (one step above the minimum, plus the sign)
_MIN_VALUE_BITS = 3


def _check_resolution(resolution: float | None) -> float | None:
    """A given ``resolution`` as a finite positive float (``None``: automatic)."""
    if resolution is None:
        return None
    return check_float("resolution", resolution, minimum=0.0, open_minimum=True)


def _steps(scaled: np.ndarray, resolution: float, what: str) -> np.ndarray:
    """``scaled`` (already ``floor((c - offset) / resolution + 1/2)`` in float) as int64, refusing overflow."""
    if scaled.size and not (np.all(np.isfinite(scaled)) and np.max(np.abs(scaled)) <= _MAX_STEPS):
        raise ValueError(f"resolution: {resolution!r} is too fine for the spread of the {what} "
                         f"(more than 2**53 steps); give a coarser resolution")
    out: np.ndarray = scaled.astype(np.int64)
    return out


#: ``strategy="auto"`` takes the table oracle for integer separable costs that would need more
#: than ``max_value_bits`` when the index register has at most this many qubits
AUTO_TABLE_QUBITS = 16


class ValueBitsExceeded(SizeLimitError):
    """A separable quantization that is exact only with more value qubits than ``max_value_bits``
    (a ``ValueError``; ``strategy="auto"`` then takes the table oracle)."""


class NoFeasibleState(ValueError):
    """Every state the costs cover is infeasible (all ``+inf``), so no threshold marks anything:
    a proof that the indexed states hold no feasible one (a ``ValueError``)."""


def twos_complement_bits(lo: int, hi: int) -> int:
    """Smallest m with ``-2^(m-1) <= lo`` and ``hi <= 2^(m-1) - 1`` (at least 2)."""
    m = 2
    while not (-(2 ** (m - 1)) <= lo and hi <= 2 ** (m - 1) - 1):
        m += 1
    return m


@dataclass(frozen=True)
class QTerm:
    """An integer term on index qubits: ``table[local code]`` over ``qubits`` (LSB first)."""

    qubits: tuple[int, ...]
    table: np.ndarray


class QuantizedCost:
    """Integer cost on the codes of an index layout (see module docstring)."""

    #: set by the builders (:func:`table_cost`, :func:`separable_cost`) after construction
    saturated_above: float | None

    def __init__(self, layout: IndexLayout, kind: str, resolution: float, offset: float,
                 q_lo: int, q_hi: int, table: np.ndarray | None = None,
                 terms: tuple[QTerm, ...] = (), min_gap: float | None = None):
        self.layout = layout
        self.kind = kind
        self.resolution = float(resolution)
        self.offset = float(offset)
        self.q_lo = int(q_lo)
        self.q_hi = int(q_hi)
        self.table = table
        self.terms = terms
        self.min_gap = min_gap
        qmin, qmax = self._range()
        # v = q - q_y over every code and every accepted threshold q_y in [q_lo - 1, q_hi]
        self.value_bits = twos_complement_bits(qmin - self.q_hi, qmax - (self.q_lo - 1))

    # ------------------------------------------------------------ evaluation
    def _range(self) -> tuple[int, int]:
        """Smallest and largest q over every code (exact when the register is small enough to list)."""
        if self.kind == "table":
            assert self.table is not None  # kind "table" always comes with its table
            return int(self.table.min()), int(self.table.max())
        if self.layout.num_qubits <= 22:
            q = self.q_of_codes(np.arange(2**self.layout.num_qubits))
            return int(q.min()), int(q.max())
        return (sum(int(t.table.min()) for t in self.terms), sum(int(t.table.max()) for t in self.terms))

    def q_of_codes(self, codes: npt.ArrayLike) -> np.ndarray:
        """Quantized cost of each code of the index register (penalties included)."""
        c = np.asarray(codes, dtype=np.int64)
        if self.kind == "table":
            assert self.table is not None  # kind "table" always comes with its table
            return self.table[c]
        out = np.zeros(c.shape, dtype=np.int64)
        for t in self.terms:
            local = np.zeros(c.shape, dtype=np.int64)
            for j, q in enumerate(t.qubits):
                local |= ((c >> q) & 1) << j
            out += t.table[local]
        return out

    def q_of_cost(self, y: float) -> int:
        """The integer threshold for a cost ``y`` (``+inf`` -> ``q_hi``, marking every feasible state)."""
        if isinstance(y, bool) or not isinstance(y, numbers.Real):
            raise ArgumentTypeError(f"threshold: expected a number (a cost), got {y!r}")
        y = float(y)
        if math.isnan(y):
            raise ValueError("threshold: expected a number (a cost, or inf for every feasible state), got nan")
        if not math.isfinite(y):
            if y > 0:
                return self.q_hi
            raise ValueError("threshold: -inf marks nothing useful; give a finite threshold")
        scaled = (y - self.offset) / self.resolution + 0.5  # may overflow to +-inf: clamped below
        if scaled >= self.q_hi:
            return self.q_hi
        if scaled < self.q_lo - 1:
            return self.q_lo - 1
        return math.floor(scaled)  # in [q_lo - 1, q_hi - 1] after the two clamps

    def marked(self, q_y: int) -> np.ndarray:
        """Boolean over all codes: the oracle's marked set for integer threshold ``q_y``."""
        codes = np.arange(2**self.layout.num_qubits)
        used = self.layout.state_of_code(codes) >= 0
        return used & (self.q_of_codes(codes) < q_y)

    def describe(self) -> dict[str, Any]:
        return {
            "strategy": self.kind,
            "resolution": self.resolution,
            "offset": self.offset,
            "value_bits": self.value_bits,
            "threshold_range": [self.q_lo, self.q_hi],
            "min_cost_gap": self.min_gap,
            "order_exact": None if self.min_gap is None else bool(self.min_gap > 2 * self.resolution and getattr(self, "saturated_above", None) is None),
            "saturated_above": getattr(self, "saturated_above", None),
        }


# ------------------------------------------------------------------ builders
def _check_costs_spread(cmin: float, cmax: float, what: str) -> None:
    if not math.isfinite(cmax - cmin):
        raise ValueError(f"{what}: the finite costs span [{cmin}, {cmax}], a range wider than a float holds")


def _auto_resolution(spread: float, max_value_bits: int) -> float:
    if spread <= 0:
        return 1.0
    steps: int = 2 ** (max_value_bits - 2) - 1
    return spread / steps


def table_cost(layout: IndexLayout, costs: np.ndarray, resolution: float | None = None,
               max_value_bits: int = DEFAULT_MAX_VALUE_BITS) -> QuantizedCost:
    """Quantize ``costs`` (one per valid code, in the order of ``layout.valid_codes()``).

    ``resolution=None``: 1 for integer costs that fit ``max_value_bits``; otherwise a quarter
    of the gap between the two cheapest distinct costs (so the minimum stays isolated), and
    if the spread then needs more than ``max_value_bits`` value qubits, costs above the
    top of the range are saturated there (they compare equal to each other; the minimum
    and every threshold below the saturation level are unaffected). ``+inf`` entries are
    infeasible.
    """
    resolution = _check_resolution(resolution)
    max_value_bits = check_int("max_value_bits", max_value_bits, _MIN_VALUE_BITS)
    n_codes = 2**layout.num_qubits
    valid = layout.valid_codes()
    costs = np.asarray(costs, dtype=float).reshape(-1)
    if costs.size != valid.size:
        raise ValueError(f"costs: expected {valid.size} values (one per valid code), got {costs.size}")
    fin = np.isfinite(costs)
    if np.isnan(costs).any():
        raise ValueError("costs: NaN cost (use +inf for an infeasible state)")
    if not fin.any():
        raise NoFeasibleState("costs: every state is infeasible")
    cmin, cmax = float(costs[fin].min()), float(costs[fin].max())
    _check_costs_spread(cmin, cmax, "costs")
    u = np.unique(costs[fin])
    gap = float(np.min(np.diff(u))) if u.size > 1 else None
    cap = None
    if resolution is None:
        # exact integers only: a tolerance would merge distinct costs (0 and 1e-10) into one step
        integral = bool(np.all(np.round(costs[fin]) == costs[fin]))
        if integral and (cmax - cmin) <= 2 ** (max_value_bits - 1) - 3:
            resolution = 1.0  # exact
        else:
            # isolate the minimum: the two cheapest distinct costs land 4 steps apart
            resolution = float(u[1] - u[0]) / 4 if u.size > 1 else 1.0
            if not resolution > 0:  # a gap of a few subnormals: a quarter of it underflows to 0
                resolution = float(u[1] - u[0])
            if (cmax - cmin) / resolution > 2 ** (max_value_bits - 1) - 3:
                cap = 2 ** (max_value_bits - 1) - 3  # saturate: costs above offset + cap*res compare equal
    if not resolution > 0:
        raise ValueError(f"resolution: must be positive, got {resolution}")
    offset = cmin
    q = np.zeros(n_codes, dtype=np.int64)
    with np.errstate(over="ignore"):  # a step count beyond 2**53 is refused by _steps (or saturated)
        qf = np.floor((costs[fin] - offset) / resolution + 0.5)
    if cap is not None:
        qf = np.minimum(qf, cap)  # in float, before any cast: never wraps
    qv = _steps(qf, resolution, "costs")
    q_lo, q_hi = int(qv.min()), int(qv.max()) + 1
    full = np.full(costs.size, q_hi, dtype=np.int64)
    full[fin] = qv
    q[:] = q_hi  # unused codes: never below a threshold
    q[valid] = full
    qc = QuantizedCost(layout, "table", resolution, offset, q_lo, q_hi, table=q, min_gap=gap)
    qc.saturated_above = None if cap is None else offset + cap * resolution
    return qc


def separable_cost(layout: ProductLayout, const: float, terms: list[Term],
                   resolution: float | None = None, max_value_bits: int = DEFAULT_MAX_VALUE_BITS, *,
                   integers: str = "exact") -> QuantizedCost:
    """Quantize a separable cost ``const + sum_t terms[t]`` term by term.

    ``resolution=None``: 1 for integer terms whose total spread fits ``max_value_bits``.
    Wider integer terms, by ``integers``: ``"exact"`` (default) resolution 1 all the same
    (more value bits: the circuit size guards refuse what cannot be built or simulated),
    ``"coarse"`` the coarser resolution that keeps within ``max_value_bits`` (the minimum
    may then share its step), ``"refuse"`` :class:`ValueBitsExceeded`.

    Each term is shifted by its minimum and rounded: ``q_t = round((t - min t) / resolution)``.
    Infeasible entries and unused digit codes get ``P_t = q_hi - sum_{s != t} min q_s``, so any
    state touching one costs at least ``q_hi``.
    """
    if not isinstance(layout, ProductLayout):
        raise ArgumentTypeError("layout: separable oracles need a ProductLayout (one register per variable)")
    resolution = _check_resolution(resolution)
    max_value_bits = check_int("max_value_bits", max_value_bits, _MIN_VALUE_BITS)
    const = check_float("const", const)
    regs = layout.registers
    D = len(regs)
    terms = list(terms)
    covered = {v for t in terms for v in t.variables}
    for k, r in enumerate(regs):  # variables whose unused codes no term would penalize
        if k not in covered and r.levels < 2**r.size:
            terms.append(Term((k,), np.zeros(r.levels)))
    for t in terms:
        if any(not 0 <= v < D for v in t.variables):
            raise ValueError(f"term on variables {t.variables}: outside 0..{D - 1}")
    mins = []
    spreads = []
    for t in terms:
        f = np.isfinite(t.table)
        if np.isnan(t.table).any():
            raise ValueError(f"term on variables {t.variables}: NaN entry (use +inf for infeasible)")
        if not f.any():
            raise NoFeasibleState(f"term on variables {t.variables}: every entry is infeasible")
        _check_costs_spread(float(t.table[f].min()), float(t.table[f].max()), f"term on variables {t.variables}")
        mins.append(float(t.table[f].min()))
        spreads.append(float(t.table[f].max() - t.table[f].min()))
    if resolution is None:
        # exact integers only: a tolerance would merge distinct entries (0 and 1e-10) into one step
        integral = all(bool(np.all(np.round(t.table[np.isfinite(t.table)]) == t.table[np.isfinite(t.table)]))
                       for t in terms)
        total = sum(spreads)
        if integral and total <= 2 ** (max_value_bits - 1) - 3:  # integer terms: resolution 1 is exact
            resolution = 1.0
        elif integral and integers == "exact":  # exact, however many value bits (the circuit guards size it)
            resolution = 1.0
        elif integral and integers == "refuse":
            need = twos_complement_bits(-int(total) - 1, int(total) + 1)
            raise ValueBitsExceeded(
                f"max_value_bits: the separable oracle's integer terms span {total:.6g}, exact only with {need} "
                f"value qubits, over max_value_bits={max_value_bits}; use strategy='table' (it saturates above "
                f"the range), a coarser resolution=..., or max_value_bits={need}")
        elif integral:  # integer terms too wide for max_value_bits: a coarser resolution that keeps within it
            resolution = _auto_resolution(total, max_value_bits)
        elif layout.num_states <= 2**22:
            # isolate the minimum: rounding T terms moves a total by < T/2 steps, so steps of
            # (c2 - c1) / (T + 1) keep the cheapest state strictly below every other
            tot = np.full(layout.space.size, float(const))
            dg = layout.space.digits(np.arange(layout.space.size))
            for t in terms:
                tot += t.table[tuple(dg[:, v] for v in t.variables)]
            u = np.unique(tot[np.isfinite(tot)])
            resolution = float(u[1] - u[0]) / (len(terms) + 1) if u.size > 1 else 1.0
            if not resolution > 0:  # a gap of a few subnormals underflows when divided
                resolution = float(u[1] - u[0])
        else:
            resolution = _auto_resolution(total, max_value_bits)
    if not resolution > 0:
        raise ValueError(f"resolution: must be positive, got {resolution}")
    qts = []
    for t, mn in zip(terms, mins, strict=True):
        tab = t.table
        f = np.isfinite(tab)
        q = np.zeros(tab.shape, dtype=np.int64)
        with np.errstate(over="ignore"):  # refused by _steps
            q[f] = _steps(np.floor((tab[f] - mn) / resolution + 0.5), resolution, f"term on variables {t.variables}")
        qts.append((t, q, f))
    max_fin = [int(q[f].max()) for _, q, f in qts]
    q_hi = sum(max_fin) + 1
    if q_hi > _MAX_STEPS:
        raise ValueError(f"resolution: {resolution!r} is too fine for the spread of the terms "
                         "(more than 2**53 steps in all); give a coarser resolution")
    qterms = []
    for t, q, f in qts:
        pen = q_hi  # every other term is >= 0, so this alone reaches q_hi
        sizes = [regs[v].size for v in t.variables]
        full = np.full(tuple(2**s for s in sizes), pen, dtype=np.int64)
        sl = tuple(slice(0, regs[v].levels) for v in t.variables)
        block = np.where(f, q, pen)
        full[sl] = block
        qubits: list[int] = []
        for v in t.variables:
            qubits.extend(range(regs[v].offset, regs[v].offset + regs[v].size))
        # local code: the first variable's bits lowest
        if len(t.variables) == 1:
            flat = full
        else:
            flat = full.T.reshape(-1)  # index = d_i + 2^{n_i} d_j
        qterms.append(QTerm(tuple(qubits), np.ascontiguousarray(flat)))
    offset = float(const) + sum(mins)
    qc = QuantizedCost(layout, "separable", resolution, offset, 0, q_hi, terms=tuple(qterms), min_gap=None)
    qc.saturated_above = None
    return qc


def problem_cost(problem: Problem, layout: IndexLayout | None = None, strategy: str = "auto",
                 resolution: float | None = None, max_value_bits: int = DEFAULT_MAX_VALUE_BITS) -> QuantizedCost:
    """The quantized cost of ``problem`` on ``layout`` (default: one register per variable).

    ``strategy``: ``table`` (any problem; the costs of all N states are evaluated to build
    it), ``separable`` (problems with :meth:`Problem.separable_terms`), or ``auto``
    (separable when available on a product layout).
    """
    if layout is None:
        layout = ProductLayout(problem.space)
    sep = problem.separable_terms() if isinstance(layout, ProductLayout) else None
    auto = strategy == "auto"
    if auto:
        strategy = "separable" if sep is not None else "table"
    if strategy == "separable":
        if sep is None:
            raise ValueError(f"strategy 'separable': problem {problem.name!r} has no separable structure on this layout")
        const, terms = sep
        assert isinstance(layout, ProductLayout)  # sep is None on any other layout
        # auto, on a register small enough for a table oracle: integer terms too wide for
        # max_value_bits take the table oracle (it saturates above the range, the minimum stays
        # exact) rather than a coarser rounding of every term
        policy = "exact" if not auto else ("refuse" if layout.num_qubits <= AUTO_TABLE_QUBITS else "coarse")
        try:
            return separable_cost(layout, const, terms, resolution, max_value_bits, integers=policy)
        except ValueBitsExceeded:
            strategy = "table"
    if strategy != "table":
        raise ValueError(f"strategy: expected 'table', 'separable' or 'auto', got {strategy!r}")
    check_memory(f"the cost table of {fmt_count(2**layout.num_qubits)} codes", 32.0 * 2.0**layout.num_qubits)
    states = layout.state_of_code(layout.valid_codes())
    costs = problem.cost(states)
    return table_cost(layout, costs, resolution, max_value_bits)


def check_problem_circuit(problem: Problem, layout: IndexLayout | None = None, strategy: str = "auto",
                          resolution: float | None = None, max_value_bits: int = DEFAULT_MAX_VALUE_BITS, *, statevector: bool = False,
                          limit: int | None = None, hint: str = "") -> None:
    """Refuse (:class:`~qtraj._limits.CircuitTooLarge`), before any cost is tabulated, a threshold
    oracle of ``problem`` that cannot be built (or, with ``statevector``, simulated): the
    width is the layout's index qubits plus ``max_value_bits`` (the most the automatic
    resolution uses; 2 when ``resolution`` is given, since the value range is then known
    only from the costs). See :func:`qtraj._limits.check_circuit_size`."""
    if layout is None:
        layout = ProductLayout(problem.space)
    separable = isinstance(layout, ProductLayout) and problem.supports("separable")
    table = strategy == "table" or (strategy == "auto" and not separable)
    vb = check_int("max_value_bits", max_value_bits, _MIN_VALUE_BITS) if resolution is None else 2
    check_circuit_size(layout.num_qubits, vb, table=table, statevector=statevector, limit=limit, hint=hint)


def check_quantized_circuit(cost: QuantizedCost, *, statevector: bool = False, limit: int | None = None,
                            hint: str = "") -> None:
    """:func:`check_problem_circuit` with the quantization's own width (before any gate is built)."""
    check_circuit_size(cost.layout.num_qubits, cost.value_bits, table=cost.kind == "table", statevector=statevector,
                       limit=limit, hint=hint)


__all__ = ["QuantizedCost", "QTerm", "NoFeasibleState", "ValueBitsExceeded", "check_problem_circuit",
           "check_quantized_circuit", "table_cost", "separable_cost", "problem_cost", "twos_complement_bits", "PackedLayout"]
