r"""What a quantum search costs end to end: logical resources per oracle call and per Dürr–Høyer run.

:func:`estimate_resources` prices Method IV (Dürr–Høyer over a whole grid) for any problem
whose space has a circuit layout, including the full-size grids that cannot be built as
circuits, with three oracle families:

``table``
    qtraj's threshold oracle on the cost of every state (:mod:`qtraj.quantum.oracles`).
    **It needs every one of the N costs, evaluated classically, before its first
    gate can be compiled** — that is the classical exhaustive search itself — and its parity
    ladder has ``m 2^n`` CNOTs per encoding.
``separable``
    the same oracle on the per-term parities of a separable cost (problems with
    :meth:`~qtraj.problems.base.Problem.separable_terms`: the piecewise-linear
    brachistochrone); ``n/a`` for the others.
``arithmetic``
    a cost model of the oracle a fault-tolerant machine would run: the cost evaluated
    reversibly from the node registers in ``b``-bit fixed point, no classical table
    (:func:`arithmetic_oracle`; the model each family declares with the capability
    ``"arithmetic"``, :meth:`~qtraj.problems.base.Problem.arithmetic_model`: the
    brachistochrone's quadrature and the isoperimetric problem's area; the moon landing has
    none, and says why).

The counts come from :mod:`qtraj.quantum.counts` (exact formulas of the table and separable
oracles, checked against their transpiled circuits; the arithmetic oracle's family model).

**Per run**: a Dürr–Høyer run of ``C`` oracle calls in ``R`` rounds costs ``C`` Grover
iterates and ``R`` state preparations, for ``C`` the measured mean calls *to find* the
minimum and the mean calls *spent* under the paper's stopping rule
(:func:`~qtraj.quantum.statistics.rank_model_statistics` unless measured statistics are
given). Depth per run: ``R`` state preparations plus ``C`` times the iterate's asymptotic
depth increment (the (max, +) iterate matrix applied until the increment is constant).

The run's **wall time** comes from :class:`~qtraj.quantum.ft_model.FaultTolerantModel`, beside
qtraj's classical exhaustive time on the same instance, measured here (or extrapolated from
a measured rate where the grid is too large to enumerate; :mod:`.classical_time`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

from .._validation import check_float, check_int
from ..problems.base import Problem
from ..quantum.counts import (
    MAX_TABLE_QUBITS,
    ArithmeticOracle,
    GateCounts,
    arithmetic_counts,
    arithmetic_model,
    arithmetic_oracle_circuit,
    arithmetic_precision,
    circuit_gate_counts,
    counts_dict,
    layout_prep_counts,
    oracle_counts,
    run_counts,
    with_diffusion,
)
from ..quantum.ft_model import T_PER_TOFFOLI, FaultTolerantModel, FTTime, t_per_rotation
from ..quantum.layout import ProductLayout
from .classical_time import best_two as _best_two
from .classical_time import measure_classical
from .report import TABLE_NOTE, OracleEstimate, ResourceEstimate

__all__ = ["ORACLE_FAMILIES", "estimate_resources", "arithmetic_oracle"]

#: the oracle families :func:`estimate_resources` prices
ORACLE_FAMILIES = ("table", "separable", "arithmetic")


def arithmetic_oracle(problem: Problem, best_two: Sequence[Sequence[int]] | None = None, *,
                      precision: Mapping[str, Any] | None = None) -> ArithmeticOracle:
    """The arithmetic oracle's cost model for ``problem`` at the precision that separates its best two states.

    ``best_two``: digits of the best state and the best of a different cost (default: found by
    :func:`~qtraj.estimation.classical_time.best_two`, which may run a classical search); or
    ``precision``: a result of :func:`~qtraj.quantum.counts.arithmetic_precision`. Raises a
    ``ValueError`` saying why for families without a model (capability ``"arithmetic"``).
    """
    arithmetic_model(problem)  # refuse before any search
    if precision is None:
        pair = _best_two(problem)["digits"] if best_two is None else best_two
        precision = arithmetic_precision(problem, pair)
    return arithmetic_counts(problem, precision)


def _check_estimators(estimator: str | Sequence[str]) -> tuple[str, ...]:
    """The external estimators asked for (``builtin`` is always run)."""
    from .estimators import ESTIMATORS

    names = (estimator,) if isinstance(estimator, str) else tuple(estimator)
    out = []
    for e in names:
        for part in str(e).split(","):
            part = part.strip()
            if part not in ESTIMATORS:
                raise ValueError(f"estimator: unknown {part!r}; expected one or more of {', '.join(ESTIMATORS)}")
            if part != "builtin" and part not in out:
                out.append(part)
    return tuple(out)


def _external(o: OracleEstimate, ests: Sequence[str], model: FaultTolerantModel,
              params: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Each external estimator on the run counts of ``o`` (an estimator's refusal is recorded, not raised)."""
    from .estimators import LogicalCounts, physical_estimate

    res: dict[str, dict[str, Any]] = {}
    for e in ests:
        res[e] = {}
        for key in ("to_find", "spent"):
            try:
                pe = physical_estimate(LogicalCounts.from_run(o, key), e, model=model, params=params.get(e))
                res[e][key] = pe.to_dict()
            except ImportError:
                raise
            except Exception as exc:  # noqa: BLE001 - an external estimator's refusal, reported per run
                res[e][key] = {"error": f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"}
    return res


def _check_families(oracle: str | Sequence[str] | None) -> tuple[str, ...]:
    fams = ORACLE_FAMILIES if oracle is None else ((oracle,) if isinstance(oracle, str) else tuple(oracle))
    for f in fams:
        if f not in ORACLE_FAMILIES:
            raise ValueError(f"oracle: unknown family {f!r}; expected one of {', '.join(ORACLE_FAMILIES)}")
    if not fams:
        raise ValueError("oracle: give at least one family")
    return fams


def _calls(problem: Problem, calls: Mapping[str, Any] | Any | None, seeds: int) -> dict[str, Any]:
    if calls is None:
        from ..quantum.statistics import rank_model_statistics

        s = rank_model_statistics(problem.space.size, seeds).summary()
        src = f"rank model, {seeds} seeds (exact for distinct costs)"
    else:
        s = dict(calls.summary()) if hasattr(calls, "summary") else dict(calls)
        src = str(s.get("source", f"measured ({s.get('backend', 'given')}, {s.get('seeds', '?')} seeds)"))
    out = {k: float(s[k]) for k in ("mean_calls_to_find", "mean_calls_spent", "mean_rounds")}
    for k, v in out.items():
        if not (math.isfinite(v) and v >= 0):
            raise ValueError(f"calls: {k} must be a finite number >= 0, got {v!r}")
    return {**out, "source": src}


def _finish(family: str, source: str, qubits: dict[str, int], call: GateCounts, oracle: GateCounts, prep: GateCounts,
            inc: Mapping[str, float], calls: Mapping[str, Any], model: FaultTolerantModel, precision: float | None,
            details: dict[str, Any], classical_first: float | None = None) -> OracleEstimate:
    rounds = float(calls["mean_rounds"])
    arb_run = float(calls["mean_calls_spent"]) * call.rz_arbitrary + rounds * prep.rz_arbitrary
    if precision is None:
        eps = model.synthesis_budget / arb_run if arb_run > 0 else None
    else:
        eps = float(precision)
    t_rot = 0.0 if eps is None else t_per_rotation(min(eps, 0.5))
    runs, walls = {}, {}
    for key, n_calls in (("to_find", calls["mean_calls_to_find"]), ("spent", calls["mean_calls_spent"])):
        r = run_counts(call, prep, float(n_calls), rounds, inc, t_rot)
        runs[key] = r
        ft: FTTime = model.run_time(logical_qubits=qubits["total"], t_count=r["t_count"] - T_PER_TOFFOLI * r["toffolis"],
                                    toffolis=r["toffolis"], nonclifford_depth=r["nonclifford_depth"], depth=r["depth"])
        w = ft.to_dict()
        if classical_first is not None:
            w["wall_time_with_table_s"] = ft.wall_time_s + classical_first
        walls[key] = w
    return OracleEstimate(family=family, available=True, source=source, qubits=qubits, per_call=counts_dict(call, t_rot),
                          oracle=counts_dict(oracle, t_rot), per_run=runs, precision=eps, t_per_rotation=t_rot or None,
                          wall_time=walls, classical_first_s=classical_first, details=details)


def _circuit_estimate(problem: Problem, family: str, calls: Mapping[str, Any], model: FaultTolerantModel,
                      precision: float | None, classical: Mapping[str, Any], exact_table: bool,
                      max_table_qubits: int) -> OracleEstimate:
    if family == "separable" and problem.separable_terms() is None:
        return OracleEstimate(family=family, available=False,
                              reason=f"{type(problem).__name__} has no separable cost (separable_terms() is None)")
    cm = oracle_counts(problem, family, max_table_qubits=max_table_qubits if exact_table else 0)
    inc = cm.iterate_increment()
    n, m = cm.index_qubits, cm.value_qubits
    details = {"counts": ("exact: the parity terms of the quantized cost" if cm.source == "exact" else
                          "generic: every parity of the index register active, m = max_value_bits (an upper bound)"),
               "diffusion": cm.diffusion.counts.to_dict(), "state_preparation": cm.prep.counts.to_dict()}
    first = float(classical["time_s"]) if family == "table" else None
    if family == "table":
        details["note"] = TABLE_NOTE
    return _finish(family, cm.source, {"index": n, "value": m, "ancilla": 0, "total": n + m}, cm.iterate(), cm.oracle(),
                   cm.prep.counts, inc, calls, model, precision, details, first)


def _arith_circuit(problem: Problem) -> tuple[Any, GateCounts, dict[str, Any]] | str:
    """The family's reversible cost built into the arithmetic threshold oracle and counted, or why not.

    Only through the declaration: a problem declaring ``"arithmetic"`` whose
    :meth:`~qtraj.problems.base.Problem.reversible_cost` builds (``ValueError`` or
    ``NotImplementedError`` from it: the reason is returned)."""
    if not problem.supports("arithmetic"):
        return f"{type(problem).__name__} does not declare the capability 'arithmetic'"
    try:
        rc = problem.reversible_cost()
    except (ValueError, NotImplementedError) as exc:
        return str(exc)
    circ = arithmetic_oracle_circuit(rc)
    gc, det = circuit_gate_counts(circ)
    try:
        from ..quantum import arithmetic as _generic  # type: ignore[attr-defined,unused-ignore]  # noqa: F401
        builder = "qtraj.quantum.arithmetic.ArithmeticOracleGate"
    except ImportError:
        builder = "qtraj.quantum.counts: U, the carry comparison [c < t], CZ kickback, U^dagger (no used-code flags)"
    det.update(builder=builder, word_bits=int(rc.word_bits), fraction_bits=int(rc.fraction_bits),
               reversible_cost=dict(rc.info()))
    return rc, gc, det


def _arith_estimate(problem: Problem, calls: Mapping[str, Any], model: FaultTolerantModel, precision: float | None,
                    classical: Mapping[str, Any], best_two: Sequence[Sequence[int]] | None,
                    reference: Sequence[float] | None, max_circuit_toffolis: float) -> OracleEstimate:
    """The arithmetic oracle counted from its circuit where the family builds one (and the model prices it at no
    more than ``max_circuit_toffolis``), else from the family's cost model; both side by side where both exist."""
    layout = ProductLayout(problem.space)
    n = layout.num_qubits
    ar: ArithmeticOracle | None = None
    why_model = None
    how = None
    try:
        arithmetic_model(problem)
    except ValueError as exc:
        why_model = str(exc).split(": ", 1)[-1]
    if why_model is None:
        if best_two is None:
            found = _best_two(problem, reference=reference, classical=classical)
            pair, how = found["digits"], found["how"]
        else:
            pair, how = [list(map(int, s)) for s in best_two], "given"
        ar = arithmetic_oracle(problem, precision=arithmetic_precision(problem, pair))
    built: tuple[Any, GateCounts, dict[str, Any]] | str
    if ar is not None and ar.toffolis > max_circuit_toffolis:
        built = (f"not built: the model prices the oracle at {ar.toffolis:,} Toffolis, above max_circuit_toffolis = "
                 f"{max_circuit_toffolis:,.0f}")
    else:
        built = _arith_circuit(problem)
    if ar is None and isinstance(built, str):
        return OracleEstimate(family="arithmetic", available=False, reason=why_model)
    prep = layout_prep_counts(layout)
    details: dict[str, Any] = {"diffusion": "A^dagger, X, a multi-controlled Z from n - 2 temporary ANDs (Gidney 2018), X, A"}
    if ar is not None:
        details.update({"word_bits": ar.word_bits, "fraction_bits": ar.fraction_bits, "integer_bits": ar.integer_bits,
                        "precision_from": how, "best_two": ar.precision, "toffolis_by_operation": ar.breakdown,
                        "construction": ar.construction, "cnots_and_depth": (
                            f"a model: {ArithmeticOracle.CX_PER_TOFFOLI} CNOTs and {ArithmeticOracle.LAYERS_PER_TOFFOLI} "
                            "logical layers per Toffoli of the ripple-carry steps")})
    if isinstance(built, str):
        assert ar is not None
        details["circuit"] = built
        call, prep_c = with_diffusion(ar.counts(), prep, n), prep
        anc = max(ar.workspace_qubits, n - 2)
        source, oracle_c = "cost model", ar.counts()
    else:
        _, oracle_c, det = built
        details["circuit"] = det
        call, prep_c = with_diffusion(oracle_c, prep, n), prep
        anc = max(det["qubits"] - n, n - 2)
        source = "circuit"
        if ar is not None:
            m = arithmetic_model(problem)
            tof_same, _, ws_same = m.toffolis(det["word_bits"], det["fraction_bits"], n)
            details["model_vs_circuit"] = {
                "circuit_toffolis": oracle_c.toffolis, "circuit_qubits": det["qubits"],
                "model_toffolis_at_circuit_width": tof_same, "model_qubits_at_circuit_width": n + ws_same,
                "circuit_over_model_toffolis": oracle_c.toffolis / tof_same if tof_same else math.inf,
                "model_toffolis_at_model_width": ar.toffolis, "model_word_bits": ar.word_bits,
                "circuit_word_bits": det["word_bits"]}
    inc = {"depth": float(call.depth), "rotation": float(call.rotation_depth), "t": float(call.t_depth),
           "toffoli": float(call.toffoli_depth)}
    return _finish("arithmetic", source, {"index": n, "value": 0, "ancilla": anc, "total": n + anc}, call,
                   oracle_c, prep_c, inc, calls, model, precision, details)


def estimate_resources(problem: Problem | str, oracle: str | Sequence[str] | None = None, *,
                       precision: float | None = None, model: FaultTolerantModel | None = None,
                       calls: Mapping[str, Any] | Any | None = None, classical: Mapping[str, Any] | float | None = None,
                       seeds: int = 100, exact_table: bool = True, max_table_qubits: int = MAX_TABLE_QUBITS,
                       best_two: Sequence[Sequence[int]] | None = None, reference: Sequence[float] | None = None,
                       max_classical_seconds: float = 60.0, estimator: str | Sequence[str] = "builtin",
                       estimator_params: Mapping[str, Mapping[str, Any]] | None = None,
                       max_circuit_toffolis: float = 1e5) -> ResourceEstimate:
    """Logical resources of Method IV on ``problem`` per oracle family, per call and per run, and the wall time.

    ``problem``: a :class:`~qtraj.problems.base.Problem` or a preset name. ``oracle``: a family
    (``table``, ``separable``, ``arithmetic``) or several (default all three). ``precision``:
    the synthesis error per arbitrary rotation (default: the model's synthesis budget over the
    run's rotations). ``model``: the :class:`~qtraj.quantum.ft_model.FaultTolerantModel`
    (default: the literature values). ``calls``: Dürr–Høyer statistics (a
    :class:`~qtraj.quantum.statistics.DHStatistics` or a mapping with ``mean_calls_to_find``,
    ``mean_calls_spent``, ``mean_rounds``; default: the rank model with ``seeds`` seeds).
    ``classical``: the classical exhaustive time in seconds, or a
    :func:`~qtraj.estimation.classical_time.measure_classical` dict (default: measured now). ``exact_table=False`` counts the
    table oracle generically (fast; an upper bound). ``best_two`` / ``reference``: the digits of
    the grid's best two states, or the best state's values, for the arithmetic oracle's width
    (default: found, see :func:`~qtraj.estimation.classical_time.best_two`). ``estimator``:
    ``builtin`` (the wall time of ``model``, always reported) and any of ``qsharp``,
    ``qualtran`` (:mod:`qtraj.estimation.estimators`: the same run counts through the Azure
    Quantum Resource Estimator or Qualtran's Gidney–Fowler model, in each family's
    ``external``); ``estimator_params``: per external estimator its parameters (default its
    own defaults). The arithmetic oracle is **counted from its circuit** (the family's
    :meth:`~qtraj.problems.base.Problem.reversible_cost` built into the threshold oracle and
    transpiled as the export writes it: ``source: "circuit"``, the counts in
    ``details["circuit"]`` and the model beside them in ``details["model_vs_circuit"]``)
    wherever it builds and the model prices it at no more than ``max_circuit_toffolis``
    Toffolis; beyond, or where the family builds none, the model (``source: "cost model"``).
    """
    from ..problems.registry import get_problem

    if isinstance(problem, str):
        problem = get_problem(problem)
    if not isinstance(problem, Problem):
        raise TypeError(f"problem: expected a qtraj Problem or a preset name, got {type(problem).__name__}")
    fams = _check_families(oracle)
    ests = _check_estimators(estimator)
    if precision is not None:
        precision = check_float("precision", precision, minimum=0.0, maximum=1.0, open_minimum=True)
    model = FaultTolerantModel() if model is None else model
    if not isinstance(model, FaultTolerantModel):
        raise TypeError(f"model: expected a FaultTolerantModel, got {type(model).__name__}")
    seeds = check_int("seeds", seeds, 1)
    max_circuit_toffolis = check_float("max_circuit_toffolis", max_circuit_toffolis, minimum=0.0)
    layout = ProductLayout(problem.space)
    cl: dict[str, Any]
    if classical is None:
        cl = measure_classical(problem, max_seconds=max_classical_seconds)
    elif isinstance(classical, Mapping):
        cl = dict(classical)
    else:
        t = check_float("classical", classical, minimum=0.0, open_minimum=True)
        cl = {"time_s": t, "measured": True, "method": "given", "states_per_s": problem.space.size / t, "N": problem.space.size}
    dh = _calls(problem, calls, seeds)
    out: dict[str, OracleEstimate] = {}
    for fam in fams:
        if fam == "arithmetic":
            out[fam] = _arith_estimate(problem, dh, model, precision, cl, best_two, reference, max_circuit_toffolis)
        else:
            out[fam] = _circuit_estimate(problem, fam, dh, model, precision, cl, exact_table, max_table_qubits)
    for fam, o in list(out.items()):
        if o.available and ests:
            out[fam] = replace(o, external=_external(o, ests, model, estimator_params or {}))
    notes = [TABLE_NOTE] if "table" in fams else []
    classical_json = {k: v for k, v in cl.items() if k != "result"}
    return ResourceEstimate(problem=problem.name, N=int(problem.space.size), levels=tuple(problem.space.levels),
                            index_qubits=layout.num_qubits, calls=dh, classical=classical_json, model=model.to_dict(),
                            oracles=out, notes=tuple(notes))
