"""Size guards: the estimated memory and time of building a grid or running a method,
checked before anything is allocated. The one rule for the API and the CLI.

Memory: a request is refused when its estimate exceeds :func:`memory_budget` (half of the
memory available when qtraj starts it, or ``QTRAJ_MAX_MEMORY``: bytes, or a number with
``K``, ``M``, ``G`` or ``T``). Time: methods that walk every state (exhaustive, dp) refuse
when their estimate exceeds their ``max_seconds`` (see each method); sampling methods are
bounded by their sample count, which is capped at ``N``.

Every refusal is a :class:`SizeLimitError`, a ``ValueError`` (the CLI exits with status 2),
with one line naming the parameter, the estimate and the limit.
"""

from __future__ import annotations

import math
import os
from functools import cache
from typing import Any

__all__ = ["SizeLimitError", "CircuitTooLarge", "BYTES_PER_GATE", "check_circuit_size", "MAX_LEVELS", "MAX_LAGRANGE_NODES", "fmt_levels", "fmt_seconds", "memory_budget", "check_memory", "seconds_for", "fmt_bytes", "fmt_count"]


class SizeLimitError(ValueError):
    """A request whose estimated memory or time exceeds the limit (a ``ValueError``)."""


class CircuitTooLarge(SizeLimitError, MemoryError):
    """A circuit whose simulation would not fit in memory (a ``ValueError`` and a ``MemoryError``)."""


#: the most levels one variable may have (a grid's value set; 2^24: 128 MiB of floats, and
#: past every table or circuit any method here can build on it)
MAX_LEVELS = 1 << 24

#: the most free nodes of a global (Lagrange) polynomial path: beyond this the interpolation
#: through equispaced nodes is ill-conditioned (numpy's Chebyshev fit warns from ~59 nodes on)
MAX_LAGRANGE_NODES = 40


#: the smallest ``QTRAJ_MAX_MEMORY`` taken (below it every request is refused: a typo, such as 0.5 meant as GiB)
MIN_MEMORY_BUDGET = 1 << 10

_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}


def _parse_bytes(text: str) -> int:
    t = text.strip().upper().removesuffix("IB").removesuffix("B")
    unit = t[-1:] if t[-1:] in _UNITS and t[-1:] else ""
    num = t[: len(t) - len(unit)] if unit else t
    try:
        value = float(num) * _UNITS[unit]
    except ValueError:
        raise ValueError(f"QTRAJ_MAX_MEMORY: expected bytes such as 8G or 500M, got {text!r}") from None
    if not (math.isfinite(value) and value >= MIN_MEMORY_BUDGET):
        raise ValueError(f"QTRAJ_MAX_MEMORY: expected a size of at least {MIN_MEMORY_BUDGET // 1024} KiB in bytes "
                         f"or with K, M, G or T (such as 8G or 500M), got {text!r}")
    return int(value)


def _available_bytes() -> int:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 8 << 30


@cache
def _budget_at_start() -> int:
    return _available_bytes() // 2


def memory_budget() -> int:
    """Bytes one request may allocate: ``QTRAJ_MAX_MEMORY`` if set, else half of the memory
    available (``MemAvailable``) when qtraj first asked."""
    env = os.environ.get("QTRAJ_MAX_MEMORY")
    return _parse_bytes(env) if env else _budget_at_start()


def fmt_bytes(n: float) -> str:
    for unit, size in (("TiB", 1 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} B"


def fmt_count(n: int) -> str:
    """``16,384`` below 10^12, ``1.07e+14`` above (huge Python ints print short)."""
    return f"{n:,}" if n < 10**12 else f"{n:.3g}" if n < 10**300 else f"about 10^{len(str(n)) - 1}"


def seconds_for(n: int, rate: float) -> float:
    """``n / rate`` for any Python int ``n`` (``inf`` where a float cannot hold it)."""
    try:
        return float(n) / float(rate)
    except OverflowError:
        return math.inf


def check_memory(what: str, nbytes: float, *, hint: str = "") -> None:
    """Refuse (:class:`SizeLimitError`) when ``nbytes`` exceeds :func:`memory_budget`."""
    budget = memory_budget()
    if not nbytes <= budget:  # also refuses NaN / inf estimates
        raise SizeLimitError(f"{what} needs about {fmt_bytes(nbytes)}, over the {fmt_bytes(budget)} allowed "
                             f"(QTRAJ_MAX_MEMORY){'; ' + hint if hint else ''}")


def fmt_levels(levels: Any) -> str:
    """``201 x 201 x 101`` or, for many equal ones, ``201^200``."""
    lv = [int(v) for v in levels]
    if len(lv) > 4 and len(set(lv)) == 1:
        return f"{lv[0]}^{len(lv)}"
    if len(lv) > 8:
        return " x ".join(map(str, lv[:3])) + f" x ... ({len(lv)} variables)"
    return " x ".join(map(str, lv))


def fmt_seconds(t: float) -> str:
    """``about 12 s``, ``about 3.2 h``, ``about 11 days``, ``about 1e+40 years``, ``forever``."""
    if not math.isfinite(t):
        return "longer than the age of the universe"
    for unit, size in (("years", 3.15576e7), ("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if t >= 2 * size:
            return f"about {t / size:.3g} {unit}"
    return f"about {t:.3g} s"


#: what one gate of a circuit costs while qtraj builds, synthesizes and writes it (the Qiskit
#: instruction, its synthesized and transpiled copies, its OpenQASM line): a deliberately
#: round upper estimate, used only to refuse circuits that could never be built
BYTES_PER_GATE = 1000


def check_circuit_size(index_qubits: int, value_bits: int, *, table: bool, statevector: bool = False,
                       limit: int | None = None, hint: str = "") -> None:
    """Refuse, before any cost is tabulated or any gate synthesized, a threshold-oracle circuit
    that cannot be built or simulated.

    ``table``: the oracle is a table oracle, ``4 m 2^n`` gates (a CNOT and an RZ per parity
    and value bit, encode and uncompute; :mod:`qtraj.quantum.oracles`) for ``n`` index and
    ``m`` value qubits, each :data:`BYTES_PER_GATE`. ``statevector``: it is also simulated
    as a statevector of ``n + m`` qubits, 16 bytes an amplitude, against ``limit`` (default
    :func:`memory_budget`). ``value_bits``: the most the quantization may use (a lower
    bound where it is not known before tabulating). Raises :class:`CircuitTooLarge`.
    """
    budget = memory_budget() if limit is None else int(limit)
    nq = int(index_qubits) + int(value_bits)
    tail = f"; {hint}" if hint else ""
    if statevector and 16.0 * 2.0**nq > budget:
        raise CircuitTooLarge(
            f"circuit needs {nq} qubits ({index_qubits} index + {value_bits} value): a statevector of "
            f"{fmt_bytes(16.0 * 2.0**nq)}, over the {fmt_bytes(budget)} allowed (QTRAJ_MAX_MEMORY){tail}")
    if table:
        gates = 4 * int(value_bits) * 2 ** int(index_qubits)
        if gates * BYTES_PER_GATE > budget:
            raise CircuitTooLarge(
                f"a table oracle over {index_qubits} index qubits has about {fmt_count(gates)} gates "
                f"(4 x {value_bits} value bits x 2^{index_qubits}): about {fmt_bytes(gates * BYTES_PER_GATE)} to "
                f"build, over the {fmt_bytes(budget)} allowed (QTRAJ_MAX_MEMORY){tail}")
