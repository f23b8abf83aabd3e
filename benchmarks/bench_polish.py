"""Global, then local: qtraj's grid search + polish beside CasADi + IPOPT (the ``polish`` extra).

    python benchmarks/bench_polish.py [--starts 100] [--repeats 5] [--no-docs] [--quick]

One run prints, and writes to ``docs/polish.md`` with the figure
``docs/figures/polish_local_minima.png`` (every number below comes from this script):

1. the piecewise-linear brachistochrone with 50 and 200 segments (presets ``pwl-50``,
   ``pwl-200``): qtraj's polish (numba warm) against CasADi + IPOPT (graph built and
   solved) on the same parametrization (exact segment times) from a straight-line start:
   both optima, their relative difference, each one's median time of interleaved runs and
   the ratio; then every paper preset's polish time;
2. paper-A and paper-D: the grid optimum, the polished optimum and the error against the
   cycloid;
3. the isoperimetric G, H, I: the grid and polished areas against pi/18;
4. where local fails: a Zermelo-style crossing past a shoal (a slow region) built with
   :class:`qtraj.problems.custom.GridProblem`, which has several local minima (past the
   shoal on one side or on the other): IPOPT, scipy L-BFGS-B and SLSQP from many random
   starts, against DP over the grid + polish.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

import qtraj
from qtraj.problems import get_problem
from qtraj.problems.custom import GridProblem, tabulate_term
from qtraj.space import SearchSpace

ROOT = Path(__file__).resolve().parents[1]
G = 9.8


def _ipopt_pwl(n: int) -> tuple[float, float, np.ndarray]:
    """CasADi graph built and IPOPT solved (tol 1e-12) from the straight line: (optimum, seconds, x)."""
    import casadi as ca

    t0 = time.perf_counter()
    xs = np.linspace(0.0, math.pi, n + 1)
    y = ca.MX.sym("y", n - 1)
    ys = ca.vertcat(2.0, y, 0.0)
    T = 0
    for k in range(n):
        ha, hb = 2.0 - ys[k], 2.0 - ys[k + 1]
        length = ca.sqrt((xs[k + 1] - xs[k]) ** 2 + (ys[k + 1] - ys[k]) ** 2)
        T += 2 * length / (math.sqrt(2 * G) * (ca.sqrt(ha) + ca.sqrt(hb)))
    solver = ca.nlpsol("s", "ipopt", {"x": y, "f": T},
                       {"ipopt.print_level": 0, "print_time": 0, "ipopt.tol": 1e-12})
    start = 2.0 * (1 - xs[1:-1] / math.pi)  # the straight line
    sol = solver(x0=start, lbx=0.0, ubx=2.0 - 1e-9)
    return float(sol["f"]), time.perf_counter() - t0, np.asarray(sol["x"]).ravel()


def pwl_side_by_side(n: int, repeats: int) -> dict:
    """qtraj's polish (numba warm: the grid search done once, then polish_result timed) and
    CasADi + IPOPT (graph built and solved), interleaved, ``repeats`` times each: medians."""
    from qtraj.polish import polish_result

    p = get_problem(f"pwl-{n}")
    grid = qtraj.solve(p, "dp")
    polish_result(p, grid)  # warm
    _ipopt_pwl(n)
    tq, ti = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = polish_result(p, grid)
        tq.append(time.perf_counter() - t0)
        fi, t, _ = _ipopt_pwl(n)
        ti.append(t)
    return {"grid": grid, "res": r, "t_polish": statistics.median(tq), "t_ipopt": statistics.median(ti), "f_ipopt": fi,
            "rel": (r.fun - fi) / fi}


#: every paper preset and the search that reaches its grid optimum here
PAPER_PRESETS = (("paper-A", "exhaustive", {}), ("paper-B", "exhaustive", {}), ("paper-C", "hybrid", {"rng": 1}),
                 ("paper-D", "exhaustive", {}), ("paper-D3", "exhaustive", {}), ("paper-F", "exhaustive", {}),
                 ("paper-G", "exhaustive", {}), ("paper-H", "branch-and-bound", {"progress": False}),
                 ("paper-I", "hybrid", {"rng": 1}), ("paper-moon", "exact", {"progress": False}),
                 ("paper-moon-switch", "exact", {"progress": False}))


def preset_polish_times(repeats: int, names: set[str] | None = None) -> list[tuple[str, str, object, float]]:
    from qtraj.polish import polish_result

    rows = []
    for name, method, kw in PAPER_PRESETS:
        if names is not None and name not in names:
            continue
        p = get_problem(name)
        grid = qtraj.solve(p, method, **kw)
        ts = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            r = polish_result(p, grid)
            ts.append(time.perf_counter() - t0)
        rows.append((name, method, r, statistics.median(ts)))
    return rows


# ------------------------------------------------------------ the shoal crossing
W, V, U = 1.0, 1.0, 0.15           # width, boat speed in open water, peak current
SHOAL = (0.5, 0.06, 0.22, 0.8)      # centre x, centre y, radius, speed reduction at the centre
D_SHOAL = 7
XS = np.linspace(0.0, W, D_SHOAL + 2)


def _speed(x, y, lib=np):
    cx, cy, r, depth = SHOAL
    return V * (1.0 - depth * lib.exp(-((x - cx) ** 2 + (y - cy) ** 2) / r**2))


def _seg(xa, ya, xb, yb, lib=np):
    dx, dy = xb - xa, yb - ya
    L = lib.sqrt(dx * dx + dy * dy)
    xm, ym = 0.5 * (xa + xb), 0.5 * (ya + yb)
    u = 4 * U * xm * (W - xm) / W**2
    v = _speed(xm, ym, lib)
    return L / (u * dy / L + lib.sqrt(v * v - (u * dx / L) ** 2))


def shoal_problem(levels: int = 41) -> GridProblem:
    D = D_SHOAL

    def cost(Y: np.ndarray) -> np.ndarray:
        Y = np.atleast_2d(Y)
        ys = np.concatenate([np.zeros((Y.shape[0], 1)), Y, np.zeros((Y.shape[0], 1))], axis=1)
        return np.sum(_seg(XS[:-1], ys[:, :-1], XS[1:], ys[:, 1:]), axis=1)

    def terms(space: SearchSpace):
        first = tabulate_term(space, (0,), lambda y: _seg(XS[0], 0.0, XS[1], y))
        last = tabulate_term(space, (D - 1,), lambda y: _seg(XS[D], y, XS[D + 1], 0.0))
        mid = [tabulate_term(space, (k, k + 1), lambda a, b, k=k: _seg(XS[k + 1], a, XS[k + 2], b)) for k in range(D - 1)]
        return 0.0, [first, *mid, last]

    space = SearchSpace.uniform([-0.6] * D, [0.6] * D, levels, names=[f"y{k + 1}" for k in range(D)])
    return GridProblem(cost, space, name="shoal-crossing", vectorized=True, separable=terms, objective_name="time",
                       path=lambda y: (XS, np.concatenate([[0.0], y, [0.0]])))


def _ipopt_shoal():
    import casadi as ca

    y = ca.MX.sym("y", D_SHOAL)
    ys = ca.vertcat(0.0, y, 0.0)
    T = 0
    for k in range(D_SHOAL + 1):
        T += _seg(XS[k], ys[k], XS[k + 1], ys[k + 1], lib=ca)
    return ca.nlpsol("s", "ipopt", {"x": y, "f": T}, {"ipopt.print_level": 0, "print_time": 0, "ipopt.tol": 1e-12})


def where_local_fails(starts: int, seed: int = 2026) -> dict:
    prob = shoal_problem()
    t0 = time.perf_counter()
    res = qtraj.solve(prob, "dp", polish=True)
    t_q = time.perf_counter() - t0
    best = res.fun
    rng = np.random.default_rng(seed)
    X0 = rng.uniform(-0.6, 0.6, size=(starts, D_SHOAL))
    bounds = [(-0.6, 0.6)] * D_SHOAL
    found: dict[str, list[tuple[float, np.ndarray]]] = {"IPOPT": [], "L-BFGS-B": [], "SLSQP": []}
    times = {k: 0.0 for k in found}
    solver = _ipopt_shoal()
    for x0 in X0:
        t = time.perf_counter()
        s = solver(x0=x0, lbx=-0.6, ubx=0.6)
        times["IPOPT"] += time.perf_counter() - t
        xi = np.asarray(s["x"]).ravel()
        found["IPOPT"].append((prob.accurate_cost(xi), xi))
        for m in ("L-BFGS-B", "SLSQP"):
            t = time.perf_counter()
            r = minimize(lambda v: prob.accurate_cost(v), x0, method=m, bounds=bounds,
                         options={"maxiter": 2000, "ftol": 1e-14} if m == "SLSQP" else {"maxiter": 2000, "ftol": 1e-15, "gtol": 1e-11})
            times[m] += time.perf_counter() - t
            found[m].append((prob.accurate_cost(r.x), np.asarray(r.x)))
    best_all = min(best, *(f for v in found.values() for f, _ in v))
    tol = 1e-6
    stats = {m: {"worse_fraction": float(np.mean([f > best_all + tol for f, _ in v])),
                 "mean_s": times[m] / starts, "worst": max(f for f, _ in v)} for m, v in found.items()}
    return {"problem": prob, "res": res, "t_qtraj": t_q, "found": found, "stats": stats, "best_all": best_all,
            "tol": tol, "starts": starts}


def _figure(w: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    cx, cy, r, _ = SHOAL
    gx, gy = np.meshgrid(np.linspace(0, W, 200), np.linspace(-0.6, 0.6, 200))
    a.contourf(gx, gy, _speed(gx, gy), levels=20, cmap="Blues_r")
    seen: list[float] = []
    for f, x in w["found"]["IPOPT"] + w["found"]["L-BFGS-B"]:
        if all(abs(f - s) > 1e-6 for s in seen):
            seen.append(f)
            a.plot(XS, np.concatenate([[0], x, [0]]), color="tab:orange", lw=1, alpha=0.8)
    res = w["res"]
    a.plot(XS, np.concatenate([[0], res.x_grid, [0]]), "k--", lw=1.2, label="grid optimum (DP)")
    a.plot(XS, np.concatenate([[0], res.x, [0]]), "r-", lw=2, label="DP + polish (global)")
    a.plot([], [], color="tab:orange", label="distinct local minima (IPOPT, L-BFGS-B)")
    a.set_xlabel("x (across the river)")
    a.set_ylabel("y (downstream)")
    a.set_title("crossing past a shoal (darker: slower water)")
    a.legend(fontsize=7, loc="lower left")
    for m, v in w["found"].items():
        f = np.sort([c for c, _ in v])
        b.plot(np.arange(len(f)) / len(f), f, "o-", ms=2, label=f"{m} ({100 * w['stats'][m]['worse_fraction']:.0f} % worse)")
    b.axhline(res.fun, color="r", lw=1.5, label=f"DP + polish {res.fun:.8f}")
    b.axhline(res.fun_grid, color="k", ls="--", lw=1, label=f"grid optimum {res.fun_grid:.8f}")
    b.set_xlabel(f"fraction of {w['starts']} random starts (sorted)")
    b.set_ylabel("crossing time found")
    b.set_title("local minima found vs the global optimum")
    b.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=100)
    ap.add_argument("--no-docs", action="store_true")
    ap.add_argument("--repeats", type=int, default=5, help="interleaved runs per timing (medians; default 5)")
    ap.add_argument("--quick", action="store_true", help="section 1 and the preset table only, 1 run each, no docs")
    a = ap.parse_args(argv)
    if a.quick:
        a.repeats, a.no_docs = 1, True
    out: list[str] = []

    def emit(s: str = "") -> None:
        print(s, flush=True)
        out.append(s)

    import casadi

    emit("## 1. Piecewise-linear brachistochrone: DP + polish against IPOPT\n")
    emit(f"CasADi {casadi.__version__} + IPOPT on the same discretization (exact segment times, straight-line start, "
         "tol 1e-12), timed from building the CasADi graph to the solution; qtraj: DP over 201 heights in [0, 2] per "
         "node, then `polish_result` (L-BFGS-B on the exact time with its closed-form gradient, from the grid "
         f"optimum; numba warm) timed alone. Medians of {a.repeats} interleaved runs; load average "
         f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs at the start.\n")
    emit("| preset | grid optimum (s) | qtraj polished (s) | IPOPT (s) | relative difference | qtraj polish time | IPOPT time | polish / IPOPT |")
    emit("|---|---|---|---|---|---|---|---|")
    for n in (50, 200):
        w = pwl_side_by_side(n, a.repeats)
        r = w["res"]
        emit(f"| pwl-{n} | {r.fun_grid:.12f} | {r.fun:.15f} | {w['f_ipopt']:.15f} | {w['rel']:+.2e} | "
             f"{w['t_polish']:.3f} s | {w['t_ipopt']:.3f} s | **{w['t_polish'] / w['t_ipopt']:.2f}** |")

    emit("\n### Every paper preset polished\n")
    emit("`polish_result` alone (numba warm), median of the same runs; gradient: "
         "analytic = the family's closed form (`cost_and_gradient`), else central differences of the exact batch cost.\n")
    emit("| preset | search | grid objective | polished objective | gradient | local method | polish time |")
    emit("|---|---|---|---|---|---|---|")
    for name, method, r, t in preset_polish_times(a.repeats):
        pr = r.info["polish"]
        emit(f"| {name} | {method} | {float(r.info['grid']['objective']):.12g} | {r.objective:.12g} | "
             f"{pr['gradient'].split(' (')[0]} | {pr['method']} | {t:.3f} s |")
    if a.quick:
        return 0

    emit("\n## 2. Polynomial brachistochrone: paper-A and paper-D polished\n")
    emit("| preset | grid optimum (s) | polished (s) | cycloid (s) | grid error | polished error | search | polish |")
    emit("|---|---|---|---|---|---|---|---|")
    for name in ("paper-A", "paper-D"):
        p = get_problem(name)
        r = qtraj.solve(p, "exhaustive", polish=True)
        ref = p.reference()["objective"]
        emit(f"| {name} | {r.fun_grid:.10f} | {r.fun:.10f} | {ref:.10f} | {100 * (r.fun_grid - ref) / ref:+.4f} % | "
             f"{100 * (r.fun - ref) / ref:+.4f} % | {r.wall_time_s:.2f} s | {r.info['polish']['wall_time_s']:.2f} s |")

    emit("\n## 3. Isoperimetric G, H, I: polished areas against pi/18\n")
    emit(f"pi/18 = {math.pi / 18:.12f}\n")
    emit("| preset | search | grid area | polished area | pi/18 - polished | polish time |")
    emit("|---|---|---|---|---|---|")
    for name, m, kw in (("paper-G", "exhaustive", {}), ("paper-H", "branch-and-bound", {"progress": False}),
                        ("paper-I", "hybrid", {"rng": 1})):
        r = qtraj.solve(name, m, polish=True, **kw)
        emit(f"| {name} | {m} | {-r.fun_grid:.12f} | {-r.fun:.12f} | {math.pi / 18 + r.fun:.3e} | "
             f"{r.info['polish']['wall_time_s']:.2f} s |")

    emit("\n## 4. Where local fails: a crossing past a shoal\n")
    w = where_local_fails(a.starts)
    res = w["res"]
    emit(f"Zermelo-style crossing (width {W}, boat speed {V}, parabolic current peak {U}) past a shoal centred at "
         f"({SHOAL[0]}, {SHOAL[1]}), radius {SHOAL[2]}, where the speed drops by up to {100 * SHOAL[3]:.0f} %; "
         f"{D_SHOAL} free downstream offsets in [-0.6, 0.6], 41 levels each (41^{D_SHOAL} states), "
         "built with qtraj.problems.custom.GridProblem (separable: DP solves the grid exactly).\n")
    emit(f"* qtraj DP + polish: grid optimum {res.fun_grid:.10f}, polished {res.fun:.10f} in {w['t_qtraj']:.2f} s "
         f"(the best of every run in this benchmark: {w['best_all']:.10f})")
    for m, s in w["stats"].items():
        emit(f"* {m} from {w['starts']} uniform random starts: {100 * s['worse_fraction']:.0f} % end in a worse minimum "
             f"(> {w['tol']:g} above the best), worst {s['worst']:.6f}, mean {s['mean_s'] * 1e3:.1f} ms per start")
    fig = ROOT / "docs" / "figures" / "polish_local_minima.png"
    _figure(w, fig)
    emit("\n![local minima against the global optimum](figures/polish_local_minima.png)")
    if not a.no_docs:
        head = ("# Global, then local: grid search + polish\n\n"
                "Generated by `python benchmarks/bench_polish.py` (needs the `polish` extra: casadi). "
                "`solve(problem, method, polish=True)` / `qtraj solve ... --polish` runs the search, then "
                "scipy L-BFGS-B (restarted with SLSQP where its line search stops early) on the same parametrization "
                "from the best grid state, inside the grid's bounds: on the family's smooth cost with its closed-form gradient "
                "where it has one (`cost_and_gradient`: every brachistochrone and isoperimetric family; then the accurate cost "
                "of the result is what is reported), else with central differences of the exact batch cost (the moon landing); "
                "infeasible states are never accepted, and polish never returns a worse state than the grid's. The result's `x`/`fun` are the polished, "
                "off-grid values; `x_grid`/`fun_grid` (and `info['grid']`) the grid optimum; `index` stays the "
                "grid state's. Timings are wall seconds on the machine that ran the script.\n\n")
        (ROOT / "docs" / "polish.md").write_text(head + "\n".join(out) + "\n")
        print(f"wrote {ROOT / 'docs' / 'polish.md'} and {fig}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
