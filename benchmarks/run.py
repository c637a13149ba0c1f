"""symrail benchmarks: ``python benchmarks/run.py [--quick | --smoke]``.

Measures (see benchmarks/README section of the project README for the table):

1. declaration -> written generated module for the paper vehicle and scaled
   versions (carbody with 8, 32, 128 modes; 4 dampers + 8 springs per bogie);
2. ``frf`` of the generated module vs python-control and a numpy solve loop,
   one parameter set;
3. a 100-set parameter sweep, one batched ``frf`` vs a python-control loop;
4. the floor: the residue sum alone given the eigen-decomposition, and
   writing the output array;
5. peak memory of the sweep and the generated module's import time.

Prints a table with PASS/MISS against the project's targets and writes it as
JSON (default ``benchmarks/results/latest.json``).  The generated module is
loaded fresh from its file on every run (default ``generated/paper_vehicle.py``).
Compared methods are timed interleaved, round after round (``timing.interleaved``),
min and median over the rounds (7 in full and quick mode); the machine's load average
at the start and the end is printed.  2b is the fixed-cost breakdown of one set
(``benchmarks/breakdown.py``); 2c frf's condensed path beside its residue sum
(``benchmarks/condensed.py``), on the module and on larger carbodies; 2d one set of a 200-mode carbody (about 420
states) against python-control (quick and full).
Modes: default (full), ``--quick`` (no 128-mode carbody),
``--smoke`` (tiny sizes, one repeat; keeps the harness from rotting).  ``--study`` adds the
study benchmark of ``benchmarks/study.py`` (throughput locally and on a 2-worker Dask
LocalCluster against the batched frf + PSD floor, peak memory) in the same mode.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import frf_bench  # noqa: E402
from breakdown import breakdown  # noqa: E402
from condensed import compare as condensed_compare  # noqa: E402
from derivation import case, run_case  # noqa: E402
from report import format_report, targets  # noqa: E402
from timing import load_average, load_fresh  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MODES = {
    #          frequencies, sets, repeat, import runs, carbody modes, 2d's carbody modes,
    #          2c's crossover carbodies
    "smoke": dict(n_f=200, n_sets=5, repeat=1, import_runs=1, modes=(), big=None,
                  crossover=()),
    "quick": dict(n_f=3000, n_sets=100, repeat=7, import_runs=7, modes=(8, 32), big=200,
                  crossover=(16, 64)),
    "full": dict(n_f=3000, n_sets=100, repeat=7, import_runs=7, modes=(8, 32, 128), big=200,
                 crossover=(16, 32, 64)),
}
F_MIN, F_MAX = 0.1, 30.0        # [Hz] the reference vehicle's [run] band
SEED = 7


def derivation_cases(mode: str) -> list:
    """The derivation cases of a mode (paper vehicle first, then the scaled ones)."""
    if mode == "smoke":
        return [case("carbody 3 modes, 1 damper + 1 spring", n_modes=3, n_dampers=1,
                     n_springs=1)]
    return ([case("paper_vehicle")]
            + [case(f"carbody {n} modes", n_modes=n) for n in MODES[mode]["modes"]]
            + [case("4 dampers + 8 springs", n_dampers=4, n_springs=8)])


def _growth(cases: list) -> None:
    """Add ``growth`` (time ratio to the previous size) and the log-log ``slope`` in place."""
    series = [c for c in cases if c["n_modes"] is not None]
    for prev, cur in zip(series, series[1:]):
        if prev.get("total") and cur.get("total"):
            cur["growth"] = cur["total"] / prev["total"]
            cur["slope_vs_modes"] = math.log(cur["growth"]) / math.log(cur["n_modes"]
                                                                      / prev["n_modes"])
    base = next((c for c in cases if c["name"] == "paper_vehicle"), None)
    for c in cases:
        if c["n_dampers"] is not None and base and base.get("total") and c.get("total"):
            c["growth"] = c["total"] / base["total"]


def meta(mode: str, module_path: Path, warnings: list) -> dict:
    """Run context: versions, machine, the module and whether its engine is current."""
    import scipy
    import sympy
    engine = (ROOT / "symrail" / "_engine.py")
    text = module_path.read_text(encoding="utf-8")
    current = engine.read_text(encoding="utf-8").rstrip("\n") in text if engine.is_file() else None
    return {"mode": mode, "date": datetime.datetime.now().isoformat(timespec="seconds"),
            "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "sympy": sympy.__version__,
            "machine": f"{platform.machine()} {platform.system()}",
            "cpus": os.cpu_count(), "module": str(module_path),
            "engine_current": current, "module_warnings": warnings,
            "load_average": load_average()}


def run(mode: str, module_path: Path, derive_timeout: float, skip_derivation: bool = False,
        log=print) -> dict:
    """All benchmarks of ``mode``; returns the JSON-ready results dict."""
    cfg = MODES[mode]
    start = time.perf_counter()
    mod, warns = load_fresh(module_path)
    f_hz = np.linspace(F_MIN, F_MAX, cfg["n_f"])
    sets = frf_bench.sweep_sets(mod, cfg["n_sets"], SEED)
    res = {"meta": meta(mode, module_path, warns)}
    log("2. FRF, one parameter set ...")
    res["control"] = frf_bench.control_info(mod, f_hz)
    res["frf"] = frf_bench.single(mod, f_hz, cfg["repeat"])
    log("2b. fixed-cost breakdown of one set ...")
    res["breakdown"] = breakdown(mod, f_hz, cfg["repeat"])
    log("2c. condensed path vs residue sum ...")
    res["condensed"] = condensed_compare(mod, f_hz, cfg["repeat"], cfg["crossover"])
    if cfg["big"]:
        log(f"2d. {cfg['big']}-mode carbody, one set ...")
        res["big"] = frf_bench.big_carbody(cfg["big"], f_hz, cfg["repeat"])
    log("3. parameter sweep ...")
    res["sweep"] = frf_bench.sweep(mod, f_hz, sets, cfg["repeat"])
    res["sweep"]["seed"] = SEED
    log("4. floor ...")
    res["floor"] = {"single": frf_bench.floor(mod, f_hz, None, cfg["repeat"]),
                    "sweep": frf_bench.floor(mod, f_hz, sets, cfg["repeat"])}
    log("5. memory and import time ...")
    res["memory"] = frf_bench.memory(mod, f_hz, sets)
    res["import"] = frf_bench.import_time(module_path, cfg["import_runs"])
    cases = []
    if not skip_derivation:
        for spec in derivation_cases(mode):
            log(f"1. derivation: {spec['name']} ...")
            cases.append(run_case(spec, derive_timeout))
        _growth(cases)
    res["derivation"] = {"timeout_s": derive_timeout, "cases": cases}
    res["meta"]["elapsed_s"] = time.perf_counter() - start
    res["meta"]["load_average_end"] = load_average()
    res["targets"] = targets(res)
    return res


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    return x


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--quick", action="store_true", help="fewer repeats, no 128-mode case")
    group.add_argument("--smoke", action="store_true", help="tiny sizes, one repeat (< 10 s)")
    parser.add_argument("--module", type=Path, default=ROOT / "generated" / "paper_vehicle.py",
                        help="generated module to benchmark (loaded fresh from this file)")
    parser.add_argument("--output", type=Path,
                        default=ROOT / "benchmarks" / "results" / "latest.json",
                        help="where to write the JSON results")
    parser.add_argument("--derive-timeout", type=float, default=None,
                        help="[s] stop a derivation case after this long (default 600, "
                             "smoke 60)")
    parser.add_argument("--skip-derivation", action="store_true",
                        help="only the numeric benchmarks 2-5")
    parser.add_argument("--study", action="store_true",
                        help="also the study benchmark (benchmarks/study.py)")
    parser.add_argument("--readme", action="store_true",
                        help="write the table, unedited, into README.md between its "
                             "benchmark markers (full runs only)")
    args = parser.parse_args(argv)
    if args.readme and (args.quick or args.smoke or args.skip_derivation):
        parser.error("--readme records a full run: drop --quick, --smoke, --skip-derivation")
    mode = "smoke" if args.smoke else "quick" if args.quick else "full"
    timeout = args.derive_timeout or (60.0 if mode == "smoke" else 600.0)
    if not timeout > 0 or not math.isfinite(timeout):
        parser.error(f"--derive-timeout must be finite and > 0 [s], got {timeout}")
    if not args.module.is_file():
        parser.error(f"--module {args.module} does not exist; run `symrail generate` first")
    res = _jsonable(run(mode, args.module.resolve(), timeout, args.skip_derivation,
                        log=lambda m: print(m, file=sys.stderr, flush=True)))
    text = format_report(res)
    if args.study:
        import study as study_bench
        res["study"] = study_bench.measure(
            mode, log=lambda m: print(m, file=sys.stderr, flush=True))
        text += "\n\n" + res["study"]["table"]
    res["table"] = text
    print(text)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(res, indent=2) + "\n", encoding="utf-8")
    print(f"\nwritten {args.output}")
    if args.readme:
        write_readme(ROOT / "README.md", text)
        print(f"written the table into {ROOT / 'README.md'}")
    return 0


README_START = "<!-- benchmarks/run.py --readme: start -->"
README_END = "<!-- benchmarks/run.py --readme: end -->"


def write_readme(path: Path, table: str) -> None:
    """Replace the text between the README's benchmark markers with ``table`` in a code
    block; a README without both markers (once each, in order) is refused, unchanged."""
    text = path.read_text(encoding="utf-8")
    a, b = text.find(README_START), text.find(README_END)
    if a < 0 or b < a or text.count(README_START) != 1 or text.count(README_END) != 1:
        raise SystemExit(f"{path}: needs the markers {README_START!r} and {README_END!r} "
                         f"once each, in that order")
    block = f"{README_START}\n```\n{table}\n```\n"
    path.write_text(text[:a] + block + text[b:], encoding="utf-8")


if __name__ == "__main__":
    sys.exit(main())
