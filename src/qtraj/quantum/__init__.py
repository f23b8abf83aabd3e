"""The quantum half: gate-level circuits and Dürr–Høyer minimum finding (Methods IV-VI).

In the order data flows:

* :mod:`.layout`: index registers over the states (product or packed) and their bit order;
* :mod:`.encoding`: quantized costs (:func:`problem_cost`: table or separable);
* :mod:`.oracles`: the threshold oracle (phase flip where cost < y);
* :mod:`.arithmetic`, :mod:`.arithmetic_aer`: the arithmetic threshold oracle from a family's
  reversible cost circuit (no table), and its runs on Aer (statevector or matrix product state);
* :mod:`.grover`: state preparation, diffusion, the Grover iterate, search circuits, resources;
* :mod:`.samplers`: what measures ``A G_y^r |0>``: Aer, any Qiskit backend or sampler, the
  exact ideal statistics, the rank model;
* :mod:`.minimum_finding`: Dürr–Høyer (Methods IV-VI);
* :mod:`.statistics`: many seeds on one instance;
* :mod:`.qasm`: OpenQASM 2/3 (and qpy) export with a JSON layout;
* :mod:`.amplification`: qiskit-algorithms interop (``AmplificationProblem``, marking oracles);
* :mod:`.decode`: measured counts from any stack -> states, node values, costs;
* :mod:`.counts`, :mod:`.ft_model`: gate counts of the oracles without building them, and what a
  circuit costs on a fault-tolerant machine (the estimate itself is :mod:`qtraj.estimation`).
"""

from .amplification import amplification_problem, grover_iterations, marking_cost, marking_oracle
from .arithmetic import (
    ArithmeticIterateGate,
    ArithmeticOracleGate,
    arithmetic_iterate,
    arithmetic_oracle,
)
from .arithmetic_aer import ArithmeticAerBackend
from .constants import DEFAULT_LAMBDA, DEFAULT_MAX_VALUE_BITS
from .counts import GateCounts
from .decode import Decoded, decode_counts
from .encoding import QuantizedCost, problem_cost, separable_cost, table_cost
from .ft_model import FaultTolerantModel, FTTime
from .grover import (
    BASIS_GATES,
    DiffusionGate,
    GroverIterateGate,
    Resources,
    diffusion,
    grover_iterate,
    resources,
    search_circuit,
    state_preparation,
)
from .layout import IndexLayout, PackedLayout, ProductLayout
from .minimum_finding import (
    AUTO_AER_QUBITS,
    Comparison,
    DHRun,
    RankComparison,
    SearchSetup,
    dh_budget,
    durr_hoyer,
    prepare_search,
    quantum_hybrid,
    quantum_random,
    run_durr_hoyer,
)
from .options import QuantumOptions
from .oracles import (
    ThresholdOracleGate,
    encoder,
    phase_encoding,
    threshold_oracle,
    walsh_coefficients,
)
from .qasm import (
    DIALECTS,
    REFERENCE,
    THRESHOLD_RULE,
    bind_threshold,
    build_part,
    export,
    export_qpy,
    export_reference,
    layout_record,
    load_qasm,
    load_qpy,
    to_qasm,
)
from .samplers import AerBackend, IdealBackend, QiskitBackend, QuantumBackend, RankBackend
from .statistics import DHStatistics, calls_summary, dh_statistics, rank_model_statistics

__all__ = [
    "QuantizedCost", "problem_cost", "separable_cost", "table_cost", "BASIS_GATES", "Resources",
    "diffusion", "grover_iterate", "resources", "search_circuit", "state_preparation",
    "IndexLayout", "PackedLayout", "ProductLayout", "encoder", "phase_encoding",
    "threshold_oracle", "walsh_coefficients", "ThresholdOracleGate", "DiffusionGate", "GroverIterateGate",
    "AUTO_AER_QUBITS", "Comparison", "DHRun", "RankComparison", "SearchSetup", "dh_budget", "durr_hoyer",
    "prepare_search", "quantum_hybrid", "quantum_random", "run_durr_hoyer",
    "REFERENCE", "build_part", "export", "export_reference", "layout_record", "load_qasm", "to_qasm",
    "DIALECTS", "THRESHOLD_RULE", "bind_threshold", "export_qpy", "load_qpy", "Decoded", "decode_counts",
    "AerBackend", "IdealBackend", "QiskitBackend", "QuantumBackend", "RankBackend",
    "DHStatistics", "calls_summary", "dh_statistics", "rank_model_statistics",
    "GateCounts", "FaultTolerantModel", "FTTime",
    "amplification_problem", "grover_iterations", "marking_cost", "marking_oracle",
    "DEFAULT_LAMBDA", "DEFAULT_MAX_VALUE_BITS",
    "ArithmeticOracleGate", "ArithmeticIterateGate", "arithmetic_oracle", "arithmetic_iterate", "ArithmeticAerBackend",
    "QuantumOptions",
]
