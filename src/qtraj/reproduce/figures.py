"""The figure step: the paper's figures from the records, and the data behind them.

:func:`make_figures` draws every PNG of ``docs/figures`` from the measured sections (the
states the searches found, the Dürr–Høyer histories) and returns the plotted curves as a
:class:`~.records.FiguresSection`. It needs only the records, so the committed figures can
be redrawn from ``docs/data/reproduction.json``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..plotting import (
    brachistochrone_figure,
    convergence_figure,
    isoperimetric_figure,
    plot_moon_landing,
    save_figure,
)
from ..problems import get_problem
from ..problems._figures import canvas
from .records import (
    Convergence,
    ConvergenceRun,
    Curve,
    FiguresSection,
    HistoryPoint,
    ResourcesSection,
    Sections,
    Trajectory,
)

__all__ = ["make_figures", "resources_figure", "RESOURCES_FIGURE"]


def _curve(prob: Any, x: Any, n: int = 201) -> Curve:
    xs, ys = prob.path_xy(np.asarray(x, dtype=float), n)
    return Curve(x=tuple(xs.tolist()), y=tuple(ys.tolist()))


def _history(h: Sequence[HistoryPoint]) -> list[dict[str, Any]]:
    """A history as the convergence figure reads it (a JSON ``null`` threshold is ``+inf``)."""
    return [{"oracle_calls": p.oracle_calls, "threshold": math.inf if p.threshold is None else p.threshold,
             "state": p.state} for p in h]


def _in_cost_units(problem: Any, h: Sequence[HistoryPoint]) -> list[dict[str, Any]]:
    """A history whose thresholds are comparison values of another scale (an oracle's
    quantized integers), as :func:`_history` with each threshold replaced by its state's cost."""
    out = _history(h)
    costs = problem.cost(np.array([p["state"] for p in out], dtype=np.int64))
    return [{**p, "threshold": float(c)} for p, c in zip(out, costs, strict=True)]


def _brachistochrone(sec: Sections, figdir: Path) -> tuple[dict[str, Curve], dict[str, Curve], Curve]:
    b = sec.brachistochrone
    A, B, C = get_problem("paper-A"), get_problem("paper-B"), get_problem("paper-C")
    D, F = get_problem("paper-D"), get_problem("paper-F")
    assert C.paper is not None
    abc = [("A (qtraj grid optimum)", A, b.paper_a.result.x),
           ("B (qtraj grid optimum)", B, b.paper_b.result.x),
           ("C (the paper's printed state)", C, C.paper.x)]
    def_ = [("D (qtraj grid optimum, coefficient space)", D, b.paper_d.result.x),
            (f"E (random search, median of {b.example_e.seeds} seeds)", A, b.example_e.median_run.x),
            ("F (qtraj optimum of Example F's grid)", F, b.paper_f.result.x)]
    curves = []
    for tag, items, title in (("ABC", abc, "Examples A, B, C against the cycloid"),
                              ("DEF", def_, "Examples D, E, F against the cycloid")):
        save_figure(brachistochrone_figure(items, title=title), figdir / f"brachistochrone_{tag}.png")
        save_figure(brachistochrone_figure(items, errors=True, title=f"{title}: y - y_cycloid"),
                    figdir / f"brachistochrone_{tag}_errors.png")
        curves.append({lab: _curve(p, x) for lab, p, x in items})
    cyc = A.physics.cycloid()  # type: ignore[attr-defined]
    xc = np.linspace(0, math.pi, 201)
    return curves[0], curves[1], Curve(x=tuple(xc.tolist()), y=tuple(cyc.y(xc).tolist()))


def _isoperimetric(sec: Sections, figdir: Path) -> dict[str, Curve]:
    iso = sec.isoperimetric
    items = [(f"{k[-1]} (qtraj grid optimum)", get_problem(k), ex.qtraj.x)
             for k, ex in (("paper-G", iso.paper_g), ("paper-H", iso.paper_h), ("paper-I", iso.paper_i))]
    save_figure(isoperimetric_figure(items, title="Examples G, H, I against the semicircle"), figdir / "isoperimetric_GHI.png")
    save_figure(isoperimetric_figure(items, errors=True, title="Examples G, H, I: r - r_semicircle"),
                figdir / "isoperimetric_GHI_errors.png")
    return {lab: _curve(p, x) for lab, p, x in items}


def _moon(sec: Sections, figdir: Path) -> Trajectory:
    M: Any = get_problem("paper-moon")
    mx = sec.moon.exact.result.x
    px = sec.moon.exact.paper.x
    plot_moon_landing(M, mx, figdir / "moon_landing.png")
    plot_moon_landing(M, px, figdir / "moon_landing_paper_state.png", separate=False,
                      title=f"paper-moon: the paper's printed state (a2, a3, a4) = ({', '.join(f'{v:.2f}' for v in px)})")
    tr = M.trajectory(np.asarray(mx, dtype=float), 201)
    return Trajectory(**{k: tuple(np.asarray(tr[k]).tolist()) for k in ("t", "h", "v", "m")})


def _convergence(sec: Sections, figdir: Path) -> tuple[Convergence, Convergence]:
    q = sec.quantum
    iv = q.method_iv
    assert iv.paper_formula is not None
    runs = [(f"seed {s}", h, iv.spent_per_seed[s]) for s, h in enumerate(iv.histories)]
    save_figure(convergence_figure([(lab, _history(h), s) for lab, h, s in runs], minimum=iv.minimum,
                                   ylabel="threshold: time of the running best [s]",
                                   marks={f"paper: sqrt(N) x {q.paper_epsilon:g} = {iv.paper_formula:,}": iv.paper_formula,
                                          f"stopping rule: {iv.budget:,.0f}": iv.budget},
                                   title=f"Dürr–Høyer on paper-A (N = {iv.N:,}), ideal backend"),
                figdir / "dh_convergence.png")
    ideal = Convergence(runs=tuple(ConvergenceRun(label=lab, history=h, spent=s) for lab, h, s in runs), minimum=iv.minimum)
    aer = q.aer
    runs = [(f"seed {s}", h, aer.spent_per_seed[s]) for s, h in enumerate(aer.histories)]
    # the Aer runs compare the oracle's integer costs q; the figure shows each running best's
    # time, in the same cost units as the ideal backend's figure
    small = get_problem("paper-A", levels=tuple(aer.levels))
    save_figure(convergence_figure([(lab, _in_cost_units(small, h), s) for lab, h, s in runs],
                                   minimum=float(small.cost(np.array([aer.exhaustive_minimum.index]))[0]),
                                   ylabel="threshold: time of the running best [s]",
                                   marks={f"stopping rule: {aer.aer.budget:,.0f}": aer.aer.budget},
                                   title=f"Dürr–Høyer on Aer (gate-level circuits), {aer.aer.N}-state paper-A instance"),
                figdir / "dh_convergence_aer.png")
    return ideal, Convergence(runs=tuple(ConvergenceRun(label=lab, history=h, spent=s) for lab, h, s in runs))


def make_figures(sec: Sections, figdir: Path) -> FiguresSection:
    """Draw every figure into ``figdir``; return the data behind them."""
    figdir.mkdir(parents=True, exist_ok=True)
    abc, def_, cycloid = _brachistochrone(sec, figdir)
    ghi = _isoperimetric(sec, figdir)
    moon = _moon(sec, figdir)
    ideal, aer = _convergence(sec, figdir)
    return FiguresSection(brachistochrone_abc=abc, brachistochrone_def=def_, cycloid=cycloid, isoperimetric_ghi=ghi,
                          moon_landing=moon, dh_convergence=ideal, dh_convergence_aer=aer)


#: the resources section's figure (``docs/figures``)
RESOURCES_FIGURE = "resources_vs_N.png"

_FAMILY_STYLE = {"table": ("C3", "table oracle"), "separable": ("C2", "separable oracle"),
                 "arithmetic": ("C0", "arithmetic oracle")}


def resources_figure(sec: ResourcesSection, path: Path) -> Path:
    """Wall time against N per instance family: classical measured and extrapolated, quantum per oracle family.

    Solid quantum lines: the stopping rule's spend; dashed: the calls to find the minimum;
    a dotted vertical line marks each crossover (the quantum run below the classical line).
    """
    from matplotlib.figure import Figure

    scans = sec.scans
    cols = 2
    rows = (len(scans) + cols - 1) // cols
    fig = Figure(figsize=(10.0, 3.3 * rows), layout="constrained")
    canvas(fig)
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    cross = {(c.preset, c.family, c.key): c for c in sec.crossovers}
    for ax, sc in zip(axes, scans, strict=False):
        N = np.asarray(sc.N)
        ax.plot(N, sc.classical_s, color="k", lw=1.4, label=f"classical exhaustive: N / {sc.rate:.3g} states/s")
        ax.plot(sc.measured_N, sc.measured_s, "ko", ms=4, label="classical, measured here")
        for key, vals in sc.quantum_s.items():
            fam, run = key.split("/")
            pts = [(n, v) for n, v in zip(N, vals, strict=True) if v is not None]
            if not pts:
                continue
            color, lab = _FAMILY_STYLE.get(fam, ("C5", fam))
            xs, ys = zip(*pts, strict=True)
            ax.plot(xs, ys, color=color, lw=1.4 if run == "spent" else 1.0, ls="-" if run == "spent" else "--",
                    marker="." if len(pts) < 8 else None,
                    label=f"{lab}, {'stopping rule' if run == 'spent' else 'to find'}")
        c = cross.get((sc.preset, "arithmetic", "spent"))
        if c is not None and c.N is not None:
            ax.axvline(c.N, color="C0", lw=1.0, ls=":", label=f"crossover N = {c.N:.2g}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.grid(True, alpha=0.3, which="major")
        ax.set_title(f"{sc.example} ({sc.D} variables, N = L^{sc.D})", fontsize=9)
        ax.set_xlabel("N (states)")
        ax.set_ylabel("wall time [s]")
        ax.legend(fontsize=6)
    for ax in axes[len(scans):]:
        ax.set_visible(False)
    return save_figure(fig, path)
