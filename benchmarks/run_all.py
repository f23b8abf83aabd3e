"""Run every benchmark in this folder, one after the other."""

import pathlib
import runpy
import sys

here = pathlib.Path(__file__).parent
for path in sorted(here.glob("bench_*.py")):
    print(f"== {path.name}", flush=True)
    sys.argv = [str(path)]
    try:
        runpy.run_path(str(path), run_name="__main__")
    except SystemExit as exc:
        if exc.code not in (0, None):
            raise
