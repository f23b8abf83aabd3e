r"""The same logical counts through three fault-tolerant estimators: qtraj's own, Azure's and Qualtran's.

:func:`physical_estimate` turns one :class:`LogicalCounts` (logical qubits, CCZ/Toffolis,
explicit T gates, arbitrary rotations and their depth, the non-Clifford and logical depth)
into a wall time, physical qubits, a code distance and a number of magic-state factories
with one of :data:`ESTIMATORS`:

``builtin``
    :class:`~qtraj.quantum.ft_model.FaultTolerantModel` (Gidney & Fowler 2019 CCZ factories,
    ``factories`` of them, 5.5 d cycles per CCZ; the largest of the factory-, reaction- and
    depth-limited times; rotations synthesized at qtraj's ``t_per_rotation``).
``qsharp``
    the Azure Quantum Resource Estimator, run locally through the ``qdk`` package
    (``qdk.estimator.LogicalCounts(...).estimate(params)``; the ``qsharp`` package is its
    deprecated name): PSSPC layout (``2Q + sqrt(8Q) + 1`` logical qubits), 15-to-1 T
    factories (a CCZ is 4 T states), as many factories as keep pace with the logical depth
    (each CCZ 3 logical cycles), rotations synthesized by the estimator from its own budget
    share. Default parameters ``qubit_gate_ns_e3`` (p = 1e-3, logical cycle ``(4 x 50 + 2 x
    100) ns x d``, ``P_L = 0.03 (p / 0.01)^((d+1)/2)``), error budget 1e-3 split in three.
``qualtran``
    Qualtran's Gidney–Fowler model (``qualtran.surface_code``:
    ``get_ccz2t_costs_from_grid_search``: ``CCZ2TFactory`` level-1/level-2 distances and the
    ``SimpleDataBlock`` distance chosen for the least qubit-hours within the budget, as in
    Gidney & Fowler's spreadsheet; routing overhead 0.5; ``P_L = 0.1 (100 p)^((d+1)/2)``;
    error budget 1e-2; p = 1e-3; 1 us cycles): the duration is the factory's ``5.5 x
    max(2 l1 + 1, l2)`` cycles per CCZ, rotations counted as 11 T each unless given as T.

:func:`aligned_params` gives each external estimator qtraj's physical assumptions (error
budget, cycle time, logical-error prefactor, physical qubits per tile, factories), so that
what is left of a difference is the estimators' own modelling (docs/estimators.md).
Both externals are the optional extra ``estimators`` (``pip install 'qtraj[estimators]'``);
without it they raise ``ImportError`` naming the extra.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

from ..quantum.ft_model import T_PER_TOFFOLI, FaultTolerantModel

__all__ = ["ESTIMATORS", "LogicalCounts", "PhysicalEstimate", "physical_estimate", "aligned_params", "side_by_side"]

#: the estimators :func:`physical_estimate` runs
ESTIMATORS = ("builtin", "qsharp", "qualtran")


@dataclass(frozen=True)
class LogicalCounts:
    """What a run needs logically: the one input every estimator gets.

    ``toffolis``: CCZ/Toffoli gates (one CCZ state each); ``t_count``: explicit T gates
    (odd multiples of ``pi/4``; neither the Toffolis' nor the rotations'); ``rotations``:
    arbitrary-angle rotations, ``rotation_depth`` of them in sequence; ``t_per_rotation``: T
    gates per rotation at qtraj's synthesis precision (builtin; the externals synthesize
    themselves); ``nonclifford_depth``, ``depth``: the builtin model's critical paths (the
    externals derive their own).
    """

    logical_qubits: int
    toffolis: float
    t_count: float = 0.0
    rotations: float = 0.0
    rotation_depth: float = 0.0
    t_per_rotation: float = 0.0
    nonclifford_depth: float | None = None
    depth: float | None = None

    @classmethod
    def from_run(cls, oracle: Any, key: str = "spent") -> LogicalCounts:
        """The counts of an :class:`~qtraj.estimation.report.OracleEstimate`'s run (``key``: ``spent`` or ``to_find``)."""
        r = oracle.per_run[key]
        return cls(logical_qubits=int(oracle.qubits["total"]), toffolis=float(r["toffolis"]), t_count=float(r["rz_t"]),
                   rotations=float(r["rz_arbitrary"]), rotation_depth=float(r["rotation_depth"]),
                   t_per_rotation=float(oracle.t_per_rotation or 0.0), nonclifford_depth=float(r["nonclifford_depth"]),
                   depth=float(r["depth"]))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class PhysicalEstimate:
    """One estimator's answer: ``wall_time_s``, ``physical_qubits``, ``code_distance``, ``factories``
    (magic-state factories in parallel), ``seconds`` (the estimator's own run time here), the
    ``assumptions`` it used and its ``raw`` output's main fields."""

    estimator: str
    wall_time_s: float
    physical_qubits: int
    code_distance: int
    factories: int
    seconds: float
    assumptions: dict[str, Any] = field(default_factory=dict)
    raw: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _need(module: str, what: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise ImportError(f"estimator {what!r} needs {module.split('.')[0]} (pip install 'qtraj[estimators]'): {exc}") from None


def aligned_params(estimator: str, model: FaultTolerantModel | None = None) -> dict[str, Any]:
    """The external ``estimator``'s parameters that carry qtraj's :class:`FaultTolerantModel` assumptions.

    ``qsharp``: the error budget, ``P_L = A (p / p_th)^((d+1)/2)`` with qtraj's ``A`` and
    threshold, a logical cycle of ``d`` code cycles of ``cycle_time_s``, ``2 x 2 (d+1)^2``
    physical qubits per logical qubit (qtraj's two tiles), at most ``factories`` T factories.
    ``qualtran``: the error budget, the physical error rate, the cycle time, the factories.
    """
    m = FaultTolerantModel() if model is None else model
    if estimator == "qsharp":
        per_tile = f"2 * (codeDistance + 1) * (codeDistance + 1) * {m.tiles_per_logical_qubit:g}"
        return {"errorBudget": m.error_budget,
                "qubitParams": {"name": "qubit_gate_ns_e3", "oneQubitGateErrorRate": m.physical_error_rate,
                                "twoQubitGateErrorRate": m.physical_error_rate, "tGateErrorRate": m.physical_error_rate,
                                "oneQubitMeasurementErrorRate": m.physical_error_rate, "idleErrorRate": m.physical_error_rate},
                "qecScheme": {"name": "surface_code", "errorCorrectionThreshold": m.threshold_error_rate,
                              "crossingPrefactor": m.logical_error_prefactor,
                              "logicalCycleTime": f"{m.cycle_time_s * 1e9:g} * codeDistance",
                              "physicalQubitsPerLogicalQubit": per_tile},
                "constraints": {"maxTFactories": m.factories}}
    if estimator == "qualtran":
        return {"phys_err": m.physical_error_rate, "error_budget": m.error_budget, "cycle_time_us": m.cycle_time_s * 1e6,
                "n_factories": m.factories}
    raise ValueError(f"estimator: expected 'qsharp' or 'qualtran' for aligned parameters, got {estimator!r}")


def _builtin(c: LogicalCounts, model: FaultTolerantModel | None) -> PhysicalEstimate:
    m = FaultTolerantModel() if model is None else model
    t0 = time.perf_counter()
    t_all = c.t_count + c.rotations * c.t_per_rotation
    nc = c.nonclifford_depth if c.nonclifford_depth is not None else c.toffolis + t_all
    depth = c.depth if c.depth is not None else 4 * c.toffolis
    ft = m.run_time(logical_qubits=c.logical_qubits, t_count=t_all, toffolis=c.toffolis, nonclifford_depth=nc,
                    depth=depth)
    dt = time.perf_counter() - t0
    return PhysicalEstimate(
        estimator="builtin", wall_time_s=ft.wall_time_s, physical_qubits=ft.physical_qubits, code_distance=ft.code_distance,
        factories=m.factories, seconds=dt,
        assumptions={"error_budget": m.error_budget, "synthesis_share": m.synthesis_share,
                     "physical_error_rate": m.physical_error_rate, "cycle_time_s": m.cycle_time_s,
                     "logical_error": f"{m.logical_error_prefactor:g} (p / {m.threshold_error_rate:g})^((d+1)/2)",
                     "factory": f"Gidney-Fowler CCZ, {m.factory_cycles_per_d:g} d cycles per CCZ, {m.factory_tiles:g} tiles",
                     "t_per_rotation": c.t_per_rotation, "layout": f"{m.tiles_per_logical_qubit:g} tiles per logical qubit"},
        raw={"limited_by": ft.limited_by, "factory_s": ft.factory_s, "reaction_s": ft.reaction_s,
             "clifford_s": ft.clifford_s, "magic_states": ft.magic_states, "t_per_toffoli": T_PER_TOFFOLI})


def _qsharp(c: LogicalCounts, params: Mapping[str, Any] | None) -> PhysicalEstimate:
    est = _need("qdk.estimator", "qsharp")
    counts = {"numQubits": int(c.logical_qubits), "cczCount": int(round(c.toffolis)), "tCount": int(round(c.t_count)),
              "rotationCount": int(round(c.rotations)), "rotationDepth": int(round(min(c.rotation_depth, c.rotations)))}
    t0 = time.perf_counter()
    r = est.LogicalCounts(counts).estimate(dict(params) if params else None)
    dt = time.perf_counter() - t0
    pc, b, lq = r["physicalCounts"], r["physicalCounts"]["breakdown"], r["logicalQubit"]
    jp = r["jobParams"]
    return PhysicalEstimate(
        estimator="qsharp", wall_time_s=float(pc["runtime"]) * 1e-9, physical_qubits=int(pc["physicalQubits"]),
        code_distance=int(lq["codeDistance"]), factories=int(b["numTfactories"]), seconds=dt,
        assumptions={"error_budget": jp["errorBudget"], "budget_split": r["errorBudget"], "qubit_params": jp["qubitParams"],
                     "qec_scheme": jp["qecScheme"], "t_per_rotation": b["numTsPerRotation"],
                     "factory": " + ".join(r["tfactory"]["unitNamePerRound"]) if r.get("tfactory") else None,
                     "layout": "PSSPC: 2Q + ceil(sqrt(8Q)) + 1 logical qubits; each CCZ 3 logical cycles"},
        raw={"algorithmic_logical_qubits": b["algorithmicLogicalQubits"], "logical_depth": b["logicalDepth"],
             "logical_cycle_ns": lq["logicalCycleTime"], "t_states": b["numTstates"],
             "physical_qubits_factories": b["physicalQubitsForTfactories"],
             "physical_qubits_algorithm": b["physicalQubitsForAlgorithm"],
             "factory_runtime_ns": r["tfactory"]["runtime"] if r.get("tfactory") else None})


def _qualtran(c: LogicalCounts, params: Mapping[str, Any] | None) -> PhysicalEstimate:
    rc = _need("qualtran.resource_counting", "qualtran")
    sc = _need("qualtran.surface_code", "qualtran")
    p = {"phys_err": 1e-3, "error_budget": 1e-2, "cycle_time_us": 1.0, "n_factories": 1, "rotations_as_t": False, **(dict(params) if params else {})}
    t_extra = c.rotations * c.t_per_rotation if p["rotations_as_t"] else 0.0
    gates = rc.GateCounts(toffoli=int(round(c.toffolis)), t=int(round(c.t_count + t_extra)),
                          rotation=0 if p["rotations_as_t"] else int(round(c.rotations)))
    t0 = time.perf_counter()
    # Qualtran's grid search (Gidney & Fowler's spreadsheet): CCZ2T factories of level-1/level-2
    # distances 5..23 / 7..39 and data blocks of distance 7..33, the least qubit-hours within the budget
    cost, factory, block = sc.get_ccz2t_costs_from_grid_search(
        n_logical_gates=gates, n_algo_qubits=int(c.logical_qubits), phys_err=p["phys_err"],
        error_budget=p["error_budget"], cycle_time_us=p["cycle_time_us"],
        factory_iter=tuple(sc.iter_ccz2t_factories(n_factories=int(p["n_factories"]))))
    base = factory.base_factory if hasattr(factory, "base_factory") else factory
    data_d = int(block.data_d)
    cycles_per_ccz = 5.5 * max(2 * base.distillation_l1_d + 1, base.distillation_l2_d)
    dt = time.perf_counter() - t0
    return PhysicalEstimate(
        estimator="qualtran", wall_time_s=float(cost.duration_hr) * 3600.0, physical_qubits=int(cost.footprint),
        code_distance=data_d, factories=int(p["n_factories"]), seconds=dt,
        assumptions={"error_budget": p["error_budget"], "physical_error_rate": p["phys_err"],
                     "cycle_time_us": p["cycle_time_us"], "routing_overhead": block.routing_overhead,
                     "factory": f"CCZ2TFactory(l1 = {base.distillation_l1_d}, l2 = {base.distillation_l2_d}), "
                                f"{cycles_per_ccz:g} cycles per CCZ (grid search, least qubit-hours)",
                     "logical_error": "0.1 (100 p)^((d+1)/2) (QECScheme.make_gidney_fowler)",
                     "t_per_rotation": c.t_per_rotation if p["rotations_as_t"] else 11},
        raw={"failure_prob": float(cost.failure_prob), "qubit_hours": float(cost.qubit_hours)})


def physical_estimate(counts: LogicalCounts, estimator: str = "builtin", *, model: FaultTolerantModel | None = None,
                      params: Mapping[str, Any] | None = None) -> PhysicalEstimate:
    """``counts`` on a fault-tolerant machine by ``estimator`` (:data:`ESTIMATORS`).

    ``model``: qtraj's model (builtin); ``params``: the external estimator's parameters
    (default: its own defaults; :func:`aligned_params` gives qtraj's assumptions).
    """
    if not isinstance(counts, LogicalCounts):
        raise TypeError(f"counts: expected LogicalCounts, got {type(counts).__name__}")
    if estimator == "builtin":
        return _builtin(counts, model)
    if estimator == "qsharp":
        return _qsharp(counts, params)
    if estimator == "qualtran":
        return _qualtran(counts, params)
    raise ValueError(f"estimator: unknown {estimator!r}; expected one of {', '.join(ESTIMATORS)}")


def side_by_side(counts: LogicalCounts, estimators: tuple[str, ...] = ESTIMATORS, *,
                 model: FaultTolerantModel | None = None, aligned: bool = False) -> dict[str, PhysicalEstimate]:
    """Every estimator on the same ``counts`` (each external with its defaults, or ``aligned`` to ``model``)."""
    out = {}
    for e in estimators:
        params = aligned_params(e, model) if aligned and e != "builtin" else None
        out[e] = physical_estimate(counts, e, model=model, params=params)
    return out
