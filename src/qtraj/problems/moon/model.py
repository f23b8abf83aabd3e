"""The moon landing problem (paper, Section 6.3): vertical soft landing, maximal final mass.

:class:`MoonLanding` is the :class:`~qtraj.problems.base.Problem`: the paper's grid of
controls ``a2, a3, a4`` (and, with six variables, of switching times ``t1, t2, t3``),
``a1`` and the touchdown time ``tau`` solved per state. The physics and its closed forms
are in :mod:`.physics`, the compiled ``(a1, tau)`` solver in :mod:`._kernels`, the
problem-specific exact searches (capability ``"exact"``, method ``exact``) in
:mod:`.exact`, the figures (capability ``"figures"``) in :mod:`.figures`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TypedDict

import numpy as np
import numpy.typing as npt

from ..._validation import ArgumentTypeError, check_int
from ...result import SearchResult
from ...space import SearchSpace
from ..base import PaperRecord, Problem
from ._kernels import _solve_batch, _solve_rows
from .exact import OPTIONS as _EXACT_OPTIONS
from .exact import exact_search as _exact_search
from .physics import PAPER_SWITCH_TIMES, FloatArray, MoonPhysics, _psi_np

__all__ = ["MoonLanding", "Landing", "Trajectory", "NO_ARITHMETIC"]

#: why the moon landing has no arithmetic oracle (no reversible cost, no cost model)
NO_ARITHMETIC = (
    "the moon landing's cost is the touchdown time tau, the root of a transcendental landing equation "
    "(exp and log1p of the burn) per control interval, found by a bracketed Newton iteration run to "
    "convergence, and its feasibility needs a bisection for interior minima of the height and a choice "
    "among the intervals; a reversible circuit must run a fixed worst-case number of every iteration for "
    "every state, which qtraj's solver does not bound, so no Toffoli count follows from the construction")

IntArray = npt.NDArray[np.int64]

#: names of the search variables: the controls, then (remark 2) the switching times
_CTRL_NAMES = ("a2", "a3", "a4")
_TIME_NAMES = ("t1", "t2", "t3")


class Landing(TypedDict):
    """:meth:`MoonLanding.solve`: per state ``tau``, ``a1``, ``interval`` (1..4, 0: none), ``final_mass``."""

    tau: FloatArray
    a1: FloatArray
    interval: IntArray
    final_mass: FloatArray


class Trajectory(TypedDict):
    """:meth:`MoonLanding.trajectory`: ``t, h, v, m`` sampled to touchdown, and ``tau``, ``a1``."""

    t: FloatArray
    h: FloatArray
    v: FloatArray
    m: FloatArray
    tau: float
    a1: float


class MoonLanding(Problem):
    """The paper's moon landing on a grid of controls (and optionally switching times).

    Variables (index order, variable 0 least significant): ``a2, a3, a4`` and, when
    ``space`` has six variables, ``t1, t2, t3`` (``t4 = switch_times[3]``). With three
    variables the switching times are ``switch_times`` (default the paper's
    ``25, 75, 200, 400``). The cost is ``-m(tau)`` (``+inf`` without a soft landing);
    :attr:`maximize` is True and the objective is the final mass.
    """

    capabilities = frozenset({"exact", "reference", "figures"})
    objective_name = "final mass"
    maximize = True
    exhaustive_rate = 5.0e5  # per-state solves per second on 2 cores (the brute-force batch path)
    parallel_inside = True

    def __init__(
        self,
        name: str,
        space: SearchSpace,
        physics: MoonPhysics | None = None,
        switch_times: Sequence[float] = PAPER_SWITCH_TIMES,
        paper: PaperRecord | None = None,
    ):
        super().__init__(name, space, paper)
        if physics is None:
            physics = MoonPhysics()
        if not isinstance(physics, MoonPhysics):
            raise TypeError(f"physics: expected MoonPhysics, got {type(physics).__name__}")
        self.physics = physics
        if space.ndim not in (3, 6):
            raise ValueError(f"space: expected 3 variables (a2, a3, a4) or 6 (a2, a3, a4, t1, t2, t3), got {space.ndim}")
        try:
            st = tuple(float(t) for t in switch_times)
        except TypeError:
            raise ValueError(f"switch_times: expected 4 numbers t1 < t2 < t3 < t4, got {switch_times!r}") from None
        if len(st) != 4 or not all(math.isfinite(t) for t in st):
            raise ValueError(f"switch_times: expected 4 finite numbers t1 < t2 < t3 < t4, got {switch_times!r}")
        if space.ndim == 3 and not (0 < st[0] < st[1] < st[2] < st[3]):
            raise ValueError(f"switch_times: need 0 < t1 < t2 < t3 < t4, got {st}")
        if not st[3] > 0:
            raise ValueError(f"switch_times: t4 must be positive, got {st[3]}")
        self.switch_times: tuple[float, float, float, float] = (st[0], st[1], st[2], st[3])
        self.free_times = space.ndim == 6
        self._par = physics.params()
        self._ref: dict[str, Any] | None = None

    # ------------------------------------------------------------- plumbing
    def with_space(self, space: SearchSpace, name: str | None = None) -> MoonLanding:
        return MoonLanding(name or self.name, space, self.physics, self.switch_times)

    def _rows(self, values: npt.ArrayLike) -> FloatArray:
        v = np.asarray(values, dtype=float)
        if v.ndim == 1:
            v = v.reshape(1, -1)
        if v.ndim != 2 or v.shape[1] != self.space.ndim:
            raise ValueError(f"values: expected shape (n, {self.space.ndim}), got {np.shape(values)}")
        X = np.empty((v.shape[0], 7))
        X[:, :3] = v[:, :3]
        if self.free_times:
            X[:, 3:6] = v[:, 3:6]
        else:
            X[:, 3:6] = self.switch_times[:3]
        X[:, 6] = self.switch_times[3]
        return X

    def solve(self, values: npt.ArrayLike) -> Landing:
        """Landing of each state: ``tau``, ``a1``, ``interval`` (1..4, 0 if none), ``final_mass``."""
        X = np.ascontiguousarray(self._rows(values))
        n = X.shape[0]
        tau = np.empty(n)
        a1 = np.empty(n)
        interval = np.empty(n, dtype=np.int64)
        if n:
            (_solve_batch if n >= 256 else _solve_rows)(X, self._par, tau, a1, interval)
        with np.errstate(over="ignore"):
            mass = np.where(np.isfinite(tau), self.physics.mass_at_touchdown(np.where(np.isfinite(tau), tau, 0.0)), -np.inf)
        return {"tau": tau, "a1": a1, "interval": interval, "final_mass": mass}

    def cost_values(self, values: npt.ArrayLike) -> FloatArray:
        v = np.asarray(values, dtype=float)
        if v.ndim != 2 or v.shape[1] != self.space.ndim:
            raise ValueError(f"values: expected shape (n, {self.space.ndim}), got {v.shape}")
        return -self.solve(v)["final_mass"]

    def accurate_cost(self, values: npt.ArrayLike) -> float:
        """The batch solve is already converged to ~1e-15 relative in ``tau``; it is reused."""
        return float(self.cost_values(np.asarray(values, dtype=float).reshape(1, -1))[0])

    # ------------------------------------------------------------ reporting
    def reference(self) -> dict[str, Any]:
        if self._ref is None:
            bb = self.physics.bang_bang()
            if bb is None:
                self._ref = {"objective": math.nan, "name": "bang-bang", "switch_time": math.nan, "tau": math.nan, "feasible": False}
            else:
                self._ref = {"objective": bb.final_mass, "name": "bang-bang", "switch_time": bb.switch_time, "tau": bb.tau,
                             "fuel_used": bb.fuel_used, "feasible": True}
        return dict(self._ref)

    def times_of(self, values: npt.ArrayLike) -> tuple[float, float, float, float]:
        """The switching times ``t1, t2, t3, t4`` of one state."""
        X = self._rows(values)
        if X.shape[0] != 1:
            raise ValueError("values: expected one state")
        t1, t2, t3, t4 = (float(t) for t in X[0, 3:7])
        return t1, t2, t3, t4

    def describe(self, values: npt.ArrayLike) -> dict[str, Any]:
        v = np.asarray(values, dtype=float).reshape(1, -1)
        s = self.solve(v)
        tau, a1, J, mass = float(s["tau"][0]), float(s["a1"][0]), int(s["interval"][0]), float(s["final_mass"][0])
        ref = self.reference()
        times = self.times_of(v)
        ctrl = [float(c) for c in v[0, :3]]
        d: dict[str, Any] = {
            "feasible": bool(np.isfinite(tau)),
            "a1": a1,
            "controls": {"a1": a1, "a2": ctrl[0], "a3": ctrl[1], "a4": ctrl[2]},
            "switch_times": list(times),
            "tau": tau,
            "final_mass": mass,
            "fuel_used": self.physics.m0 - mass if np.isfinite(tau) else math.nan,
            "landing_interval": J,
            "unused_controls": [f"a{j}" for j in range(J + 1, 5)] if J else [],
            "reference_final_mass": ref["objective"],
            "reference_tau": ref["tau"],
        }
        if np.isfinite(tau) and ref.get("feasible"):
            d["error_percent"] = 100.0 * (ref["objective"] - mass) / ref["objective"]
            d["mass_gap"] = ref["objective"] - mass
            d["tau_gap"] = tau - ref["tau"]
        else:
            d["error_percent"] = math.inf
        return d

    def report_lines(self, values: npt.ArrayLike) -> list[tuple[str, str]]:
        """What ``qtraj solve`` prints about a state: ``a1``, touchdown, mass, fuel (6 significant digits)."""
        d = self.describe(values)
        if not d["feasible"]:
            return [("touchdown", "none: no soft landing (infeasible state)")]
        lines = [
            ("a1 (solved)", f"{d['a1']:.6g}"),
            ("touchdown", f"tau = {d['tau']:.6g} s, interval {d['landing_interval']}"),
            ("touchdown mass", f"{d['final_mass']:.6g} kg"),
            ("fuel used", f"{d['fuel_used']:.6g} kg"),
        ]
        if d["unused_controls"]:
            lines.append(("unused", ", ".join(d["unused_controls"]) + " (touchdown before their interval)"))
        if self.free_times:
            lines.append(("switch times", ", ".join(f"{t:.6g}" for t in d["switch_times"])))
        if "tau_gap" in d:
            lines.append(("vs bang-bang", f"tau {d['tau_gap']:+.6g} s, mass {-d['mass_gap']:+.6g} kg"))
        return lines

    def state_at(self, values: npt.ArrayLike, t: npt.ArrayLike,
                 a1: float | None = None) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Closed-form ``(h, v, m)`` at times ``t`` for the state ``values`` (``a1`` solved unless given)."""
        v = np.asarray(values, dtype=float).reshape(1, -1)
        if a1 is None:
            a1 = float(self.solve(v)["a1"][0])
            if not math.isfinite(a1):
                raise ValueError(f"state {v[0].tolist()} has no soft landing (infeasible); pass a1 explicitly")
        T = (0.0, *self.times_of(v))
        a = (float(a1), *map(float, v[0, :3]))
        p = self.physics
        t = np.asarray(t, dtype=float)
        if np.any(t < 0):
            raise ValueError("t: times must be >= 0")
        h = np.full(t.shape, np.nan)
        vel = np.full(t.shape, np.nan)
        m = np.full(t.shape, np.nan)
        M, lnrel, hs = p.m0, 0.0, p.h0
        for i in range(4):
            s, e = T[i], T[i + 1]
            sel = (t >= s) if i == 0 else (t > s)
            if i < 3:
                sel = sel & (t <= e)
            d = t[sel] - s
            r = a[i] * d / M
            m[sel] = M + a[i] * d
            with np.errstate(invalid="ignore", divide="ignore"):  # beyond an empty tank: nan
                vel[sel] = p.v0 - p.g * t[sel] - p.k * (lnrel + np.log1p(r))
                h[sel] = hs + p.v0 * d - 0.5 * p.g * (t[sel] ** 2 - s * s) - p.k * d * (lnrel + _psi_np(r))
            if i == 3 or (t.size and e >= t.max()):
                break
            D = e - s
            rD = a[i] * D / M
            hs = hs + p.v0 * D - 0.5 * p.g * (e * e - s * s) - p.k * D * (lnrel + float(_psi_np(np.array(rD))))
            lnrel += math.log1p(rD)
            M += a[i] * D
        return h, vel, m

    def trajectory(self, values: npt.ArrayLike, n: int = 801) -> Trajectory:
        """``{"t", "h", "v", "m"}`` on ``n`` times from 0 to touchdown (ValueError if infeasible).

        The switching times inside ``[0, tau]`` are included among the samples.
        """
        n = check_int("n", n, 2)
        v = np.asarray(values, dtype=float).reshape(1, -1)
        s = self.solve(v)
        tau, a1 = float(s["tau"][0]), float(s["a1"][0])
        if not math.isfinite(tau):
            raise ValueError(f"state {v[0].tolist()} has no soft landing (infeasible)")
        t = np.linspace(0.0, tau, n)
        knots = [x for x in self.times_of(v) if 0 < x < tau]
        t = np.unique(np.concatenate([t, knots]))
        h, vel, m = self.state_at(v, t, a1)
        return {"t": t, "h": h, "v": vel, "m": m, "tau": tau, "a1": a1}

    # ------------------------------------------------- optional capabilities
    def exact_search(self, strategy: str = "bisect", *, progress: bool | None = None, finalists: int = 8,
                     seed_tau: float | None = None, **unknown: Any) -> SearchResult:
        """Method I: the true optimum of the grid (see :mod:`.exact` for the proofs).

        ``strategy="bisect"`` (default): per prefix ``(a2, a3)`` galloping/binary search for
        the best ``a4``. ``strategy="certify"``: every state, pruned only by per-state bounds
        from an incumbent (``seed_tau``, else the best of a coarse sub-grid).
        ``strategy="all"``: every state solved in full, no pruning (brute force; the
        ``a4``-independent touchdown candidates of intervals 1-3 once per prefix). All three
        are exact; ``nfev`` counts root solves; ``finalists`` candidates (the best per
        prefix and switching times, by ``tau``) are re-ranked. ``progress``: a tqdm bar over
        the switching-time combinations. Any other option is refused.
        """
        if unknown:
            raise ArgumentTypeError(
                f"exact_search: unknown option(s) {sorted(unknown)}; accepted: {', '.join(_EXACT_OPTIONS)}")
        return _exact_search(self, strategy, progress=progress, finalists=finalists, seed_tau=seed_tau)

    def plot_files(self, path: str | os.PathLike[str]) -> list[Path]:
        """The 2 x 2 figure and its four panels beside it (``STEM_h_t.png``, ...), as :meth:`plot` names them."""
        from .figures import MOON_PANELS

        p = Path(path)
        if str(path).endswith(os.sep) or p.is_dir():
            p = p / "moon_landing.png"
        if p.suffix.lower() != ".png":
            p = p.with_name(p.name + ".png")
        return [p] + [p.with_name(f"{p.stem}_{key}.png") for key in MOON_PANELS]

    def arithmetic_model(self) -> Any:
        """None: raises ``ValueError`` with :data:`NO_ARITHMETIC` (no capability ``"arithmetic"``)."""
        raise ValueError(f"{self.name}: no arithmetic cost model for MoonLanding: {NO_ARITHMETIC}")

    def reversible_cost(self, **options: Any) -> Any:
        """None: raises ``ValueError`` with :data:`NO_ARITHMETIC` (no capability ``"arithmetic"``)."""
        raise ValueError(f"{self.name}: no reversible (arithmetic) cost for MoonLanding: {NO_ARITHMETIC}")

    def plot(self, values: npt.ArrayLike | SearchResult, path: str | os.PathLike[str]) -> list[Path]:
        """The paper's four moon-landing figures (2 x 2 and one per figure); see :func:`.figures.plot_moon_landing`."""
        from .figures import plot_moon_landing

        return plot_moon_landing(self, values, path)
