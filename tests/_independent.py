"""Independent reference computations for the tests (scipy only, no qtraj numerics)."""

import math
import warnings

import numpy as np
from scipy.integrate import IntegrationWarning, quad
from scipy.interpolate import BarycentricInterpolator

G = 9.8


def scipy_time(coeffs, x1=math.pi, y0=2.0, g=G):
    """Travel time of y = sum c_j x^j by QUADPACK's algebraic-singularity rule (QAWS).

    f = x^(-1/2) sqrt((1 + y'^2) / (2 g q(x))), q(x) = (y0 - y(x)) / x = -sum_{j>=1} c_j x^(j-1);
    +inf when the path does not stay below the start height (checked on a dense grid).
    """
    c = np.asarray(coeffs, dtype=float)
    q = np.polynomial.Polynomial(-c[1:])
    if q(np.linspace(0, x1, 20001)).min() <= 0:
        return math.inf
    dy = np.polynomial.Polynomial(c).deriv()

    bad = []

    def gfun(x):
        qx = q(x)
        if qx <= 0:  # regains the start height between the grid points
            bad.append(x)
            return 0.0
        return math.sqrt((1 + dy(x) ** 2) / (2 * g * qx))

    with warnings.catch_warnings():
        # nearly singular paths (far from any optimum) may not reach 1e-12; fine for brute force
        warnings.simplefilter("ignore", IntegrationWarning)
        val = quad(gfun, 0.0, x1, weight="alg", wvar=(-0.5, 0.0), epsabs=0, epsrel=1e-12, limit=500)[0]
    return math.inf if bad else val


def lagrange_coeffs(xn, yn):
    """Monomial coefficients of the Lagrange interpolant, via scipy's barycentric derivatives at 0."""
    b = BarycentricInterpolator(xn, yn)
    d = b.derivatives(0.0)
    return np.array([d[j] / math.factorial(j) for j in range(len(xn))])


def coefficient_space_coeffs(b):
    """Relations (6.8) of the paper, degree 5: a_0..a_5 from b_2..b_5."""
    b2, b3, b4, b5 = b
    pi = math.pi
    a5 = 64 * b5 / pi**5
    a4 = 32 * (b4 - 5 * b5) / pi**4
    a3 = 16 * (b3 - 4 * b4 + 10 * b5) / pi**3
    a2 = 8 * (b2 - 3 * b3 + 6 * b4 - 10 * b5) / pi**2
    a1 = -2 / pi - a2 * pi - a3 * pi**2 - a4 * pi**3 - a5 * pi**4
    return [2.0, a1, a2, a3, a4, a5]
