"""What a quantum search costs against the size of the grid, and where it overtakes the classical search.

:func:`cost_against_n` prices the classical exhaustive search and the quantum runs of each
oracle family on a problem refined to ``L`` values per variable (``N = L^D``), with
Dürr–Høyer's calls scaled from a reference instance; :func:`crossover` finds the smallest
such grid on which the quantum run is faster. Both take a **problem factory**: a callable
``levels -> Problem`` (for example ``lambda L: get_problem("paper-G", levels=L)``, or any
family built by hand), never a preset name, and the ``reference`` problem the calls (and
the arithmetic oracle's width) were measured on.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..problems.base import Problem
from ..quantum.counts import (
    ArithmeticOracle,
    GateCounts,
    arithmetic_model,
    oracle_counts,
    prep_counts,
    run_counts,
    with_diffusion,
)
from ..quantum.ft_model import T_PER_TOFFOLI, FaultTolerantModel, t_per_rotation_fit
from ..quantum.layout import bits_for
from ..quantum.minimum_finding import dh_budget
from .report import TABLE_NOTE

__all__ = ["ScanPoint", "ProblemFactory", "cost_against_n", "crossover"]

#: builds the problem with ``levels`` values per variable
ProblemFactory = Callable[[int], Problem]


@dataclass(frozen=True)
class ScanPoint:
    """One grid size of :func:`cost_against_n`: seconds of the classical search and of each quantum run."""

    levels: int
    N: float
    classical_s: float
    quantum_s: dict[str, dict[str, float]]  # family -> {"to_find": s, "spent": s}
    word_bits: int | None = None


def _calls_at(N: float, ref: Mapping[str, Any], N_ref: float) -> dict[str, float]:
    """Dürr–Høyer's calls at ``N`` from a reference instance: to find ``~ sqrt(N)``, spent ``~`` the stopping
    rule (:func:`~qtraj.quantum.minimum_finding.dh_budget`), rounds ``~ log N`` (each scaled by its ratio at the
    reference)."""
    return {"mean_calls_to_find": float(ref["mean_calls_to_find"]) * math.sqrt(N / N_ref),
            "mean_calls_spent": float(ref["mean_calls_spent"]) * dh_budget(N) / dh_budget(int(N_ref)),
            "mean_rounds": float(ref["mean_rounds"]) * math.log(N) / math.log(N_ref)}


def _ft_seconds(model: FaultTolerantModel, qubits: int, call: GateCounts, prep: GateCounts, inc: Mapping[str, float],
                calls: Mapping[str, float]) -> dict[str, float]:
    rounds = calls["mean_rounds"]
    arb = calls["mean_calls_spent"] * call.rz_arbitrary + rounds * prep.rz_arbitrary
    eps = model.synthesis_budget / arb if arb > 0 else 0.5
    t_rot = t_per_rotation_fit(min(eps, 0.5))
    out = {}
    for key in ("to_find", "spent"):
        key_calls = calls["mean_calls_to_find" if key == "to_find" else "mean_calls_spent"]
        r = run_counts(call, prep, key_calls, rounds, inc, t_rot)
        ft = model.run_time(logical_qubits=qubits, t_count=r["t_count"] - T_PER_TOFFOLI * r["toffolis"],
                            toffolis=r["toffolis"], nonclifford_depth=r["nonclifford_depth"], depth=r["depth"])
        out[key] = ft.wall_time_s
    return out


def _check_factory(factory: Any, reference: Any) -> None:
    if not callable(factory) or isinstance(factory, str):
        raise TypeError(f"factory: expected a callable levels -> Problem (e.g. lambda L: get_problem('paper-G', "
                        f"levels=L)), got {type(factory).__name__}")
    if not isinstance(reference, Problem):
        raise TypeError(f"reference: expected the qtraj Problem the calls were measured on, got {type(reference).__name__}")


def cost_against_n(factory: ProblemFactory, levels: Sequence[int], *, reference: Problem, calls_ref: Mapping[str, Any],
                   classical_rate: float, families: Sequence[str] = ("table", "arithmetic"),
                   model: FaultTolerantModel | None = None, arith_ref: Mapping[str, Any] | None = None,
                   max_table_states: float = 1e18) -> list[ScanPoint]:
    """Seconds of classical exhaustive search and of quantum runs on ``factory(L)`` for each ``L`` in ``levels``.

    ``factory``: a callable ``L -> Problem`` with ``L`` values per variable (``N = L^D``);
    ``reference``: the instance ``calls_ref`` (and ``arith_ref``) were measured on (its ``N``
    scales the calls, its arithmetic model prices every grid). Classical: ``N /
    classical_rate`` (a rate measured on this machine). Quantum: the counts of each family at
    that grid (the table oracle generically, up to ``max_table_states``; the separable oracle
    exactly; the arithmetic model at the width ``arith_ref['word_bits'] + 2 log2(L /
    L_ref)``: the gap between the best two states of a smooth minimum shrinks like the
    squared grid step) under ``model``, with Dürr–Høyer's calls scaled from ``calls_ref``.
    ``factory`` is called only for the table and separable families (the arithmetic model
    needs no grid, so it reaches any ``N``).
    """
    _check_factory(factory, reference)
    model = FaultTolerantModel() if model is None else model
    D = reference.space.ndim
    N_ref = float(reference.space.size)
    model_a = arithmetic_model(reference) if "arithmetic" in families and arith_ref is not None else None
    pts = []
    for L in levels:
        L = int(L)
        N = float(L) ** D
        q: dict[str, dict[str, float]] = {}
        wb = None
        calls = _calls_at(N, calls_ref, N_ref)
        for fam in families:
            if fam in ("table", "separable"):
                if fam == "table" and N > max_table_states:
                    continue
                p = factory(L)
                if fam == "separable" and p.separable_terms() is None:
                    continue
                cm = oracle_counts(p, fam, max_table_qubits=0)
                q[fam] = _ft_seconds(model, cm.qubits, cm.iterate(), cm.prep.counts, cm.iterate_increment(), calls)
            elif fam == "arithmetic" and model_a is not None and arith_ref is not None:
                n = D * bits_for(L)
                grow = max(0, math.ceil(2 * math.log2(L / float(arith_ref["levels"]))))
                w = int(arith_ref["word_bits"]) + grow
                f = int(arith_ref["fraction_bits"]) + grow
                wb = w
                tof, _, ws = model_a.toffolis(w, f, n)
                ar = ArithmeticOracle(family=model_a.family, word_bits=w, fraction_bits=f, integer_bits=w - f,
                                      index_qubits=n, workspace_qubits=ws, toffolis=tof, breakdown={}, precision={},
                                      construction="")
                prep_c = prep_counts([L] * D)
                call = with_diffusion(ar.counts(), prep_c, n)
                inc = {"depth": float(call.depth), "rotation": float(call.rotation_depth), "t": float(call.t_depth),
                       "toffoli": float(call.toffoli_depth)}
                q[fam] = _ft_seconds(model, n + max(ws, n - 2), call, prep_c, inc, calls)
        pts.append(ScanPoint(levels=L, N=N, classical_s=N / classical_rate, quantum_s=q, word_bits=wb))
    return pts


def crossover(factory: ProblemFactory, family: str, *, reference: Problem, calls_ref: Mapping[str, Any],
              classical_rate: float, model: FaultTolerantModel | None = None, arith_ref: Mapping[str, Any] | None = None,
              key: str = "spent", max_N: float = 1e80) -> dict[str, Any]:
    """The smallest grid (``N = L^D``) on which the quantum run (``key``: ``spent`` or ``to_find``) of
    ``family`` takes less wall time than the classical exhaustive search, or why there is none.

    ``factory`` and ``reference`` as in :func:`cost_against_n`; the search starts at the
    reference's grid. The table oracle has none by construction
    (:data:`~qtraj.estimation.report.TABLE_NOTE`; and its calls cost ``>= m 2^n >= m N``
    rotations each). For the other families the grid is refined by factors of ``2^(1/2)`` in
    ``L`` up to ``max_N`` and the first crossing bisected on integer ``L``.
    """
    _check_factory(factory, reference)
    if family == "table":
        return {"family": family, "key": key, "N": None,
                "reason": "none: " + TABLE_NOTE + "; besides, each call costs at least m 2^n >= m N rotations, so the "
                          "run's cost grows like N^1.5 against the classical N"}
    D = reference.space.ndim
    L0 = max(2, int(round(reference.space.size ** (1.0 / D))))

    def faster(L: int) -> tuple[bool, ScanPoint]:
        pt = cost_against_n(factory, [L], reference=reference, calls_ref=calls_ref, classical_rate=classical_rate,
                            families=(family,), model=model, arith_ref=arith_ref)[0]
        qs = pt.quantum_s.get(family)
        return (qs is not None and qs[key] < pt.classical_s), pt

    Lmax = max_N ** (1.0 / D)
    prev = L0
    ok, pt = faster(L0)
    if ok:
        return {"family": family, "key": key, "N": pt.N, "levels": L0, "quantum_s": pt.quantum_s[family][key],
                "classical_s": pt.classical_s, "reason": "already faster at the preset's grid"}
    k = 1
    while True:
        L = int(math.ceil(L0 * 2 ** (k / 2)))
        if L > Lmax:
            return {"family": family, "key": key, "N": None,
                    "reason": f"none up to N = {max_N:.0e}: the quantum run stays slower on every grid up to there"}
        ok, pt = faster(L)
        if ok:
            break
        prev, k = L, k + 1
    lo, hi = prev, L
    best = pt
    while hi - lo > 1 and hi > 1.02 * lo:
        mid = (lo + hi) // 2
        ok_m, pt_m = faster(mid)
        if ok_m:
            hi, best = mid, pt_m
        else:
            lo = mid
    return {"family": family, "key": key, "N": best.N, "levels": best.levels, "quantum_s": best.quantum_s[family][key],
            "classical_s": best.classical_s,
            "reason": "the quantum run's sqrt(N) polylog(N) wall time falls below the classical N / rate"}
