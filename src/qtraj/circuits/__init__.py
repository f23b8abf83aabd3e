"""Gate-level circuits: state preparation, threshold oracles, diffusion, Grover iterate."""

from .encoding import QuantizedCost, problem_cost, separable_cost, table_cost
from .grover import (
    BASIS_GATES,
    Resources,
    diffusion,
    grover_iterate,
    resources,
    search_circuit,
    state_preparation,
)
from .layout import IndexLayout, PackedLayout, ProductLayout
from .oracles import encoder, phase_encoding, threshold_oracle, walsh_coefficients

__all__ = [
    "QuantizedCost", "problem_cost", "separable_cost", "table_cost", "BASIS_GATES", "Resources",
    "diffusion", "grover_iterate", "resources", "search_circuit", "state_preparation",
    "IndexLayout", "PackedLayout", "ProductLayout", "encoder", "phase_encoding",
    "threshold_oracle", "walsh_coefficients",
]
