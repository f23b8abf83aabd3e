"""Figures saved as PNG files (matplotlib, Agg canvas; no pyplot state, no display needed).

:func:`plot_moon_landing` draws the paper's four moon-landing figures (Figs. ``fig_h_t``,
``fig_v_t``, ``fig_h_v``, ``fig_m_t``): height and velocity against time, height
against velocity, mass against time, for any state or search result, with the
continuous optimum (bang-bang) dashed for comparison.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["plot_moon_landing", "moon_landing_figure", "MOON_PANELS", "brachistochrone_figure",
           "isoperimetric_figure", "convergence_figure", "save_figure"]

#: panel key -> (x quantity, y quantity, axis labels, file suffix)
MOON_PANELS: dict[str, tuple[str, str, str, str]] = {
    "h_t": ("t", "h", "time t [s]", "height h [m]"),
    "v_t": ("t", "v", "time t [s]", "velocity v [m/s]"),
    "h_v": ("v", "h", "velocity v [m/s]", "height h [m]"),
    "m_t": ("t", "m", "time t [s]", "mass m [kg]"),
}
_TITLES = {
    "h_t": "Time evolution of height",
    "v_t": "Time evolution of velocity",
    "h_v": "Height against velocity",
    "m_t": "Time evolution of mass",
}


def _state_values(problem: Any, values_or_result: Any) -> np.ndarray:
    x = getattr(values_or_result, "x", values_or_result)
    v = np.asarray(x, dtype=float).reshape(-1)
    if v.size != problem.space.ndim:
        raise ValueError(f"values_or_result: expected {problem.space.ndim} values, got {v.size}")
    return v


def _canvas(fig: Any) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    return FigureCanvasAgg(fig)


def _draw(ax: Any, key: str, traj: dict, ref: dict | None, times: Sequence[float], label: str) -> None:
    xq, yq, xl, yl = MOON_PANELS[key]
    ax.plot(traj[xq], traj[yq], color="C0", lw=1.8, label=label)
    if ref is not None:
        ax.plot(ref[xq], ref[yq], color="C3", lw=1.2, ls="--", label="bang-bang (continuous optimum)")
    if xq == "t":
        for t in times:
            if 0 < t < traj["t"][-1]:
                ax.axvline(t, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    ax.set_title(_TITLES[key], fontsize=10)
    ax.grid(True, alpha=0.3)


def moon_landing_figure(problem: Any, values_or_result: Any, *, n: int = 801, reference: bool = True,
                        panels: Sequence[str] = ("h_t", "v_t", "h_v", "m_t"), title: str | None = None) -> Any:
    """A matplotlib ``Figure`` with the requested panels (2 x 2 for the four defaults)."""
    from matplotlib.figure import Figure

    panels = list(panels)
    bad = [p for p in panels if p not in MOON_PANELS]
    if bad or not panels:
        raise ValueError(f"panels: choose from {list(MOON_PANELS)}, got {panels}")
    v = _state_values(problem, values_or_result)
    traj = problem.trajectory(v, n)
    bb = problem.physics.bang_bang() if reference else None
    ref = bb.trajectory(n) if bb is not None else None
    times = problem.times_of(v)
    d = problem.describe(v)
    label = f"grid state: m(tau) = {d['final_mass']:.2f} kg, tau = {d['tau']:.2f} s"
    ncol = 2 if len(panels) > 1 else 1
    nrow = (len(panels) + ncol - 1) // ncol
    fig = Figure(figsize=(5.2 * ncol, 3.9 * nrow), layout="constrained")
    _canvas(fig)
    axes = fig.subplots(nrow, ncol, squeeze=False).ravel()
    for ax, key in zip(axes, panels, strict=False):
        _draw(ax, key, traj, ref, times[:3], label)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    axes[0].legend(fontsize=7, loc="best")
    if title is None:
        c = d["controls"]
        title = (f"{problem.name}: a1={c['a1']:.5g}, a2={c['a2']:.4g}, a3={c['a3']:.4g}, a4={c['a4']:.4g}; "
                 f"t = {', '.join(f'{t:g}' for t in times)}")
    fig.suptitle(title, fontsize=9)
    return fig


def plot_moon_landing(problem: Any, values_or_result: Any, path: str | os.PathLike, *, n: int = 801,
                      reference: bool = True, separate: bool = True, dpi: int = 120,
                      title: str | None = None) -> list[Path]:
    """Save the paper's four moon-landing figures for a state or a search result.

    Parameters
    ----------
    problem:
        A :class:`qtraj.problems.moon.MoonLanding`.
    values_or_result:
        The state's free-variable values, or a :class:`~qtraj.results.SearchResult`
        (its ``x`` is used).
    path:
        Where to write the 2 x 2 figure, e.g. ``"moon.png"``; an existing directory (or
        a path ending in a separator) means ``<dir>/moon_landing.png``. A missing
        ``.png`` suffix is added; parent directories are created.
    separate:
        Also write one PNG per figure next to it: ``<stem>_h_t.png``, ``<stem>_v_t.png``,
        ``<stem>_h_v.png``, ``<stem>_m_t.png``.
    reference:
        Draw the continuous optimum (bang-bang) dashed.

    Returns the paths written, the 2 x 2 figure first. Raises ``ValueError`` for a state
    without a soft landing.
    """
    p = Path(path)
    if str(path).endswith(os.sep) or p.is_dir():
        p = p / "moon_landing.png"
    if p.suffix.lower() != ".png":
        p = p.with_name(p.name + ".png")
    p.parent.mkdir(parents=True, exist_ok=True)
    fig = moon_landing_figure(problem, values_or_result, n=n, reference=reference, title=title)
    fig.savefig(p, dpi=dpi)
    out = [p]
    if separate:
        for key in MOON_PANELS:
            f = moon_landing_figure(problem, values_or_result, n=n, reference=reference, panels=[key], title=title)
            q = p.with_name(f"{p.stem}_{key}.png")
            f.savefig(q, dpi=dpi)
            out.append(q)
    return out


def plot_brachistochrone(problem: Any, values_or_result: Any, path: str | os.PathLike, *, dpi: int = 120) -> list[Path]:
    """The path of a brachistochrone state against the cycloid (the paper's Fig. of Examples A-C)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    values = _state_values(problem, values_or_result)
    xs, ys = problem.path_xy(values)
    cyc = problem.physics.cycloid()
    xc = np.linspace(problem.physics.start[0], problem.physics.end[0], 400)
    fig = Figure(figsize=(6.4, 4.0))
    _canvas(fig)
    ax = fig.add_subplot(111)
    ax.plot(xc, cyc.y(xc), "k--", label=f"cycloid, T = {cyc.time:.6f} s")
    t = problem.accurate_cost(values)
    ax.plot(xs, ys, "-", label=f"{problem.name}, T = {t:.6f} s")
    if hasattr(problem, "family") and problem.family.nodes is not None:
        ax.plot(problem.family.nodes, [problem.physics.start[1], *values, problem.physics.end[1]], "o", ms=4)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend()
    p = Path(path)
    if p.suffix.lower() != ".png":
        p = p.with_suffix(".png")
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=dpi, bbox_inches="tight")
    return [p]


def plot_result(problem: Any, values_or_result: Any, path: str | os.PathLike) -> list[Path]:
    """Save the figures that fit ``problem`` (moon landing: h(t), v(t), h-v, m(t); brachistochrone: path)."""
    from .problems.moon import MoonLanding

    if isinstance(problem, MoonLanding):
        return plot_moon_landing(problem, values_or_result, path)
    if hasattr(problem, "path_xy") and hasattr(problem, "physics"):
        return plot_brachistochrone(problem, values_or_result, path)
    raise ValueError(f"--plot: no figure defined for problem {problem.name!r}")


# ------------------------------------------------------------ paper figures
def save_figure(fig: Any, path: str | os.PathLike, *, dpi: int = 120) -> Path:
    """Write ``fig`` as PNG (suffix added when missing; parent directories created)."""
    p = Path(path)
    if p.suffix.lower() != ".png":
        p = p.with_name(p.name + ".png")
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=dpi, metadata={"Software": None})
    return p


def _items(items: Sequence[tuple[str, Any, Any]]) -> list[tuple[str, Any, np.ndarray]]:
    out = []
    for item in items:
        if len(item) != 3:
            raise ValueError("items: expected (label, problem, values) triples")
        label, problem, values = item
        out.append((str(label), problem, _state_values(problem, values)))
    if not out:
        raise ValueError("items: need at least one (label, problem, values)")
    return out


def brachistochrone_figure(items: Sequence[tuple[str, Any, Any]], *, errors: bool = False, n: int = 401,
                           title: str | None = None) -> Any:
    """Brachistochrone paths against the cycloid (the paper's Figs. of Examples A-C and D-F).

    ``items``: ``(label, problem, values)`` per path; all problems share one physics.
    ``errors=True`` draws ``y(x) - y_cycloid(x)`` instead of the paths.
    """
    from matplotlib.figure import Figure

    its = _items(items)
    ph = its[0][1].physics
    cyc = ph.cycloid()
    xc = np.linspace(ph.start[0], ph.end[0], n)
    fig = Figure(figsize=(6.8, 4.2), layout="constrained")
    _canvas(fig)
    ax = fig.add_subplot(111)
    if not errors:
        ax.plot(xc, cyc.y(xc), "k--", lw=1.4, label=f"cycloid, T = {cyc.time:.6f} s")
    else:
        ax.axhline(0.0, color="k", lw=0.8, ls="--")
    for k, (label, prob, v) in enumerate(its):
        xs, ys = prob.path_xy(v, n)
        t = prob.accurate_cost(v)
        lab = f"{label}: T = {t:.6f} s"
        if errors:
            ax.plot(xs, ys - cyc.y(xs), color=f"C{k}", lw=1.5, label=lab)
        else:
            ax.plot(xs, ys, color=f"C{k}", lw=1.5, label=lab)
            fam = getattr(prob, "family", None)
            if fam is not None and getattr(fam, "nodes", None) is not None:
                ax.plot(fam.nodes, [ph.start[1], *v, ph.end[1]], "o", color=f"C{k}", ms=4)
    ax.set_xlabel("x")
    ax.set_ylabel("y(x) - y_cycloid(x)" if errors else "y")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return fig


def isoperimetric_figure(items: Sequence[tuple[str, Any, Any]], *, errors: bool = False, n: int = 401,
                         title: str | None = None) -> Any:
    """Isoperimetric curves against the semicircle (the paper's Fig. of Examples G-I).

    ``errors=True`` draws ``r(theta) - r_semicircle(theta)`` against ``theta``.
    """
    from matplotlib.figure import Figure

    its = _items(items)
    semi = its[0][1].spec.semicircle()
    fig = Figure(figsize=(6.8, 4.2), layout="constrained")
    _canvas(fig)
    ax = fig.add_subplot(111)
    ts0, _ = its[0][1].path_polar(its[0][2], n)
    rs = semi.r(ts0)
    if errors:
        ax.axhline(0.0, color="k", lw=0.8, ls="--")
    else:
        ax.plot(rs * np.cos(ts0), rs * np.sin(ts0), "k--", lw=1.4, label=f"semicircle, area = {semi.area:.9f}")
    for k, (label, prob, v) in enumerate(its):
        ts, r = prob.path_polar(v, n)
        area = -prob.accurate_cost(v)
        lab = f"{label}: area = {area:.9f}"
        if errors:
            ax.plot(ts, r - semi.r(ts), color=f"C{k}", lw=1.5, label=lab)
        else:
            ax.plot(r * np.cos(ts), r * np.sin(ts), color=f"C{k}", lw=1.5, label=lab)
            th = np.asarray(prob.thetas, dtype=float)
            rn = prob.curve(v)(th)
            ax.plot(rn * np.cos(th), rn * np.sin(th), "o", color=f"C{k}", ms=4)
    if errors:
        ax.set_xlabel("theta")
        ax.set_ylabel("r(theta) - r_semicircle(theta)")
    else:
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return fig


def convergence_figure(runs: Sequence[tuple[str, Sequence[dict], float]], *, minimum: float | None = None,
                       marks: dict[str, float] | None = None, ylabel: str = "threshold (cost of the running best)",
                       title: str | None = None) -> Any:
    """Dürr–Høyer convergence: the threshold against cumulative oracle calls, one step line per run.

    ``runs``: ``(label, history, spent)`` with ``history`` the run's threshold updates
    (``{"oracle_calls", "threshold"}``, as in :attr:`SearchResult.history`) and ``spent``
    the oracle calls at the end. ``marks``: vertical lines (label -> oracle calls).
    """
    from matplotlib.figure import Figure

    if not runs:
        raise ValueError("runs: need at least one run")
    two = minimum is not None
    fig = Figure(figsize=(6.8, 7.0 if two else 4.2), layout="constrained")
    _canvas(fig)
    axes = fig.subplots(2 if two else 1, 1, squeeze=False).ravel()
    finite = [h["threshold"] for _, hist, _ in runs for h in hist if np.isfinite(h["threshold"])]
    top = max(finite) if finite else 1.0
    curves = []
    for label, hist, spent in runs:
        xs = [max(float(h["oracle_calls"]), 0.0) for h in hist] + [float(spent)]
        ys = [h["threshold"] if np.isfinite(h["threshold"]) else top for h in hist]
        curves.append((label, np.array(xs) + 1.0, np.array(ys + [ys[-1]], dtype=float)))
    for j, ax in enumerate(axes):
        for k, (label, xs, ys) in enumerate(curves):
            yy = ys if j == 0 else ys - minimum
            ax.step(xs, yy, where="post", color=f"C{k % 10}", lw=1.2, label=label if j == 0 else None)
        if minimum is not None and j == 0:
            ax.axhline(minimum, color="k", lw=1.0, ls="--", label=f"true minimum {minimum:.10g}")
        for i, (lab, xv) in enumerate((marks or {}).items()):
            ax.axvline(float(xv) + 1.0, color="0.4", lw=1.0, ls=[":", "-.", "--"][i % 3], label=lab if j == 0 else None)
        ax.set_xscale("log")
        ax.grid(True, alpha=0.3, which="both")
    if two:
        gaps = np.concatenate([ys - minimum for _, _, ys in curves])
        pos = gaps[gaps > 0]
        lin = float(np.min(pos)) / 2 if pos.size else 1.0
        axes[1].set_yscale("symlog", linthresh=lin)
        axes[1].set_ylim(bottom=-lin / 4)
        axes[1].set_ylabel("threshold - true minimum (symlog; 0 = found)")
    axes[0].set_ylabel(ylabel)
    axes[-1].set_xlabel("cumulative oracle calls (Grover rotations) + 1")
    axes[0].legend(fontsize=7, ncol=2)
    if title:
        axes[0].set_title(title, fontsize=10)
    return fig
