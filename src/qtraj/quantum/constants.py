"""Defaults shared by the quantum methods, the export, the estimates and the command line (one place).

* :data:`DEFAULT_LAMBDA`: Dürr–Høyer's growth factor ``lambda`` of the number of rotations
  after a round without improvement (Bulger, Baritompa, Wood 2003; the paper's Algorithm 2);
  Boyer, Brassard, Høyer, Tapp (1998) use ``8/7``.
* :data:`DEFAULT_MAX_VALUE_BITS`: the most value-register qubits an *automatic* resolution
  aims at (:func:`~qtraj.quantum.encoding.table_cost`: coarser steps, saturating the
  costliest states, beyond it). A given ``resolution`` is never capped.
"""

#: Dürr–Høyer's growth factor lambda (> 1)
DEFAULT_LAMBDA = 1.34

#: the most value qubits of the automatic resolution
DEFAULT_MAX_VALUE_BITS = 7

__all__ = ["DEFAULT_LAMBDA", "DEFAULT_MAX_VALUE_BITS"]
