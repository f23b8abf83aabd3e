"""Sphinx configuration of the qtraj documentation site.

Build it with ``make docs`` (``sphinx-build -W --keep-going -E -b html docs/site build/docs``:
``-E`` rereads every page, so every docstring warning is reported on every build, not only
on the build after the docstring changed).

Sphinx only reads sources inside this folder, so before the build this file writes
``_generated/`` (gitignored, rewritten on every build, only files whose content changed):

* ``_generated/examples/``: copies of ``examples/*.ipynb``, rendered by myst-nb. The
  notebooks are committed without outputs, so the build runs them (``nb_execution_mode =
  "cache"``, below); ``-D nb_execution_mode=off`` renders them as stored (the test suite
  does this, to stay fast);
* ``_generated/reproduction/``: ``docs/reproduction.md`` with its ``figures/`` and ``data/``;
  ``_generated/architecture.md`` and ``_generated/estimators.md``: ``docs/architecture.md`` and
  ``docs/estimators.md``;
* ``_generated/api/``: one page per public module (:data:`API_PAGES`). Every object is
  documented once, in the most specific public module that exports it; a package page
  lists what it re-exports, linked to where it is documented;
* ``_generated/cli_help.inc``: ``qtraj --help`` and every subcommand's ``--help``, taken
  from :func:`qtraj.cli.build_parser`.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import filecmp
import importlib
import inspect
import os
import pkgutil
import shutil
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
GEN = HERE / "_generated"
sys.path.insert(0, str(ROOT / "src"))  # document the working tree, installed or not

# -- the public API -------------------------------------------------------------------------
# (module, submodules shown as sections of its page: "*" = every public submodule, found at
#  build time). The API index describes each with the first line of its docstring.
API_PAGES: list[tuple[str, list[str] | str]] = [
    ("qtraj", []),
    ("qtraj.space", []),
    ("qtraj.result", []),
    ("qtraj.methods", []),
    ("qtraj.problems", []),
    ("qtraj.problems.brachistochrone", []),
    ("qtraj.problems.isoperimetric", []),
    ("qtraj.problems.moon", []),
    ("qtraj.problems.qubo", []),
    ("qtraj.problems.custom", []),
    ("qtraj.classical", []),
    ("qtraj.reversible", "*"),
    ("qtraj.quantum", "*"),
    ("qtraj.estimation", "*"),
    ("qtraj.optimization", []),
    ("qtraj.plotting", []),
    ("qtraj.reproduce", []),
]

project = "qtraj"
author = "qtraj developers"
copyright = "qtraj developers"  # noqa: A001  (Sphinx's name)
try:
    from importlib.metadata import version as _version

    release = _version("qtraj")
except Exception:  # noqa: BLE001 - not installed: the docs still build from src/
    release = ""
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "myst_nb",
]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
exclude_patterns = ["_build", "**/.ipynb_checkpoints"]
templates_path: list[str] = []
nitpicky = False
default_role = "py:obj"  # `name` in a docstring is a cross-reference (unresolved: plain text)

# -- autodoc / napoleon (NumPy-style docstrings) --------------------------------------------
autodoc_typehints = "description"
autodoc_typehints_description_target = "all"
autodoc_typehints_format = "short"
autodoc_member_order = "bysource"
autodoc_class_signature = "mixed"
autodoc_preserve_defaults = True
autodoc_inherit_docstrings = True
autodoc_default_options = {"show-inheritance": True}
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_param = True
napoleon_use_rtype = False
napoleon_use_ivar = True  # `Attributes` as fields: no second description of dataclass fields
napoleon_use_admonition_for_examples = False
napoleon_preprocess_types = False
napoleon_attr_annotations = True

# -- myst / myst-nb ---------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
# The notebooks are committed without outputs: run them, keeping the outputs in a cache keyed
# on their code (build/jupyter_cache; delete it to rerun after a change in qtraj itself), so
# that `make docs` can rebuild from scratch (-E: every docstring warning reported again) fast.
nb_execution_mode = "cache"
nb_execution_cache_path = str(ROOT / "build" / "jupyter_cache")
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True

# -- HTML -----------------------------------------------------------------------------
try:
    import furo  # noqa: F401

    html_theme = "furo"
except ImportError:  # pragma: no cover - the docs extra installs furo
    html_theme = "alabaster"
html_title = "qtraj"
html_static_path: list[str] = []
html_show_sourcelink = False


# -- the generated sources ----------------------------------------------------------------
def _replace(path: Path, fill: Any) -> None:
    """Write ``path`` atomically (``fill(tmp)`` writes a temporary file beside it): a build
    running at the same time (the test suite's) never reads half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        fill(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _write(path: Path, text: str, written: set[Path]) -> None:
    """Write ``text`` to ``path`` unless it already holds it (keeps incremental builds)."""
    written.add(path)
    if not (path.is_file() and path.read_text(encoding="utf-8") == text):
        _replace(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def _copy(src: Path, dst: Path, written: set[Path]) -> None:
    written.add(dst)
    if not (dst.is_file() and filecmp.cmp(src, dst, shallow=False)):
        _replace(dst, lambda tmp: shutil.copy2(src, tmp))


def _copy_tree(src: Path, dst: Path, written: set[Path], pattern: str = "*") -> None:
    for f in sorted(src.rglob(pattern)):
        if f.is_file() and ".ipynb_checkpoints" not in f.parts:
            _copy(f, dst / f.relative_to(src), written)


def _prune(written: set[Path]) -> None:
    """Remove what an earlier build generated and this one did not (a deleted notebook)."""
    for f in sorted(GEN.rglob("*"), reverse=True):
        if f.is_file() and f not in written and not f.name.endswith(".tmp"):
            f.unlink(missing_ok=True)
        elif f.is_dir() and not any(f.iterdir()):
            with contextlib.suppress(OSError):  # another build just wrote into it
                f.rmdir()


def _is_data(obj: Any) -> bool:
    return not (inspect.isclass(obj) or inspect.isroutine(obj) or inspect.ismodule(obj)
                or isinstance(obj, (staticmethod, classmethod, property)))


def _public_names(mod: ModuleType) -> list[str]:
    names = getattr(mod, "__all__", None)
    if names is None:  # no __all__: what the module itself defines, without a leading _
        names = [n for n, v in vars(mod).items()
                 if not n.startswith("_") and getattr(v, "__module__", None) == mod.__name__]
    return [n for n in names if n != "__all__"]


def _submodules(pkg: ModuleType) -> list[str]:
    if not hasattr(pkg, "__path__"):
        return []
    return sorted(f"{pkg.__name__}.{m.name}" for m in pkgutil.iter_modules(pkg.__path__)
                  if not m.name.startswith("_"))


def _canonical(documented: dict[str, ModuleType]) -> dict[tuple[str, int], str]:
    """(name, id(obj)) -> the documented module an object is described in.

    The most specific documented module that exports it and that its ``__module__`` lies
    in (a class of ``qtraj.problems.brachistochrone.model`` goes to
    ``qtraj.problems.brachistochrone``, not ``qtraj.problems`` or ``qtraj``); for data,
    which has no ``__module__``, the most specific module that exports it.
    """
    where: dict[tuple[str, int], list[str]] = {}
    for modname, mod in documented.items():
        for name in _public_names(mod):
            if hasattr(mod, name):
                where.setdefault((name, id(getattr(mod, name))), []).append(modname)
    out = {}
    for key, mods in where.items():
        obj = getattr(documented[mods[0]], key[0])
        home = getattr(obj, "__module__", None) if not _is_data(obj) else None
        inside = [m for m in mods if isinstance(home, str) and (home == m or home.startswith(m + "."))]
        out[key] = max(inside or mods, key=lambda m: (m.count("."), m in inside))
    return out


def _defining_module(name: str, obj: Any) -> str | None:
    """The deepest loaded ``qtraj`` module binding ``name`` to ``obj``: where a ``#:`` comment is."""
    best = None
    for modname, mod in list(sys.modules.items()):
        if (modname == "qtraj" or modname.startswith("qtraj.")) and mod is not None \
                and getattr(mod, name, None) is obj and (best is None or modname.count(".") > best.count(".")):
            best = modname
    return best


def _annotation(name: str, obj: Any) -> str | None:
    """The annotation of a module-level constant where it is defined, as written."""
    modname = _defining_module(name, obj)
    hint = vars(sys.modules[modname]).get("__annotations__", {}).get(name) if modname else None
    if hint is None:
        return None
    return hint if isinstance(hint, str) else inspect.formatannotation(hint)


def _attr_doc(name: str, obj: Any) -> list[str]:
    """The ``#:`` comment (or attribute docstring) of a module-level constant."""
    from sphinx.pycode import ModuleAnalyzer, PycodeError

    modname = _defining_module(name, obj)
    if modname is None:
        return []
    try:
        docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
    except PycodeError:
        return []
    return [line for line in docs.get(("", name), []) if line is not None]


def _own_doc(obj: Any) -> str | None:
    """``inspect.getdoc``, less the ``Name(field: type, ...)`` that ``@dataclass`` writes."""
    doc = inspect.getdoc(obj)
    if doc and dataclasses.is_dataclass(obj) and doc.startswith(f"{obj.__name__}("):
        return None
    return doc


def _summary(name: str, obj: Any) -> str:
    """The first paragraph of an object's documentation, on one line (for a table cell)."""
    doc = _attr_doc(name, obj) if _is_data(obj) else (_own_doc(obj) or "").splitlines()
    para = []
    for line in doc:
        if not line.strip():
            if para:
                break
            continue
        para.append(line.strip())
    text = " ".join(para)
    return text[:-1] if text.endswith("::") else text  # "Example::" opens no literal block here


def _heading(text: str, char: str) -> str:
    return f"{text}\n{char * len(text)}\n"


def _module_block(modname: str, mod: ModuleType, canonical: dict[tuple[str, int], str],
                  documented: dict[str, ModuleType]) -> tuple[list[str], list[str]]:
    """rst documenting ``modname``'s own objects, and the rst list of its re-exports."""
    own, data, elsewhere, submods = [], [], [], []
    for name in _public_names(mod):
        if not hasattr(mod, name):  # a name in __all__ that is not there: autodoc reports it
            own.append(name)
            continue
        obj = getattr(mod, name)
        if inspect.ismodule(obj):
            submods.append(obj.__name__)
            continue
        home = canonical.get((name, id(obj)), modname)
        if home != modname:
            elsewhere.append((f"{home}.{name}", obj))
        elif _is_data(obj):
            data.append(name)
        else:
            own.append(name)
    lines = [f".. automodule:: {modname}"]
    if own:
        lines += [f"   :members: {', '.join(own)}", "   :undoc-members:"]
    lines.append("")
    for name in data:  # written out: autodata would show a dict's docstring for a dict
        obj = getattr(mod, name)
        lines += [f".. py:data:: {name}", f"   :module: {modname}"]
        hint = _annotation(name, obj)
        if hint:
            lines.append(f"   :type: {hint}")
        value = repr(obj)
        if len(value) <= 60 and "\n" not in value:
            lines.append(f"   :value: {value}")
        doc = _attr_doc(name, obj)
        if doc:
            lines += [""] + [f"   {line}" if line else "" for line in doc]
        lines.append("")
    refs = []
    if elsewhere:
        refs += [".. list-table::", "   :widths: 35 65", ""]
        for target, obj in elsewhere:
            refs += [f"   * - :py:obj:`~{target}`", f"     - {_summary(target.rsplit('.', 1)[1], obj)}"]
        refs.append("")
    linked = [m for m in submods if m in documented]
    if linked:
        refs += ["Modules: " + ", ".join(f":py:mod:`{m}`" for m in linked), ""]
    return lines, refs


def _api_pages(written: set[Path]) -> list[str]:
    pages: list[tuple[str, list[str]]] = []
    documented: dict[str, ModuleType] = {}
    for modname, sections in API_PAGES:
        try:
            mod = importlib.import_module(modname)
        except Exception:  # noqa: BLE001 - autodoc reports the failed import as a warning
            pages.append((modname, []))
            continue
        documented[modname] = mod
        subs = _submodules(mod) if sections == "*" else list(sections)
        for s in subs:
            with contextlib.suppress(Exception):
                documented[s] = importlib.import_module(s)
        pages.append((modname, subs))
    canonical = _canonical(documented)
    names = []
    for modname, subs in pages:
        mod = documented.get(modname)
        out = [f".. This page is generated by docs/site/conf.py: edit {modname}'s docstrings instead.", "",
               _heading(modname, "=")]
        if mod is None:
            out += [f".. automodule:: {modname}", ""]
        else:
            body, refs = _module_block(modname, mod, canonical, documented)
            out += body
            if refs:
                out += [".. rubric:: Re-exported here", ""] + refs
            for s in subs:
                smod = documented.get(s)
                out.append(_heading(s, "-"))
                if smod is None:
                    out += [f".. automodule:: {s}", ""]
                    continue
                sbody, srefs = _module_block(s, smod, canonical, documented)
                out += sbody + srefs
        _write(GEN / "api" / f"{modname}.rst", "\n".join(out).rstrip() + "\n", written)
        names.append(modname)
    index = [".. This page is generated by docs/site/conf.py.", "", _heading("API reference", "="),
             "Every object is described once, in the most specific public module that exports it;",
             "a package's page lists what it re-exports. ``import qtraj`` gives the most used",
             "names (:py:mod:`qtraj`).", "",
             ".. toctree::", "   :maxdepth: 1", ""]
    index += [f"   {m} <{m}>" for m in names] + [""]
    index += [".. list-table::", "   :widths: 30 70", ""]
    for modname, _ in pages:
        mod = documented.get(modname)
        index += [f"   * - :py:mod:`{modname}`", f"     - {_summary(modname, mod) if mod else ''}"]
    _write(GEN / "api" / "index.rst", "\n".join(index) + "\n", written)
    return names


def _cli_help(written: set[Path]) -> None:
    """``qtraj --help`` and each subcommand's help, as the terminal prints it (90 columns)."""
    saved = {k: os.environ.get(k) for k in ("COLUMNS", "NO_COLOR", "PYTHON_COLORS")}
    os.environ.update(COLUMNS="90", NO_COLOR="1", PYTHON_COLORS="0")
    try:
        from qtraj.cli import build_parser

        parser = build_parser()
        parts = [("qtraj", parser)]
        for action in parser._actions:  # noqa: SLF001 - argparse keeps subparsers only here
            if isinstance(action, argparse._SubParsersAction):  # noqa: SLF001
                seen: set[int] = set()
                for name, sub in action.choices.items():
                    if id(sub) not in seen:
                        seen.add(id(sub))
                        parts.append((f"qtraj {name}", sub))
        out = []
        for title, p in parts:
            out += [_heading(f"``{title}``", "-"), ".. code-block:: text", ""]
            out += [f"   {line}".rstrip() for line in p.format_help().rstrip().splitlines()] + [""]
        text = "\n".join(out)
    except Exception as exc:  # noqa: BLE001 - becomes a build error under -W
        text = (f".. warning:: the command-line help could not be generated: "
                f"{type(exc).__name__}: {exc}\n")
        _generation_errors.append(f"qtraj.cli.build_parser() failed: {type(exc).__name__}: {exc}")
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    _write(GEN / "cli_help.inc", text, written)


_generation_errors: list[str] = []


def generate() -> None:
    written: set[Path] = set()
    GEN.mkdir(exist_ok=True)
    _copy_tree(ROOT / "examples", GEN / "examples", written, "*.ipynb")
    repro = ROOT / "docs" / "reproduction.md"
    if repro.is_file():
        _copy(repro, GEN / "reproduction" / "reproduction.md", written)
        for sub in ("figures", "data"):
            if (ROOT / "docs" / sub).is_dir():
                _copy_tree(ROOT / "docs" / sub, GEN / "reproduction" / sub, written)
    else:
        _generation_errors.append(f"{repro} not found (run `qtraj reproduce`)")
        _write(GEN / "reproduction" / "reproduction.md",
               "# Reproduction of the paper\n\n`docs/reproduction.md` is missing: run `qtraj reproduce`.\n",
               written)
    for page, title in (("architecture", "Architecture"), ("estimators", "Three fault-tolerant estimators")):
        src = ROOT / "docs" / f"{page}.md"
        if src.is_file():
            _copy(src, GEN / f"{page}.md", written)
        else:
            _generation_errors.append(f"{src} not found")
            _write(GEN / f"{page}.md", f"# {title}\n\n`docs/{page}.md` is missing.\n", written)
    _api_pages(written)
    _cli_help(written)
    # extending.md links the bring-your-own-problem notebook once it exists
    if (ROOT / "examples" / "04_bring_your_own_problem.ipynb").is_file():
        byop = ("The notebook {doc}`/_generated/examples/04_bring_your_own_problem` works a full "
                "example through; the docstring of {py:mod}`qtraj.problems.custom` has another.\n")
    else:
        byop = ("The notebook `examples/04_bring_your_own_problem.ipynb` works a full example "
                "through; the docstring of {py:mod}`qtraj.problems.custom` has another.\n")
    _write(GEN / "byop_notebook.inc", byop, written)
    _prune(written)


generate()


def _report_generation_errors(app: Any) -> None:
    from sphinx.util import logging

    log = logging.getLogger("qtraj.docs")
    for msg in _generation_errors:
        log.warning(msg)


def _drop_inherited_type_doc(app: Any, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    """A constant without a doc comment gets no docstring (not its type's: ``dict()`` -> ...)."""
    if what in ("data", "attribute") and _is_data(obj) and lines:
        own = inspect.getdoc(type(obj))
        if own and "\n".join(lines).strip() == own.strip():
            lines.clear()


def setup(app: Any) -> dict[str, Any]:
    app.connect("builder-inited", _report_generation_errors)
    app.connect("autodoc-process-docstring", _drop_inherited_type_doc)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
