"""What a quantum search costs end to end, beside the classical search it competes with.

This package sits above :mod:`qtraj.classical` and :mod:`qtraj.quantum` in the data flow: it
times qtraj's classical searches and prices the quantum runs with the gate counts of
:mod:`qtraj.quantum.counts` and the fault-tolerant model of :mod:`qtraj.quantum.ft_model`.

* :mod:`.estimate`: :func:`estimate_resources` (per oracle family, per call and per run, and
  the wall time), :func:`arithmetic_oracle`;
* :mod:`.report`: :class:`ResourceEstimate`, :class:`OracleEstimate` (what it answers, and the
  lines ``qtraj resources`` prints);
* :mod:`.classical_time`: :func:`measure_classical` (Method I timed, or extrapolated) and the
  grid's best two states;
* :mod:`.scan`: :func:`cost_against_n` and :func:`crossover`, over a problem factory.
"""

from .classical_time import measure_classical
from .estimate import ORACLE_FAMILIES, arithmetic_oracle, estimate_resources
from .report import TABLE_NOTE, OracleEstimate, ResourceEstimate
from .scan import ProblemFactory, ScanPoint, cost_against_n, crossover

__all__ = [
    "estimate_resources", "arithmetic_oracle", "ORACLE_FAMILIES", "ResourceEstimate", "OracleEstimate", "TABLE_NOTE",
    "measure_classical", "cost_against_n", "crossover", "ScanPoint", "ProblemFactory",
]
