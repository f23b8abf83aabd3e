"""The package's structure: no import-time registration, no arrow back up, no shadowed submodule.

* every submodule imported first, in a fresh interpreter, leaves every method of the
  method table working (import order never matters);
* no module imports (at module level or inside a function) a module above it in the data
  flow space -> result -> problems -> classical | quantum -> estimation | methods -> plotting ->
  reproduce -> cli, and problem families never import the registry that collects them;
* no module of ``qtraj.quantum`` imports ``qtraj.classical`` or a concrete problem family
  (generic code reaches a family only through its declared capabilities);
* no attribute of a package shadows one of its submodules.
"""

from __future__ import annotations

import ast
import importlib
import pkgutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

import qtraj

SRC = Path(qtraj.__file__).parent
MODULES = sorted(m.name for m in pkgutil.walk_packages(qtraj.__path__, "qtraj."))

#: the data flow, lowest first; a module may import only modules of its own rank or lower
RANKS = [
    ("qtraj._validation", 0), ("qtraj._cluster", 0), ("qtraj._io", 0), ("qtraj._interrupt", 0), ("qtraj._limits", 0),
    ("qtraj.space", 1), ("qtraj.result", 2), ("qtraj.reversible", 2), ("qtraj.problems", 3),
    ("qtraj._two_stage", 4), ("qtraj.classical", 5), ("qtraj.quantum", 6), ("qtraj.estimation", 7),
    ("qtraj.methods", 7), ("qtraj.polish", 7), ("qtraj.optimization", 7),
    ("qtraj.plotting", 8), ("qtraj.reproduce", 9), ("qtraj.cli", 10), ("qtraj.__main__", 11),
]

_SMOKE = r"""
import importlib, sys
importlib.import_module(sys.argv[1])
from qtraj.methods import METHODS, solve
from qtraj.problems import get_problem
cases = {
    "exhaustive": ("pwl-small", {"levels": 3}, {}),
    "random": ("pwl-small", {"levels": 3}, {"rng": 1, "n_samples": 5}),
    "hybrid": ("pwl-small", {"levels": 3}, {"rng": 1, "n_samples": 5, "refine_budget": 100}),
    "dp": ("pwl-small", {"levels": 3}, {}),
    "durr-hoyer": ("pwl-small", {"levels": 3}, {"rng": 1, "backend": "ideal"}),
    "quantum-random": ("pwl-small", {"levels": 3}, {"rng": 1, "n_samples": 5, "backend": "ideal"}),
    "quantum-hybrid": ("pwl-small", {"levels": 3}, {"rng": 1, "n_samples": 5, "backend": "ideal", "refine_budget": 100}),
    "exact": ("paper-moon", {"levels": 5}, {"progress": False}),
    "branch-and-bound": ("paper-G", {"levels": 6, "nodes": 2}, {"progress": False}),
}
assert set(cases) == set(METHODS), sorted(set(METHODS) ^ set(cases))
for name, (preset, over, kw) in cases.items():
    r = solve(get_problem(preset, **over), name, **kw)
    assert r.method == name and r.success, (name, r)
print("ok", len(cases))
"""


def test_every_submodule_imported_first_leaves_every_method_working():
    def run(module: str) -> tuple[str, subprocess.CompletedProcess[str]]:
        return module, subprocess.run([sys.executable, "-c", _SMOKE, module], capture_output=True, text=True,
                                      timeout=300)

    with ThreadPoolExecutor(2) as ex:
        results = list(ex.map(run, MODULES))
    bad = {m: (p.stdout + p.stderr)[-800:] for m, p in results if p.returncode != 0 or "ok 9" not in p.stdout}
    assert not bad, bad
    assert len(MODULES) > 30


def _rank(module: str) -> int | None:
    best = None
    for prefix, r in RANKS:
        if module == prefix or module.startswith(prefix + "."):
            best = r
    return best


def _imports(path: Path, module: str) -> list[str]:
    """Every qtraj module ``path`` imports (absolute names), at any depth, outside ``TYPE_CHECKING``."""
    tree = ast.parse(path.read_text())
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    out: list[str] = []

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                continue
            if isinstance(child, ast.Import):
                out.extend(a.name for a in child.names if a.name.startswith("qtraj"))
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[: len(base) - (child.level - 1)]
                    target = ".".join(base + ([child.module] if child.module else []))
                else:
                    target = child.module or ""
                if target.startswith("qtraj"):
                    out.append(target)
            visit(child)

    visit(tree)
    return out


def test_no_module_imports_a_module_above_it():
    problems = []
    for module in MODULES:
        spec = importlib.util.find_spec(module)
        assert spec is not None and spec.origin is not None
        mine = _rank(module)
        assert mine is not None, f"{module}: not placed in RANKS"
        for target in _imports(Path(spec.origin), module):
            theirs = _rank(target)
            if theirs is None:
                continue  # qtraj itself: only the top-level __init__ imports it
            if theirs > mine:
                problems.append(f"{module} imports {target} (above it)")
            family = module.startswith("qtraj.problems.") and module.count(".") >= 3
            if family and target == "qtraj.problems.registry":
                problems.append(f"{module} (a family) imports the registry that collects it")
            if module.startswith("qtraj.classical") and target.startswith("qtraj.quantum"):
                problems.append(f"{module} imports {target}")
    assert not problems, problems


def test_quantum_imports_neither_classical_nor_a_family():
    """``qtraj.quantum`` sees problems only through ``qtraj.problems.base``: no ``qtraj.classical``, no
    ``qtraj.problems.<family>`` nor the package that re-exports the families. The registry is allowed:
    decoding and the reference circuits rebuild a problem from the preset name a layout JSON records,
    by name, never by family."""
    allowed = {"qtraj.problems.base", "qtraj.problems.registry"}
    quantum = [m for m in MODULES if m.startswith("qtraj.quantum")]
    assert len(quantum) > 10
    problems = []
    for module in quantum:
        for target in _imports(Path(importlib.util.find_spec(module).origin), module):
            if target.startswith("qtraj.classical") or (target.startswith("qtraj.problems") and target not in allowed):
                problems.append(f"{module} imports {target}")
    assert not problems, problems
    # the check sees what it must: a family module and the estimate do import these
    assert "qtraj.classical" in _imports(Path(importlib.util.find_spec("qtraj.estimation.classical_time").origin),
                                         "qtraj.estimation.classical_time")


def test_no_module_registers_at_import_time():
    """No module calls a ``register*`` function at module level."""
    offenders = []
    for module in MODULES:
        tree = ast.parse(Path(importlib.util.find_spec(module).origin).read_text())
        for node in tree.body:
            if isinstance(node, ast.Expr) and isinstance(node.value, ast.Call):
                name = ast.unparse(node.value.func)
                if "register" in name:
                    offenders.append(f"{module}: {name}(...)")
    assert not offenders, offenders


@pytest.mark.parametrize("package", [m for m in ["qtraj", *MODULES] if hasattr(importlib.import_module(m), "__path__")])
def test_no_attribute_shadows_a_submodule(package):
    pkg = importlib.import_module(package)
    for info in pkgutil.iter_modules(pkg.__path__):
        sub = importlib.import_module(f"{package}.{info.name}")
        assert getattr(pkg, info.name) is sub, f"{package}.{info.name} is not the submodule"


def test_public_names_resolve_and_the_version_comes_from_metadata():
    from importlib.metadata import version

    assert qtraj.__version__ == version("qtraj")
    for name in qtraj.__all__:
        assert getattr(qtraj, name) is not None, name
    assert (SRC / "py.typed").is_file()
    for name in ("QUBOProblem", "MoonLanding", "IsoperimetricLagrange", "DHStatistics", "SearchDefaults", "METHODS"):
        assert name in qtraj.__all__


def test_top_level_exports_the_backends_the_cost_type_and_the_readme_helpers_and_no_dead_names():
    import qtraj.methods
    import qtraj.quantum.samplers
    import qtraj.reproduce.compute

    for name in ("AerBackend", "IdealBackend", "RankBackend", "QuantizedCost", "problem_cost", "decode_counts",
                 "plot_result", "amplification_problem", "marking_oracle", "DEFAULT_LAMBDA", "DEFAULT_MAX_VALUE_BITS"):
        assert name in qtraj.__all__, name
    assert qtraj.AerBackend is qtraj.quantum.samplers.AerBackend
    assert qtraj.problem_cost.__annotations__["return"] in ("QuantizedCost", qtraj.QuantizedCost)
    for module, name in [(qtraj.quantum.samplers, "available_memory_bytes"),
                         (qtraj.reproduce.compute, "compute_resources"), (qtraj.methods, "method_names")]:
        assert not hasattr(module, name), f"{module.__name__}.{name}"
    assert qtraj.optimization.DurrHoyerOptimizer.__module__ == "qtraj.optimization"


def test_the_quantum_defaults_are_one_constant_each():
    """The literal 1.34 and the default max_value_bits=7 are written once (qtraj.quantum.constants)."""
    lam, bits = [], []
    for path in SRC.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and type(node.value) is float and node.value == 1.34:
                lam.append(f"{path.name}:{node.lineno}")
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = node.args
                pairs = list(zip(a.args[len(a.args) - len(a.defaults):], a.defaults, strict=True))
                pairs += [(k, d) for k, d in zip(a.kwonlyargs, a.kw_defaults, strict=True) if d is not None]
                bits += [f"{path.name}:{node.name}" for k, d in pairs
                         if k.arg == "max_value_bits" and isinstance(d, ast.Constant) and d.value == 7]
    assert lam == ["constants.py:12"] or (len(lam) == 1 and lam[0].startswith("constants.py")), lam
    assert bits == []
    from qtraj.quantum import constants

    assert constants.DEFAULT_LAMBDA == 1.34 and constants.DEFAULT_MAX_VALUE_BITS == 7
