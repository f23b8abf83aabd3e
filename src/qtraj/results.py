"""One frozen result type for every search method (classical and quantum).

Modelled on ``scipy.optimize.OptimizeResult``: ``x`` and ``fun`` mean what they
mean there (``fun`` is the *minimized* cost); ``objective`` is the physical
quantity (a time, an area, a final mass), which for maximization problems is
``-fun``.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np


def _jsonable(obj: Any, nonfinite: str = "string") -> Any:
    """Plain JSON types; non-finite floats as ``"inf"``/``"-inf"``/``"nan"`` (round trip with
    :func:`_unfloat`) or, with ``nonfinite="null"``, as ``None``."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v, nonfinite) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v, nonfinite) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist(), nonfinite)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        if np.isfinite(f):
            return f
        if nonfinite == "null":
            return None
        return "inf" if f > 0 else ("-inf" if f < 0 else "nan")
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    return obj


def _unfloat(v: Any) -> Any:
    if v in ("inf", "-inf", "nan"):
        return float(v)
    return v


@dataclass(frozen=True)
class SearchResult:
    """The outcome of a search.

    Attributes
    ----------
    problem, method:
        Names of the problem (preset) and of the method (``exhaustive``, ``random``,
        ``hybrid``, ``dp``, ``durr-hoyer``, ``quantum-random``, ``quantum-hybrid``).
    x:
        Values of the free variables at the best state found, in node order.
    index:
        Index of that state in ``space`` (the final stage's space for hybrid methods).
    fun:
        The minimized cost at ``x`` (accurately re-evaluated; ``+inf`` if infeasible).
    objective, objective_name:
        The physical objective (travel time, area, final mass) and its name.
    nfev:
        Classical cost evaluations spent.
    oracle_calls:
        Grover rotations (applications of the threshold oracle); 0 for classical methods.
    circuits_run, shots:
        Quantum circuits executed and shots taken (0 for classical methods).
    seed:
        The integer seed, when one was given.
    wall_time_s:
        Wall time of the search itself (no set-up, compilation or reporting).
    history:
        Method-specific record: stages of a hybrid method, the threshold history of
        Durr-Hoyer, the top-k list of an exhaustive search.
    info:
        Anything else worth keeping (backend, circuit resources, the space size).
    """

    problem: str
    method: str
    x: tuple[float, ...]
    index: int
    fun: float
    objective: float
    objective_name: str
    nfev: int
    oracle_calls: int = 0
    circuits_run: int = 0
    shots: int = 0
    seed: int | None = None
    wall_time_s: float = 0.0
    success: bool = True
    message: str = ""
    history: tuple[dict, ...] = field(default_factory=tuple)
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", tuple(float(v) for v in self.x))
        object.__setattr__(self, "index", int(self.index))
        object.__setattr__(self, "history", tuple(self.history))

    # scipy-style conveniences
    @property
    def nit(self) -> int:
        return len(self.history)

    def replace(self, **changes: Any) -> SearchResult:
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        return _jsonable(d)

    def to_json(self, **kwargs: Any) -> str:
        return json.dumps(self.to_dict(), **kwargs)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SearchResult:
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise ValueError(f"unknown SearchResult fields: {sorted(unknown)}")
        kw = dict(d)
        kw["x"] = tuple(float(_unfloat(v)) for v in kw["x"])
        kw["fun"] = float(_unfloat(kw["fun"]))
        kw["objective"] = float(_unfloat(kw["objective"]))
        kw["history"] = tuple(kw.get("history", ()))
        return cls(**kw)

    @classmethod
    def from_json(cls, s: str) -> SearchResult:
        return cls.from_dict(json.loads(s))

    def summary(self) -> str:
        """A readable multi-line summary."""
        lines = [
            f"problem     {self.problem}",
            f"method      {self.method}",
            f"x           ({', '.join(f'{v:.6g}' for v in self.x)})",
            f"{self.objective_name:<11} {self.objective:.12g}",
            f"cost evals  {self.nfev:,}",
        ]
        if self.oracle_calls or self.method in ("durr-hoyer", "quantum-random", "quantum-hybrid"):
            lines.append(f"oracle calls {self.oracle_calls:,}  (circuits {self.circuits_run:,}, shots {self.shots:,})")
        if self.seed is not None:
            lines.append(f"seed        {self.seed}")
        lines.append(f"search time {self.wall_time_s:.3f} s")
        for k, v in self.info.items():
            if isinstance(v, (int, float, str)):
                lines.append(f"{k:<11} {v}")
        if self.message:
            lines.append(self.message)
        return "\n".join(lines)
