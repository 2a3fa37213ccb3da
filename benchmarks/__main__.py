"""``python -m benchmarks [--quick] [--out docs/benchmarks.json] [--only accuracy,...]``

Runs the sweeps one after another (never in parallel: the timings would
share the cores) and writes one JSON file with every record, the derived
tables and the seconds each part took.
"""
import argparse
import datetime
import json
import os
import subprocess
import sys

import pympm

from . import Timer, load, quick
from . import accuracy, scaling, stability

PARTS = {"accuracy": accuracy.run_all, "stability": stability.run_all,
         "scaling": scaling.run_all}


def _git():
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if hasattr(x, "item"):  # numpy scalars
        return x.item()
    if isinstance(x, float) and x != x:
        return None
    return x


def _write(path, out):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(_jsonable(out), f, indent=1)
    os.replace(tmp, path)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    ap.add_argument("--quick", action="store_true", default=quick(),
                    help="a handful of points per sweep (also PYMPM_QUICK=1)")
    ap.add_argument("--out", default="docs/benchmarks.json")
    ap.add_argument("--only", default=",".join(PARTS),
                    help="comma-separated parts: " + ", ".join(PARTS))
    a = ap.parse_args(argv)
    parts = [p for p in a.only.split(",") if p]
    for p in parts:
        if p not in PARTS:
            ap.error(f"--only: unknown part {p!r}")

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    out = {"meta": {"date": datetime.datetime.now().isoformat(timespec="seconds"),
                    "git": _git(), "quick": a.quick, "cpus": os.cpu_count(),
                    "openmp": pympm.openmp(), "load_start": load(), "seconds": {}}}
    for p in parts:
        log(f"== {p}")
        with Timer() as t:
            out[p] = PARTS[p](quick=a.quick, log=log)
        out["meta"]["seconds"][p] = t.seconds
        log(f"== {p}: {t.seconds:.1f} s")
        out["meta"]["load_end"] = load()
        _write(a.out, out)  # after every part: a later failure keeps the earlier ones
    log(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
