"""Print the paper's reported brachistochrone optima beside qtraj's exhaustive optima.

    python examples/paper_vs_qtraj.py

For each preset: the paper's state and time, the accurate time of the paper's state
(qtraj's adaptive quadrature; the test suite checks it against scipy's QAWS), and the true
optimum of the grid found by exhaustive search.
"""

import numpy as np

import qtraj

print(f"{'preset':<9} {'paper state':<28} {'paper time':>14} {'its accurate time':>18} "
      f"{'qtraj optimum':<28} {'qtraj time':>14}")
for name in ("paper-A", "paper-B", "paper-D", "paper-F", "paper-D3"):
    prob = qtraj.get_problem(name)
    rep = prob.paper
    res = qtraj.exhaustive(prob)
    if rep.x is not None:
        ps, pt = str(tuple(rep.x)), f"{prob.accurate_cost(rep.x):.10f}"
    else:
        ps, pt = "coefficients " + ",".join(f"{c:g}" for c in rep.extra.get("coefficients", [])[1:3]) + "..", "-"
    paper_t = f"{rep.objective:.11f}" if rep.objective else f"err {rep.error_percent} %"
    xs = "(" + ", ".join(f"{v:g}" for v in res.x) + ")"
    print(f"{name:<9} {ps:<28} {paper_t:>14} {pt:>18} {xs:<28} {res.objective:.10f}")
    if name == "paper-D":
        print("          qtraj's optimum as printed by the paper:",
              np.round(prob.describe(res.x)["coefficients"], 4).tolist())
