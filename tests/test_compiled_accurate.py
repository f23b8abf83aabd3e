"""The finalists' accurate costs on the compiled path agree with numpy's Chebyshev objects and
scipy's adaptive quadrature (independent references)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from qtraj.problems import get_problem


@pytest.mark.parametrize("preset", ["paper-A", "paper-B", "paper-D", "paper-D3"])
def test_brachistochrone_accurate_cost_matches_the_chebyshev_reference(preset):
    p = get_problem(preset)
    rng = np.random.default_rng(7)
    states = p.space.to_values(p.space.sample(200, rng))
    finite = 0
    for v in states:
        fast = p.accurate_cost(v)
        ref = p.physics.time_of_polynomial(p.path(v))  # numpy Chebyshev objects + Python adaptive quadrature
        assert math.isfinite(fast) == math.isfinite(ref)
        if math.isfinite(ref):
            finite += 1
            assert abs(fast - ref) <= 1e-13 * ref
    assert finite >= 5


def test_brachistochrone_accurate_cost_against_scipy_quad():
    p = get_problem("paper-A")
    v = np.array([1.2, 0.7, 0.35, 0.1])
    path = p.path(v)
    dpath = path.deriv()
    ref, _ = quad(lambda x: math.sqrt((1 + dpath(x) ** 2) / (2 * 9.8 * (2.0 - path(x)))), 0.0, math.pi,
                  epsabs=0, epsrel=1e-13, limit=500)
    assert abs(p.accurate_cost(v) - ref) <= 1e-10 * ref


@pytest.mark.parametrize("preset", ["paper-G", "paper-H", "paper-I"])
def test_isoperimetric_length_matches_numpy_and_scipy(preset):
    p = get_problem(preset)
    rng = np.random.default_rng(11)
    for _ in range(20):
        v = rng.uniform(0.0, 1.0, p.space.ndim)
        fast = p.unscaled_length(v)
        assert abs(fast - p._unscaled_length_numpy(v)) <= 1e-14 * fast
    poly = p.polynomial(v)
    d = poly.deriv()
    ref, _ = quad(lambda t: math.hypot(poly(t), d(t)), math.pi / 2, math.pi, epsabs=0, epsrel=1e-13, limit=500)
    assert abs(p.unscaled_length(v) - ref) <= 1e-12 * ref
