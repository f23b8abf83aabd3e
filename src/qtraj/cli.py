"""The ``qtraj`` command.

    qtraj --version
    qtraj list [--json]
    qtraj solve PRESET [--method auto|exhaustive|random|hybrid|dp|durr-hoyer|quantum-random|quantum-hybrid|exact|branch-and-bound]
                [--levels L] [--nodes n] [--json] [method options: the flags come from qtraj.methods.METHODS]
    qtraj export PRESET --part oracle|diffusion|iterate|search --threshold Y|--input-threshold [--levels L]
                [--oracle table|separable|arithmetic] [--max-value-bits M] --format qasm2|qasm3
                [--dialect standard|braket] -o FILE.qasm
    qtraj export-reference [circuits]
    qtraj decode FILE.json COUNTS.json [--json] [--bit-order msb-first|lsb-first] [--q-y Q] [--top K]
    qtraj reproduce [--out DIR] [--quick] [--seeds S] [--aer-seeds S] [--certify] [--render]
    qtraj resources PRESET [--oracle table|separable|arithmetic] [--estimator builtin,qsharp,qualtran] [--json]
                [--precision EPS] [--cycle-time S] [--error-rate P] [--error-budget B] [--factories K] [--fast] [--levels L]

Exit statuses (every error is one line on stderr, ``qtraj: error: ...``, no traceback):

* 0: done;
* 1: a runtime failure: a file that cannot be written (``cannot write PATH: REASON``:
  permission denied, disk full, ...) or read, or memory exhausted; and ``solve`` when the
  search ends without a feasible state (the summary or the JSON is still printed, with
  ``success: false`` and the message saying so);
* 2: bad usage: an argument out of range or of the wrong type, an unknown preset or
  method, a size refused by qtraj's guards, a malformed input file, an output path that
  cannot be one (its parent is a file, it is a folder, an empty file name, a wrong
  suffix, an existing file qtraj would not replace). Output paths are checked before any
  computing;
* 130: interrupted (Ctrl-C): ``qtraj: interrupted``, also when the interrupt lands
  inside a compiled (numba) kernel;
* 143: terminated (SIGTERM, e.g. ``kill`` or a job scheduler): ``qtraj: terminated``. SIGTERM
  is handled like Ctrl-C: temporary files and staging folders are removed first.

Any other exception is a bug in qtraj and propagates with its traceback (status 1).
Files are written atomically (:mod:`qtraj._io`): a failed or interrupted command leaves
the files that were there untouched.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Any, NoReturn

if TYPE_CHECKING:
    from .methods import Option

EXIT_FAILURE = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143  # 128 + SIGTERM, as a shell reports a process that SIGTERM ended


def _quiet_exit(status: int) -> None:
    """End the process now, without waiting for simulator or worker threads (the resource
    tracker a local Dask cluster starts is told not to warn: :func:`qtraj._cluster.open_client`)."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, not usage + message
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _int_or_list(text: str) -> int | list[int]:
    try:
        parts = [int(p) for p in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer or comma-separated integers, got {text!r}") from None
    return parts[0] if len(parts) == 1 else parts


def _nodes(text: str) -> int | list[float]:
    """An integer is a node count; abscissae are written with commas (one node: ``1.5,``)."""
    try:
        return int(text)
    except ValueError:
        pass
    if "," not in text:
        raise argparse.ArgumentTypeError(
            f"expected a node count (an integer) or comma-separated abscissae (one node at x: 'x,'), got {text!r}")
    try:
        return [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a node count or comma-separated abscissae, got {text!r}") from None


def _overrides(args: argparse.Namespace) -> dict[str, Any]:
    out = {}
    for key in ("levels", "nodes", "degree"):
        v = getattr(args, key, None)
        if v is not None:
            out[key] = v
    return out


def _fmt(v: float) -> str:
    return f"{v:.12g}" if math.isfinite(v) else str(v)


def cmd_list(args: argparse.Namespace) -> int:
    from .problems.registry import list_presets

    rows: list[dict[str, Any]] = []
    for p in list_presets():
        prob = p()
        rep = p.paper
        rows.append({
            "name": p.name,
            "N": prob.space.size,
            "levels": list(prob.space.levels),
            "objective": prob.objective_name,
            "paper_example": rep.example if rep else None,
            "paper_size": rep.size if rep else None,
            "paper_objective": rep.objective if rep else None,
            "description": p.description,
            "overrides": list(p.overrides),
        })
    if args.json:
        print(json.dumps(rows))
        return 0
    print(f"{'preset':<18} {'N':>12}  {'paper reports':<34} description")
    for r in rows:
        print(f"{r['name']:<18} {_fmt_n(r['N']):>12}  {_reported(r):<34} {r['description']}")
    return 0


def _fmt_n(n: int) -> str:
    """A number of states in one notation wherever the command prints one: ``2,825,761`` below
    10^12, ``4.35e+27`` above (:func:`qtraj._limits.fmt_count`)."""
    from ._limits import fmt_count

    return fmt_count(int(n))


def _reported(row: dict[str, Any]) -> str:
    """What the paper reports for a preset: ``Ex. A: time 1.0094...``; the example alone where
    the paper prints no value."""
    if row["paper_example"] is None:
        return ""
    value = row["paper_objective"]
    return f"Ex. {row['paper_example']}" + ("" if value is None else f": {row['objective']} {value}")


def _floats(text: str) -> float | list[float]:
    try:
        parts = [float(p) for p in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number or comma-separated numbers, got {text!r}") from None
    return parts[0] if len(parts) == 1 else parts


_KIND_TYPES: dict[str, Callable[[str], Any]] = {"int": int, "float": float, "str": str, "floats": _floats}


def _method_flags() -> dict[str, list[Option]]:
    """CLI flag -> the options (one per method) it sets, from the method table."""
    from .methods import METHODS

    flags: dict[str, list[Option]] = {}
    for m in METHODS.values():
        for o in m.options:
            if o.flag is not None:
                flags.setdefault(o.flag, []).append(o)
    for flag, opts in flags.items():
        if len({(o.name, o.kind) for o in opts}) != 1:
            raise RuntimeError(f"method table: flag {flag} means different options: {opts}")  # pragma: no cover
    return flags


def _add_method_flags(ps: argparse.ArgumentParser) -> None:
    for flag, opts in _method_flags().items():
        o = opts[0]
        dest = "opt_" + o.name
        users = sorted({m for m, _ in _users(flag)})
        help_ = f"{o.help} [{', '.join(users)}]"
        if o.kind == "bool":
            g = ps.add_mutually_exclusive_group()
            g.add_argument(flag, dest=dest, action="store_true", default=None, help=help_)
            g.add_argument("--no-" + flag[2:], dest=dest, action="store_false", help=f"the opposite of {flag}")
        else:
            ps.add_argument(flag, dest=dest, type=_KIND_TYPES[o.kind], default=None, help=help_,
                            metavar=_metavar(flag, o))


def _metavar(flag: str, o: Option) -> str:
    """The value's name in ``--help``: the flag's own name (``--seed SEED``), a list where the
    option takes comma-separated numbers (``--radius R[,R...]``), its choices (``{cpu,gpu}``)."""
    if o.choices is not None and len({u.choices for _, u in _users(flag)}) == 1:
        return "{" + ",".join(o.choices) + "}"
    name = flag[2:].upper().replace("-", "_")
    return f"{name}[,{name}...]" if o.kind == "floats" else name


def _users(flag: str) -> list[tuple[str, Option]]:
    from .methods import METHODS

    return [(m.name, o) for m in METHODS.values() for o in m.options if o.flag == flag]


def _solve_kwargs(args: argparse.Namespace, method: str) -> dict[str, Any]:
    """The options of ``method`` given on the command line; a flag it does not declare is an error."""
    from .methods import METHODS

    m = METHODS[method]
    by_flag = {o.flag: o for o in m.options if o.flag is not None}
    kw: dict[str, Any] = {}
    for flag, opts in _method_flags().items():
        value = getattr(args, "opt_" + opts[0].name)
        if value is None:
            continue
        if flag not in by_flag:
            takes = ", ".join(sorted(by_flag)) or "no options"
            raise ValueError(f"{flag} does not apply to method {method!r} (it takes {takes})")
        o = by_flag[flag]
        if o.choices is not None and value not in o.choices:
            raise ValueError(f"{flag}: method {method!r} accepts {', '.join(o.choices)}; got {value!r}")
        kw[o.name] = value
    return kw


def noise_model_from_text(text: str) -> Any:
    """``depolarizing:P``: an Aer ``NoiseModel`` with a two-qubit depolarizing error ``P`` on every
    ``cx`` and ``P/10`` on the one-qubit gates ``sx, x`` (``rz`` is noiseless: a virtual
    gate; the circuits are compiled to ``cx, rz, sx, x``)."""
    kind, _, value = text.partition(":")
    if text.lower().startswith("fake_"):
        raise ValueError(f"--noise: a device's noise comes with its routing: use --backend {text} instead")
    if kind != "depolarizing" or not value:
        raise ValueError(f"--noise: expected 'depolarizing:P' with 0 <= P <= 1, got {text!r}")
    try:
        p = float(value)
    except ValueError:
        raise ValueError(f"--noise: expected 'depolarizing:P' with 0 <= P <= 1, got {text!r}") from None
    if not 0.0 <= p <= 1.0:
        raise ValueError(f"--noise: the error rate P must lie in [0, 1], got {p}")
    from qiskit_aer.noise import NoiseModel, depolarizing_error

    model = NoiseModel(basis_gates=["cx", "rz", "sx", "x"])
    model.add_all_qubit_quantum_error(depolarizing_error(p, 2), ["cx"])
    if p > 0:
        model.add_all_qubit_quantum_error(depolarizing_error(p / 10, 1), ["sx", "x"])
    return model


def cmd_solve(args: argparse.Namespace) -> int:
    from .methods import AUTO, METHODS, choose_method, solve
    from .problems.registry import get_problem

    if args.method != AUTO and args.method not in METHODS:
        raise ValueError(f"--method: unknown {args.method!r}; choose from {AUTO}, {', '.join(METHODS)}")
    if args.method != AUTO:
        kwargs = _solve_kwargs(args, args.method)  # a flag the method does not take: refused before the problem is built
    problem = get_problem(args.preset, **_overrides(args))
    auto = None
    if args.method == AUTO:
        args.method, reason = choose_method(problem)
        auto = f"chose {args.method}: {reason}"
        try:
            kwargs = _solve_kwargs(args, args.method)
        except ValueError as exc:
            raise ValueError(f"{exc}; --method auto {auto} (name a --method to use the flag)") from None
    if "noise_model" in kwargs:
        kwargs["noise_model"] = noise_model_from_text(kwargs["noise_model"])
    METHODS[args.method].check(problem, kwargs)
    if args.plot:  # before the search
        if not problem.supports("figures"):
            raise ValueError(f"--plot: no figure defined for problem {problem.name!r}")
        _check_plot_path(args.plot)
        from ._io import check_output_file

        for extra in problem.plot_files(args.plot)[1:]:  # the files written beside it (moon: its panels)
            check_output_file(extra, "--plot", ".png")
    if getattr(args, "cluster", None):
        if "client" not in METHODS[args.method].option_names:
            takes = ", ".join(m.name for m in METHODS.values() if "client" in m.option_names)
            raise ValueError(f"--cluster does not apply to method {args.method!r} (only {takes})")
        from ._cluster import open_client, parse_cluster_spec, require_distributed

        parse_cluster_spec(args.cluster)  # before the search and before Dask starts
        try:
            require_distributed()
        except ImportError as exc:  # one line, naming the extra
            raise ValueError(str(exc)) from None
        with open_client(args.cluster) as client:
            res = solve(problem, args.method, client=client, **kwargs)
    else:
        with _first_run_notice():
            res = solve(problem, args.method, **kwargs)
    if auto is not None:
        res = res.replace(info={**res.info, "method_auto": auto})
    if args.plot:
        from .plotting import plot_result

        files = plot_result(problem, res, args.plot)
        print(f"wrote {', '.join(map(str, files))}", file=sys.stderr)
    if args.json:
        out = res.to_dict()
        out["backend"] = res.info.get("backend")
        if "resources" in res.info:
            out["resources"] = res.info["resources"]
        out["N"] = problem.space.size
        if res.x_grid is not None and res.fun_grid is not None:
            out["grid"] = {"x": list(res.x_grid), "fun": res.fun_grid,
                           "objective": float(problem.objective(res.fun_grid))}
            out["polished"] = {"x": list(res.x), "fun": res.fun, "objective": res.objective}
        ref = problem.reference()
        if ref:
            out["reference_objective"] = ref.get("objective")
        print(json.dumps(out))
        return 0 if res.success else EXIT_FAILURE
    ref = problem.reference()
    print(f"{problem.name}: {args.method} search over N = {_fmt_n(problem.space.size)} states")
    if auto is not None:
        print(f"  method auto    {auto}")
    print(f"  best state     {', '.join(f'{n}={v:.6g}' for n, v in zip(problem.space.names, res.x, strict=True))}")
    print(f"  {problem.objective_name:<14} {_fmt(res.objective)}")
    if res.fun_grid is not None:
        grid_obj = float(problem.objective(res.fun_grid))
        print(f"  grid optimum   {_fmt(grid_obj)} (the best grid state)")
        print(f"  polished       {_fmt(res.objective)} (off the grid; change {res.objective - grid_obj:+.3e})")
    if ref:
        err = 100.0 * (res.objective - ref["objective"]) / ref["objective"]
        print(f"  reference      {_fmt(ref['objective'])} ({ref.get('name', 'continuous optimum')}); error {err:+.4f} %")
    if math.isfinite(res.fun):
        for label, text in problem.report_lines(res.x):
            print(f"  {label:<14} {text}")  # a longer label pushes its value right, never into it
    rep = problem.paper
    if rep is not None and rep.objective is not None:
        print(f"  paper reports  {_fmt(rep.objective)} (Example {rep.example}" + (f", x = {rep.x})" if rep.x else ")"))
    from .result import _breakdown

    print(f"  cost evals     {res.nfev:,}" + _breakdown(res.info.get("cost_evals"), "{:,}")
          + (f"; oracle calls {res.oracle_calls:,}" if res.oracle_calls else ""))
    print(f"  wall time      {res.wall_time_s:.3f} s" + _breakdown(res.info.get("phases_s"), "{:.3f} s"))
    if res.seed is not None:
        print(f"  seed           {res.seed}" + ("" if _seed_given(args) else " (drawn; repeat with --seed)"))
    if res.message:
        print(f"  note           {res.message}")
    return 0 if res.success else EXIT_FAILURE


def _seed_given(args: argparse.Namespace) -> bool:
    return getattr(args, "opt_rng", None) is not None


def _check_plot_path(text: str) -> None:
    """``--plot``: a FILE.png path that can be written (the figures are PNG files, written
    under exactly that name; the moon landing's panels beside it)."""
    from ._io import OutputPathError, check_output_file

    if os.path.isdir(text) or text.endswith(("/", os.sep)):
        check_output_file(text, "--plot")  # refuses the folder
    suffix = ".png" if text.lower().endswith(".png") else os.path.splitext(text)[1].lower()
    if not suffix:
        raise OutputPathError(f"--plot: {text!r} has no suffix; qtraj's figures are PNG: give a FILE.png path")
    if suffix != ".png":
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        types = sorted(FigureCanvasAgg(Figure()).get_supported_filetypes())
        if suffix[1:] in types:
            raise OutputPathError(f"--plot: qtraj's figures are PNG files; give a FILE.png path, got {text!r}")
        raise OutputPathError(f"--plot: matplotlib cannot write {suffix!r} files (it writes {', '.join(types)}); "
                              f"qtraj's figures are PNG: give a FILE.png path, got {text!r}")
    check_output_file(text, "--plot", ".png")


def cmd_export(args: argparse.Namespace) -> int:
    from .problems.registry import get_problem
    from .quantum.qasm import check_export_path, export

    out = args.output
    path, layout = check_export_path(out, "-o", ".qasm")  # before any computing
    problem = get_problem(args.preset, **_overrides(args))
    if args.input_threshold and args.threshold is not None:
        raise ValueError("give --threshold or --input-threshold, not both")
    if args.part != "diffusion" and args.threshold is None and not args.input_threshold:
        raise ValueError(f"--threshold (or --input-threshold) is required for --part {args.part}")
    if args.max_value_bits < 2:
        raise ValueError(f"--max-value-bits: must be >= 2, got {args.max_value_bits}")

    if args.oracle and args.strategy and args.oracle != args.strategy:
        raise ValueError(f"--strategy {args.strategy} and --oracle {args.oracle}: --strategy is the older name of --oracle; "
                         "give one")
    oracle = args.oracle or args.strategy or "auto"
    if oracle == "arithmetic" and args.resolution is not None:
        raise ValueError("--resolution does not apply to --oracle arithmetic (the fixed-point width is the family's)")
    _, rec = export(problem, args.part, args.threshold, strategy=oracle, fmt=args.format,
                    resolution=args.resolution, max_value_bits=args.max_value_bits, rotations=args.rotations,
                    path=out, dialect=args.dialect, input_threshold=args.input_threshold,
                    preset={"name": args.preset, "overrides": _overrides(args)})
    dialect = f" ({args.dialect})" if args.format == "qasm3" else ""
    print(f"wrote {path} and its layout {layout}: {rec['num_qubits']} qubits, {args.part}, {args.format}{dialect}")
    m = rec.get("marked")
    if oracle == "arithmetic":
        if m is not None and args.part != "diffusion":
            print(f"marks {m['count']:,} of {m['states']:,} states: fixed-point cost c(x) < t = {rec['threshold_integer']} "
                  f"(cost below {_fmt(m['quantized_threshold'])}); {m['cost_below_threshold']:,} states cost less than "
                  f"{_fmt(args.threshold)}")
        if args.part != "diffusion":
            gates = ", ".join(f"{k} {v:,}" for k, v in sorted(rec["gates"].items()))
            print(f"gates: {gates}")
    elif m is not None and m["count"] is not None and args.part != "diffusion":
        q = rec["quantization"]
        line = (f"marks {m['count']:,} of {m['states']:,} states: q(x) < q_y = {rec['threshold_integer']}, "
                f"quantized cost below {_fmt(m['quantized_threshold'])}")
        if m["cost_threshold"] is not None:
            line += f" (cost below {_fmt(m['cost_threshold'])})"
        print(line)
        below = m["cost_below_threshold"]
        if m["count"] == 0 or m["count"] == m["states"]:
            print(f"note: the oracle marks {'no' if m['count'] == 0 else 'every'} state", file=sys.stderr)
        if below is not None and below != m["count"]:
            print(f"note: {below:,} states cost less than {_fmt(args.threshold)}, {m['count']:,} are marked: near the "
                  f"threshold the quantization (resolution {_fmt(q['resolution'])}) differs from the costs; "
                  "a finer --resolution or another --threshold separates them", file=sys.stderr)
    elif args.input_threshold:
        r = rec["threshold_input"]
        print(f"threshold: {r['declaration']} ({r['value']})")
    return 0


def cmd_export_reference(args: argparse.Namespace) -> int:
    from ._io import check_output_dir
    from .quantum.qasm import REFERENCE, check_export_path, export_reference

    folder = check_output_dir(args.folder, "folder")  # before any computing
    for stem, *_ in REFERENCE:
        check_export_path(folder / f"{stem}.qasm", "folder")

    for p in export_reference(args.folder):
        print(p)
    return 0


def _read_json(path: str) -> Any:
    """A JSON input file; a missing, non-JSON or non-UTF-8 file, duplicate keys or deep nesting
    is bad usage (``ValueError``; :func:`qtraj._io.read_json`)."""
    from ._io import read_json

    return read_json(path)


def _int_list(v: Any) -> bool:
    return isinstance(v, list) and all(isinstance(q, int) and not isinstance(q, bool) and q >= 0 for q in v)


def _check_layout(rec: Any, path: str) -> dict[str, Any]:
    """The fields of a layout that :func:`~qtraj.quantum.decode.decode_counts` reads, checked."""
    from .quantum.decode import check_layout, verify_pair
    from .quantum.qasm import is_layout

    if not is_layout(rec):
        raise ValueError(f"{path}: not a qtraj layout (the JSON file `qtraj export` writes beside FILE.qasm)")
    check_layout(rec, path)  # strides, values, qubits: a layout that cannot be one
    verify_pair(path, rec)  # the circuit file beside it is the one this layout was written with
    variables = rec.get("variables")
    if not (isinstance(variables, list) and variables and all(
            isinstance(v, dict) and isinstance(v.get("name"), str) and _int_list(v.get("qubits"))
            and isinstance(v.get("values"), list)
            and (isinstance(v.get("states"), list) or (isinstance(v.get("stride"), int) and not isinstance(v["stride"], bool)))
            for v in variables)):
        raise ValueError(f"{path}: malformed layout: 'variables' must be a non-empty list of registers, each with "
                         "name, qubits, values and stride (or states)")
    for key in ("source", "counts", "quantization"):
        if rec.get(key) is not None and not isinstance(rec[key], dict):
            raise ValueError(f"{path}: malformed layout: {key!r} must be a JSON object")
    src = rec.get("source") or {}
    if not isinstance(src.get("preset"), (str, type(None))) or not isinstance(src.get("overrides"), (dict, type(None))):
        raise ValueError(f"{path}: malformed layout: 'source' must name a preset and its overrides (an object)")
    for key in ("num_qubits", "threshold_integer"):
        v = rec.get(key)
        if v is not None and (not isinstance(v, int) or isinstance(v, bool)):
            raise ValueError(f"{path}: malformed layout: {key!r} must be an integer, got {v!r}")
    return dict(rec)


def cmd_decode(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .quantum.decode import decode_counts

    if args.top is not None and args.top < 1:
        raise ValueError(f"--top: must be >= 1, got {args.top}")
    layout_file = args.layout
    if Path(layout_file).suffix != ".json":  # FILE.qasm: the layout beside it
        if not Path(layout_file).is_file():
            raise ValueError(f"{layout_file}: no such file")
        layout_file = str(Path(layout_file).with_suffix(".json"))
    rec = _check_layout(_read_json(layout_file), layout_file)
    counts = _read_json(args.counts)
    if not isinstance(counts, dict):
        raise ValueError(f"{args.counts}: expected a JSON object of bitstrings to shots")
    for k, v in counts.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or (isinstance(v, float) and not v.is_integer()) \
                or v < 0:
            raise ValueError(f"{args.counts}: shots must be non-negative integers, got {v!r} for {k!r}")
    dec = decode_counts(counts, rec, bit_order=args.bit_order, q_y=args.q_y)
    if args.json:
        print(json.dumps(dec.to_dict()))
    else:
        print("\n".join(dec.lines(args.top)))
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce

    for name in ("seeds", "aer_seeds"):
        v = getattr(args, name)
        if v is not None and v < 1:
            raise ValueError(f"--{name.replace('_', '-')}: must be >= 1, got {v}")
    out = args.out or ("build/reproduction-quick" if args.quick else "docs")
    from ._io import check_output_dir, check_output_file, write_file

    if args.render:
        from pathlib import Path

        from .reproduce import render_markdown

        md = check_output_file(Path(out) / "reproduction.md", "--out")
        src = Path(out) / "data" / "reproduction.json"
        if not src.is_file():
            raise ValueError(f"--render: {src} not found; run `qtraj reproduce --out {out}` first")
        data = _read_json(str(src))
        write_file(md, _render_checked(render_markdown, data, str(src)))
        print(f"wrote {md} from {src}", file=sys.stderr)
        return 0
    from .reproduce.compute import OUTPUT_ENTRIES

    check_output_dir(out, "--out", OUTPUT_ENTRIES)  # before any computing
    parts = ["qtraj reproduce"] + (["--quick"] if args.quick else []) + (["--certify"] if args.certify else [])
    if args.seeds is not None:
        parts.append(f"--seeds {args.seeds}")
    if args.aer_seeds is not None:
        parts.append(f"--aer-seeds {args.aer_seeds}")
    reproduce(out, quick=args.quick, seeds=args.seeds, aer_seeds=args.aer_seeds, certify=args.certify,
              progress=args.progress, command=" ".join(parts))
    return 0


#: the sections of ``data/reproduction.json`` and their JSON types
_REPRODUCTION_SECTIONS = {"brachistochrone": dict, "quantum": dict, "isoperimetric": dict, "moon": dict,
                          "discrepancies": list, "figures": dict, "meta": dict}


def _render_checked(render: Callable[[Any], str], data: Any, where: str) -> str:
    """``render(data)`` for reproduction data read from a file: its sections' types checked
    first, and any value the records cannot read (a tampered or truncated file) reported in
    one line naming the file, as bad input (``ValueError``)."""
    if not isinstance(data, dict):
        raise ValueError(f"{where}: expected the JSON object `qtraj reproduce` writes")
    for key, kind in _REPRODUCTION_SECTIONS.items():
        if not isinstance(data.get(key), kind):
            raise ValueError(f"{where}: malformed reproduction data: {key!r} must be a JSON "
                             f"{'object' if kind is dict else 'array'}, got {type(data.get(key)).__name__}")
    if data.get("resources") is not None and not isinstance(data["resources"], dict):
        raise ValueError(f"{where}: malformed reproduction data: 'resources' must be a JSON object or null")
    try:
        return render(data)
    except (TypeError, AttributeError, KeyError, IndexError, ValueError, OverflowError) as exc:
        raise ValueError(f"{where}: malformed reproduction data ({type(exc).__name__}: {_one_line(exc)}); "
                         "regenerate it with `qtraj reproduce`") from None


#: ``qtraj solve`` on a terminal says once, after this many seconds, that a first run also compiles kernels
COMPILE_NOTICE_S = 10.0


def _first_run_notice() -> contextlib.AbstractContextManager[None]:
    """On a terminal: one line if the run is still going after :data:`COMPILE_NOTICE_S` (the
    numba kernels of a family compile on its first run: 10-120 s on 2 shared cores; they are
    cached for every later run, in the package's ``__pycache__`` or, for a read-only install,
    numba's user cache folder)."""
    if not sys.stderr.isatty():
        return contextlib.nullcontext()
    return notice_after(COMPILE_NOTICE_S, f"qtraj: still working after {COMPILE_NOTICE_S:g} s (a problem family's "
                        "first run also compiles its kernels, once: they are cached for later runs)")


#: ``qtraj resources`` says on stderr what it is doing once it has taken this many seconds
RESOURCES_NOTICE_S = 2.0


@contextlib.contextmanager
def notice_after(seconds: float, line: str) -> Iterator[None]:
    """Print ``line`` on stderr if the block is still running after ``seconds`` (once; nothing
    for a quick block), and how long it took once it ends."""
    import threading
    import time

    t0 = time.perf_counter()
    shown = threading.Event()

    def show() -> None:
        shown.set()
        print(line, file=sys.stderr, flush=True)

    timer = threading.Timer(seconds, show)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
        if shown.is_set():
            print(f"qtraj: done in {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)


def cmd_resources(args: argparse.Namespace) -> int:
    from .estimation import estimate_resources
    from .problems.registry import get_problem
    from .quantum.ft_model import FaultTolerantModel

    kw = {k: v for k, v in (("cycle_time_s", args.cycle_time), ("physical_error_rate", args.error_rate),
                            ("error_budget", args.error_budget), ("factories", args.factories)) if v is not None}
    model = FaultTolerantModel(**kw)
    problem = get_problem(args.preset, **_overrides(args))
    work = ("counting the table oracle's gates over every state's cost, timing the classical search and finding the "
            "best two states" + ("" if args.fast else "; --fast counts the table oracle generically instead"))
    with notice_after(RESOURCES_NOTICE_S, f"qtraj: resources {problem.name} (N = {_fmt_n(problem.space.size)}): "
                      f"still working after {RESOURCES_NOTICE_S:g} s: {work}"):
        try:
            est = estimate_resources(problem, args.oracle, precision=args.precision, model=model,
                                     exact_table=not args.fast, estimator=args.estimator,
                                     max_circuit_toffolis=args.max_circuit_toffolis)
        except ImportError as exc:  # an external estimator without its extra: one line, naming the extra
            raise ValueError(str(exc)) from None
    if args.json:
        from .result import to_jsonable

        print(json.dumps(to_jsonable(est.to_dict(), nonfinite="null")))
        return 0
    print("\n".join(est.lines()))
    return 0


_PRESET_HELP = "a preset name (qtraj list shows them all), e.g. paper-A"


def _add_size_flags(parser: argparse.ArgumentParser) -> None:
    """``--levels``, ``--nodes``, ``--degree``: a preset's size overrides."""
    parser.add_argument("--levels", type=_int_or_list, metavar="L[,L...]",
                        help="values per free variable (one int, or one per variable)")
    parser.add_argument("--nodes", type=_nodes, metavar="N|X,X...", help="free nodes: a count, or comma-separated abscissae")
    parser.add_argument("--degree", type=int, metavar="DEGREE", help="polynomial degree (coefficient-space presets)")


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    p = _Parser(prog="qtraj", description="Global trajectory optimization by discrete search, classical and quantum.")
    p.add_argument("--version", action="version", version=f"qtraj {__version__}", help="print the version and exit")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND",
                           title="commands", help="qtraj COMMAND --help for its options")

    pl = sub.add_parser("list", help="presets with N and what the paper reports")
    pl.add_argument("--json", action="store_true", help="print one JSON list of the presets on stdout")
    pl.set_defaults(func=cmd_list)

    ps = sub.add_parser("solve", help="search a preset with one method")
    ps.add_argument("preset", metavar="PRESET", help=_PRESET_HELP)
    ps.add_argument("--method", default="auto", metavar="METHOD", help="auto (the default: an exact method chosen "
                    "from what the problem declares and its size: exhaustive when quick, else dp, exact or "
                    "branch-and-bound), or a method of the method table (qtraj.methods.METHODS): "
                    "exhaustive, random, hybrid, dp, durr-hoyer, quantum-random, quantum-hybrid, exact, branch-and-bound")
    _add_size_flags(ps)
    _add_method_flags(ps)
    ps.add_argument("--cluster", metavar="SPEC", help="run on Dask (the 'cluster' extra): local:N (N worker "
                    "processes, started and closed here) or tcp://HOST:PORT (a running scheduler) "
                    "[exhaustive, branch-and-bound]")
    ps.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    ps.add_argument("--plot", metavar="FILE.png", help="save the result's figures (moon landing: the 2 x 2 figure, and its panels h(t), v(t), h-v, m(t) "
                    "beside it as FILE_h_t.png, FILE_v_t.png, FILE_h_v.png, FILE_m_t.png, replaced if present)")
    ps.set_defaults(func=cmd_solve)

    pe = sub.add_parser("export", help="write a circuit as OpenQASM plus a JSON layout")
    pe.add_argument("preset", metavar="PRESET", help=_PRESET_HELP)
    pe.add_argument("--part", required=True, choices=["oracle", "diffusion", "iterate", "search"],
                    help="the circuit: the threshold oracle, the diffusion, one Grover iterate, or the search circuit "
                    "(state preparation, --rotations iterates, measurement)")
    pe.add_argument("--threshold", type=float, metavar="Y",
                    help="cost Y. The oracle marks exactly the feasible states x with q(x) < q_Y, q(x) the state's "
                    "integer cost (cost(x) ~= offset + resolution * q(x)), q_Y = floor((Y - offset) / resolution + 1/2) "
                    "clamped to [q_lo - 1, q_hi] (inf: every feasible state): the states whose quantized cost is below "
                    "Y rounded to the nearest step. Table strategy: cost(x) < offset + (q_Y - 1/2) * resolution "
                    "(below any saturation); "
                    "separable: each term rounded on its own. Ties, infeasible states, unused codes: never marked. "
                    "The command prints how many states that is")
    pe.add_argument("--input-threshold", action="store_true", dest="input_threshold",
                    help="leave the threshold open: the OpenQASM 3 file declares `input float[64] q_y;` "
                    "(give the integer q_Y when running it), so one file serves every round")
    _add_size_flags(pe)
    pe.add_argument("--oracle", choices=["table", "separable", "arithmetic", "auto"],
                    help="threshold oracle: table, separable, arithmetic (the family's reversible cost circuit in X, CX, "
                    "CCX and CZ; the threshold an X-loaded register) or auto (default)")
    pe.add_argument("--strategy", choices=["table", "separable", "arithmetic", "auto"], help="the older name of --oracle")
    pe.add_argument("--resolution", type=float, metavar="RESOLUTION", help="cost units per integer step (default: automatic)")
    pe.add_argument("--max-value-bits", type=int, default=7, dest="max_value_bits", metavar="BITS",
                    help="value qubits the automatic resolution aims at (default 7)")
    pe.add_argument("--rotations", type=int, default=1, metavar="R", help="Grover iterates in --part search (default 1)")
    pe.add_argument("--format", choices=["qasm2", "qasm3"], default="qasm3", help="OpenQASM version (default qasm3)")
    pe.add_argument("--dialect", choices=["standard", "braket"], default="standard",
                    help="OpenQASM 3 dialect: standard (stdgates.inc: Qiskit, the reference parser) or braket "
                    "(Amazon Braket's built-in gates, no include); the JSON layout is the same but for its file_sha256")
    pe.add_argument("-o", "--output", required=True, metavar="FILE.qasm", help="the circuit file (FILE.json, its "
                    "layout, is written beside it)")
    pe.set_defaults(func=cmd_export)

    pp = sub.add_parser("reproduce", help="regenerate the paper's tables and figures (docs/reproduction.md)")
    pp.add_argument("--out", metavar="DIR", help="output folder (default: docs; with --quick: build/reproduction-quick)")
    pp.add_argument("--quick", action="store_true", help="reduced run: 20 seeds, no paper-H exhaustive search (a few minutes)")
    pp.add_argument("--seeds", type=int, metavar="S", help="seeds per stochastic row (default 100; --quick 20)")
    pp.add_argument("--aer-seeds", type=int, dest="aer_seeds", metavar="S", help="seeds for the gate-level Aer rows (default 100; --quick 10)")
    pp.add_argument("--certify", action="store_true", help="also rerun the certified branch and bound of Example I (~25 min)")
    pp.add_argument("--render", action="store_true",
                    help="only rewrite OUT/reproduction.md from OUT/data/reproduction.json (no computation)")
    pp.add_argument("--no-progress", dest="progress", action="store_false", default=True,
                    help="no progress lines on stderr")
    pp.set_defaults(func=cmd_reproduce)

    pq = sub.add_parser("resources", help="fault-tolerant resources of Dürr–Høyer per oracle family, beside the classical time")
    pq.add_argument("preset", metavar="PRESET", help=_PRESET_HELP)
    pq.add_argument("--oracle", metavar="FAMILY", help="one oracle family: table, separable or arithmetic (default: all three)")
    _add_size_flags(pq)
    pq.add_argument("--precision", type=float, metavar="EPS",
                    help="synthesis error per arbitrary rotation (default: the error budget's synthesis share over the run's rotations)")
    pq.add_argument("--cycle-time", type=float, dest="cycle_time", metavar="S", help="surface-code cycle time in seconds (default 1e-6)")
    pq.add_argument("--error-rate", type=float, dest="error_rate", metavar="P", help="physical error rate (default 1e-3)")
    pq.add_argument("--error-budget", type=float, dest="error_budget", metavar="B",
                    help="allowed failure probability of one run (default 1e-2)")
    pq.add_argument("--factories", type=int, metavar="K", help="magic-state factories in parallel (default 1)")
    pq.add_argument("--fast", action="store_true",
                    help="count the table oracle generically (every parity active: an upper bound) instead of tabulating it")
    pq.add_argument("--estimator", default="builtin", metavar="NAME[,NAME]",
                    help="fault-tolerant estimators of the run, side by side: builtin (qtraj's model, always), qsharp "
                    "(the Azure Quantum Resource Estimator, local) and qualtran (Qualtran's Gidney-Fowler model); "
                    "the last two need the 'estimators' extra")
    pq.add_argument("--max-circuit-toffolis", type=float, default=4e5, dest="max_circuit_toffolis", metavar="N",
                    help="arithmetic oracle: build and count the family's circuit where the cost model prices it at no "
                    "more than N Toffolis (default 4e5: paper-A up to --levels 4 --nodes 2); beyond, the model")
    pq.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    pq.set_defaults(func=cmd_resources)

    pr = sub.add_parser("export-reference", help="regenerate the reference circuits (circuits/)")
    pr.add_argument("folder", nargs="?", default="circuits", metavar="FOLDER",
                    help="where to write them (default: circuits)")
    pr.set_defaults(func=cmd_export_reference)

    pd = sub.add_parser("decode", help="decode measured counts with an exported file's JSON layout")
    pd.add_argument("layout", metavar="FILE.json", help="the layout `qtraj export` wrote beside FILE.qasm")
    pd.add_argument("counts", metavar="COUNTS.json",
                    help="a JSON object of bitstrings to shots, in the layout's bit order (counts.bit_order)")
    pd.add_argument("--bit-order", choices=["msb-first", "lsb-first"], dest="bit_order",
                    help="override the layout's bit order (lsb-first: Braket's measurement_counts)")
    pd.add_argument("--q-y", type=int, dest="q_y", metavar="Q", help="the integer threshold a file exported with --input-threshold ran with")
    pd.add_argument("--top", type=int, metavar="K", help="print only the K most frequent codes")
    pd.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    pd.set_defaults(func=cmd_decode)
    return p


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _os_error_line(exc: OSError) -> str:
    from ._io import WriteError

    if isinstance(exc, WriteError):
        return str(exc)
    if exc.filename is not None and exc.strerror:
        return f"{exc.filename}: {exc.strerror}"
    return _one_line(exc)


def _close_progress_bars() -> None:
    """End the line of any progress bar an interrupted search left open (tqdm's open bars)."""
    tqdm_module = sys.modules.get("tqdm")
    for bar in list(getattr(getattr(tqdm_module, "tqdm", None), "_instances", ())):
        try:
            bar.close()
        except Exception:  # a bar that cannot close must not hide the interrupt
            pass


def _negative_values(argv: Sequence[str]) -> list[str]:
    """``--flag -1e-3`` as ``--flag=-1e-3``: a negative number after a long option is its value.

    argparse takes ``-1e-3``, ``-inf`` or ``-1,2`` for an option (only plain ``-5`` and ``-0.5``
    count as numbers for it); no qtraj option or preset name looks like a number.
    """
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else None
        if a.startswith("--") and "=" not in a and a != "--" and nxt is not None and nxt.startswith("-") \
                and _is_number_list(nxt):
            out.append(f"{a}={nxt}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def _is_number_list(text: str) -> bool:
    try:
        for p in text.split(","):
            float(p)
    except ValueError:
        return False
    return True


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``qtraj`` command; returns its exit status (see the module docstring)."""
    from ._interrupt import Terminated, interrupt_of, received_signal, terminate_as_interrupt

    if argv is None:  # the command itself: SIGTERM ends it like Ctrl-C (cleanup runs), with status 143
        terminate_as_interrupt()
    try:
        parser = build_parser()
        args = parser.parse_args(_negative_values(list(sys.argv[1:] if argv is None else argv)))
        return int(args.func(args) or 0)
    except (SystemExit, GeneratorExit):
        raise
    except BaseException as exc:
        # also numba's SystemError with the KeyboardInterrupt in its chain, and whatever a library
        # made of a signal the command received (Qiskit's TranspilerError during synthesis)
        kb = interrupt_of(exc) or (received_signal() if argv is None else None)
        if kb is not None:
            _close_progress_bars()
            term = isinstance(kb, Terminated)
            print("qtraj: terminated" if term else "qtraj: interrupted", file=sys.stderr)
            status = EXIT_TERMINATED if term else EXIT_INTERRUPTED
            if argv is None:  # the command itself: end now, without waiting for simulator threads
                _quiet_exit(status)
            return status
        if isinstance(exc, ValueError):  # bad usage (ArgumentTypeError, SizeLimitError, OutputPathError, ...)
            print(f"qtraj: error: {_one_line(exc)}", file=sys.stderr)
            return EXIT_USAGE
        if isinstance(exc, BrokenPipeError):  # stdout closed early (`qtraj list | head -1`)
            try:
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
            except (OSError, ValueError):
                pass
            return EXIT_FAILURE
        if isinstance(exc, OSError):
            print(f"qtraj: error: {_os_error_line(exc)}", file=sys.stderr)
            return EXIT_FAILURE
        if isinstance(exc, MemoryError):
            print("qtraj: error: out of memory" + (f" ({_one_line(exc)})" if str(exc).strip() else ""), file=sys.stderr)
            return EXIT_FAILURE
        raise  # anything else is a bug: its traceback


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
