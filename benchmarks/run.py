"""Run every ``benchmarks/bench_*.py`` (each defines ``main() -> list[str]`` of result lines).

Each benchmark measures flexpkm against a baseline in the same run and prints the ratio,
so the numbers stay meaningful on a noisy machine.  Usage: ``make bench`` or
``python benchmarks/run.py [NAME ...]``.
"""

from __future__ import annotations

import importlib.util
import sys
import time
from pathlib import Path


def main(argv: list[str]) -> int:
    here = Path(__file__).parent
    files = sorted(here.glob("bench_*.py"))
    if argv:
        files = [f for f in files if any(a in f.stem for a in argv)]
    failed = 0
    for f in files:
        spec = importlib.util.spec_from_file_location(f.stem, f)
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        print(f"== {f.stem}", flush=True)
        t0 = time.perf_counter()
        ok = mod.main()
        missed = "" if ok is not False else "  GOAL MISSED"
        print(f"   ({time.perf_counter() - t0:.1f} s wall){missed}", flush=True)
        failed += ok is False
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
