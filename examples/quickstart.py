"""The README's API example: Methods I-III and DP on the paper's brachistochrone grids."""

import qtraj

prob = qtraj.get_problem("paper-A")  # Example A: 41^4 = 2,825,761 paths
print(prob, "| continuous optimum (cycloid):", prob.reference()["objective"])

res = qtraj.solve(prob, "exhaustive")  # Method I
print(res.summary())
print("paper reports", prob.paper.objective, "at", prob.paper.x)

rnd = qtraj.solve(prob, "random", n_samples=5000, rng=1)  # Method II (Algorithm 1)
hyb = qtraj.solve(prob, "hybrid", rng=1)  # Method III (Example F's windows by default)
print(f"random: {rnd.objective:.8f} s ({rnd.nfev} evals)   hybrid: {hyb.objective:.8f} s ({hyb.nfev} evals)")

small = qtraj.get_problem("paper-A", levels=9, nodes=3)  # overrides make small instances
print("small instance:", small.space, qtraj.exhaustive(small).x)

pwl = qtraj.get_problem("pwl-20")  # piecewise linear, 201^19 states: separable, exact by DP
print("pwl-20 by DP:", qtraj.solve(pwl, "dp").objective)
