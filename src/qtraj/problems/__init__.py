"""Problem families and the registry of the paper's presets."""

from . import (
    isoperimetric,  # noqa: E402,F401  (registers paper-G, paper-H, paper-I)
    moon,  # noqa: E402,F401  (registers paper-moon, paper-moon-switch)
)
from .base import PaperRecord, Problem, Term
from .brachistochrone import (
    Brachistochrone,
    Cycloid,
    PiecewiseLinearBrachistochrone,
    PolynomialBrachistochrone,
    coefficient_family,
    lagrange_family,
)
from .registry import PRESETS, Preset, get_problem, list_presets, register

__all__ = [
    "PaperRecord", "Problem", "Term", "Brachistochrone", "Cycloid",
    "PiecewiseLinearBrachistochrone", "PolynomialBrachistochrone", "coefficient_family",
    "lagrange_family", "PRESETS", "Preset", "get_problem", "list_presets", "register",
]
