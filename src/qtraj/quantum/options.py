"""One record of the options the quantum methods share (Methods IV-VI).

:func:`~qtraj.quantum.durr_hoyer`, :func:`~qtraj.quantum.quantum_random` and
:func:`~qtraj.quantum.quantum_hybrid` accept these options as keywords (the documented API)
or as one :class:`QuantumOptions` (``options=``); internally they pass the record on, so a
new option is added here once instead of to every call between the methods.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from .constants import DEFAULT_LAMBDA, DEFAULT_MAX_VALUE_BITS

__all__ = ["QuantumOptions", "ORACLES", "AER_METHOD_CHOICES"]

#: oracle compilations: ``table`` (any cost, gates grow with N), ``separable`` (sums of terms
#: over neighbouring nodes), ``arithmetic`` (the cost computed reversibly by the family's
#: circuit, no table; capability ``"arithmetic"``), ``auto`` (separable when the problem is, else table)
ORACLES = ("table", "separable", "arithmetic", "auto")

#: Aer simulation methods of the arithmetic oracle (``None``: automatic)
AER_METHOD_CHOICES = ("statevector", "matrix_product_state")


@dataclass(frozen=True)
class QuantumOptions:
    """What the quantum methods share (see :func:`~qtraj.quantum.durr_hoyer` for each).

    ``backend``: ``aer``, ``ideal``, ``generic``, ``auto``, a fake device name, a Qiskit
    ``BackendV2`` or ``BaseSamplerV2``; ``lam``: Dürr–Høyer's growth factor (> 1);
    ``oracle``: one of :data:`ORACLES`; ``resolution`` and ``max_value_bits``: the table and
    separable oracles' quantization; ``max_memory_bytes``: the simulation's memory cap;
    ``noise_model``: an Aer ``NoiseModel``; ``pass_manager``: compiles for a Qiskit backend or
    sampler; ``callback(round, threshold, oracle_calls)``; ``progress``: a progress bar;
    ``device``: ``cpu`` or ``gpu``; ``aer_method``: the arithmetic oracle's Aer method (one of
    :data:`AER_METHOD_CHOICES`, ``None`` automatic); ``arithmetic_options``: keywords for the
    family's ``reversible_cost(...)``.
    """

    backend: Any = "auto"
    lam: float = DEFAULT_LAMBDA
    oracle: str = "auto"
    resolution: float | None = None
    max_value_bits: int = DEFAULT_MAX_VALUE_BITS
    max_memory_bytes: int | None = None
    noise_model: Any = None
    pass_manager: Any = None
    callback: Callable[[int, float, int], object] | None = None
    progress: bool | None = None
    device: str = "cpu"
    aer_method: str | None = None
    arithmetic_options: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        if self.oracle not in ORACLES:
            raise ValueError(f"oracle: expected one of {', '.join(ORACLES)}, got {self.oracle!r}")
        if self.aer_method is not None and self.aer_method not in AER_METHOD_CHOICES:
            raise ValueError(f"aer_method: expected one of {', '.join(AER_METHOD_CHOICES)} (or None: automatic), "
                             f"got {self.aer_method!r}")
        if not self.lam > 1:
            raise ValueError(f"lam: the growth factor must be > 1, got {self.lam}")

    def replace(self, **changes: Any) -> QuantumOptions:
        """A copy with ``changes`` (field names as keywords)."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def build(cls, options: QuantumOptions | None, strategy: str | None = None, **given: Any) -> QuantumOptions:
        """The record for one call: ``options`` (or the defaults) with the keywords in ``given``
        that differ from the defaults applied on top. ``strategy`` is the older name of
        ``oracle`` (both given and different: ``ValueError``). A keyword that contradicts a
        given ``options`` record raises ``TypeError``."""
        if options is not None and not isinstance(options, QuantumOptions):
            raise TypeError(f"options: expected a QuantumOptions, got {type(options).__name__}")
        if strategy is not None:
            oracle = given.get("oracle", "auto")
            if oracle not in ("auto", strategy):
                raise ValueError(f"strategy={strategy!r} and oracle={oracle!r}: strategy is the older name of oracle; give one")
            given["oracle"] = strategy
        defaults = {f.name: f.default for f in dataclasses.fields(cls)}
        unknown = set(given) - set(defaults)
        if unknown:
            raise TypeError(f"unknown quantum option(s) {sorted(unknown)}; accepted: {sorted(defaults)}")
        changes = {k: v for k, v in given.items() if not _same(v, defaults[k])}
        if options is None:
            return cls(**changes)
        clash = {k: v for k, v in changes.items() if not _same(getattr(options, k), v)}
        if clash:
            raise TypeError(f"options: {sorted(clash)} given both in options= and as keywords; give each once")
        return options


def _same(a: Any, b: Any) -> bool:
    if a is b:
        return True
    try:
        return bool(type(a) is type(b) and a == b)
    except Exception:  # arrays, noise models: compare by identity only
        return False
