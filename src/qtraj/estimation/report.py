"""What :func:`~qtraj.estimation.estimate_resources` answers: per oracle family, per call and per run, and the lines it prints."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

__all__ = ["TABLE_NOTE", "OracleEstimate", "ResourceEstimate"]

#: what the table oracle costs before its first gate
TABLE_NOTE = ("the table oracle needs the cost of every one of the N states, evaluated classically, before its first "
              "gate can be compiled: that is the classical exhaustive search itself, so a quantum run with it can never "
              "finish before the classical search does")


@dataclass(frozen=True)
class OracleEstimate:
    """One oracle family's resources for a problem (``available: False`` with ``reason`` where it has none).

    ``per_call``: one Grover iterate (the oracle, then the diffusion); ``oracle``: the oracle
    alone; ``per_run``: ``{"to_find": ..., "spent": ...}`` for the mean calls to find the
    minimum and the stopping rule's spend; ``wall_time``: the fault-tolerant model's time of
    each (:class:`~qtraj.quantum.ft_model.FTTime` as a dict). ``precision``: the per-rotation
    synthesis error ``eps``; ``t_per_rotation``: T gates per arbitrary rotation at ``eps``.
    """

    family: str
    available: bool
    reason: str | None = None
    source: str | None = None
    qubits: dict[str, int] = field(default_factory=dict)
    per_call: dict[str, float] = field(default_factory=dict)
    oracle: dict[str, float] = field(default_factory=dict)
    per_run: dict[str, dict[str, float]] = field(default_factory=dict)
    precision: float | None = None
    t_per_rotation: float | None = None
    wall_time: dict[str, dict[str, Any]] = field(default_factory=dict)
    classical_first_s: float | None = None
    details: dict[str, Any] = field(default_factory=dict)
    #: other fault-tolerant estimators on the same run counts: estimator -> {"to_find": ..., "spent": ...}
    #: (:class:`~qtraj.estimation.estimators.PhysicalEstimate` as dicts, or ``{"error": ...}``)
    external: dict[str, dict[str, Any]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class ResourceEstimate:
    """:func:`estimate_resources`'s answer: per oracle family, per call and per run, beside the classical time."""

    problem: str
    N: int
    levels: tuple[int, ...]
    index_qubits: int
    calls: dict[str, Any]
    classical: dict[str, Any]
    model: dict[str, Any]
    oracles: dict[str, OracleEstimate]
    notes: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """One JSON-ready dict (``qtraj resources PRESET --json`` prints it)."""
        return {"problem": self.problem, "N": self.N, "levels": list(self.levels), "index_qubits": self.index_qubits,
                "calls": dict(self.calls), "classical": dict(self.classical), "ft_model": dict(self.model),
                "oracles": {k: v.to_dict() for k, v in self.oracles.items()}, "notes": list(self.notes)}

    def lines(self) -> list[str]:
        """A readable summary (what ``qtraj resources PRESET`` prints)."""
        c = self.calls
        out = [f"{self.problem}: N = {self.N:,} states ({' x '.join(map(str, self.levels))}), "
               f"{self.index_qubits} index qubits",
               f"  Dürr–Høyer: {c['mean_calls_to_find']:,.0f} oracle calls to find the minimum, "
               f"{c['mean_calls_spent']:,.0f} spent by the stopping rule, {c['mean_rounds']:,.0f} rounds ({c['source']})",
               f"  classical exhaustive: {_fmt_s(self.classical['time_s'])} ({self.classical['method']})"]
        for name, o in self.oracles.items():
            if not o.available:
                out.append(f"  {name:<10} n/a: {o.reason}")
                continue
            pc, run = o.per_call, o.per_run["spent"]
            wt = o.wall_time["spent"]
            out.append(f"  {name:<10} {o.qubits['total']} logical qubits; per call {pc['cx']:.3g} CNOTs, "
                       f"{pc['rz_arbitrary']:.3g} rotations, {pc['toffolis']:.3g} Toffolis, T {pc['t_count']:.3g}, "
                       f"depth {pc['depth']:.3g}; per run (spent) T {run['t_count']:.3g}; "
                       f"wall time {_fmt_s(wt['wall_time_s'])} (d = {wt['code_distance']}, "
                       f"{wt['physical_qubits']:.3g} physical qubits, {wt['limited_by']}-limited)")
            circ = o.details.get("circuit")
            if isinstance(circ, dict):
                mv = o.details.get("model_vs_circuit")
                out.append(f"  {'':<10} counted from the circuit ({circ['word_bits']}-bit words): {circ['qubits']} qubits, "
                           f"{circ['ccx']:,} CCX, {circ['cx']:,} CX, {circ['cz']} CZ, {circ['x']:,} X, depth "
                           f"{circ['depth']:,}, T {circ['t_count_as_written']:,} as written ({circ['t_per_ccx']} per CCX)"
                           + (f"; the model at that width: {mv['model_toffolis_at_circuit_width']:,} Toffolis "
                              f"(circuit / model {mv['circuit_over_model_toffolis']:.3g})" if mv else ""))
            for est, runs in o.external.items():
                e = runs["spent"]
                if "error" in e:
                    out.append(f"  {'':<10} {est}: n/a: {e['error']}")
                    continue
                out.append(f"  {'':<10} {est}: wall time {_fmt_s(e['wall_time_s'])} (d = {e['code_distance']}, "
                           f"{e['physical_qubits']:.3g} physical qubits, {e['factories']} factories)")
        out += [f"  note: {n}" for n in self.notes]
        return out


def _fmt_s(s: float) -> str:
    if not math.isfinite(s):
        return str(s)
    if s < 1e-3:
        return f"{s * 1e6:.3g} us"
    if s < 120:
        return f"{s:.3g} s"
    if s < 3 * 86400:
        return f"{s / 3600:.3g} h"
    return f"{s / 3.15576e7:.3g} years"
