"""The ``pympm`` command (also ``python -m pympm``).

::

    pympm run scene.toml [--output run.h5] [--threads N] [--quiet]
                         [--checkpoint run.ck.h5] [--resume]
    pympm bench [--particles N] [--interp ugimp] [--threads N] ...
    pympm convert run.h5 out.vtu [--step S] [--threads N]

User errors (a missing file, a bad TOML value, a failure reported by the
core) print one line ``pympm: ...`` on stderr, without a traceback, and exit
with status 1; an interrupt (Ctrl-C) exits with 130.
"""
import argparse
import json
import os
import sys

__all__ = ["main"]

# Errors a user can cause by what they pass: reported in one line.  Anything
# else is a bug in pympm and keeps its traceback.
USER_ERRORS = (OSError, ValueError, TypeError, KeyError)


def _threads(text):
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}")
    return n


def cmd_run(args):
    from .scene_file import load_scene
    from .sim import Simulation
    if not os.path.isfile(args.scene):
        raise FileNotFoundError(f"{args.scene}: no such scene file")
    scene, opts = load_scene(args.scene)
    if args.threads is not None:
        scene.solver["threads"] = args.threads
    checkpoint = args.checkpoint if args.checkpoint is not None else opts.get("checkpoint")
    resumed = bool(args.resume and checkpoint and os.path.isfile(checkpoint))
    if args.resume and not checkpoint:
        raise ValueError("--resume: the scene's [run] table names no checkpoint and no "
                         "--checkpoint was given")
    # resumed: the stored simulation continues (the scene file gives only the
    # [run] options); else a fresh one from the scene
    sim = Simulation.resume(checkpoint, threads=args.threads) if resumed else scene.build()
    output = args.output if args.output is not None else opts.get("output")
    kw = {"every": int(opts.get("every", 0)), "output": output,
          "stop_ratio": float(opts.get("stop_ratio", 0.0)),
          "max_energy_growth": float(opts.get("max_energy_growth", 0.0)),
          "progress": not args.quiet, "checkpoint": checkpoint,
          "checkpoint_every": int(opts.get("checkpoint_every", 0)), "append": resumed}
    if "t_end" in opts:
        done = sim.run_until(float(opts["t_end"]), **kw)
    else:
        done = sim.run(max(int(opts.get("steps", 0)) - sim.step, 0), **kw)
    e = sim.energy()
    print(json.dumps({"steps": done, "step": sim.step, "time": sim.time, "particles": sim.n,
                      "kinetic": e["kinetic"], "strain": e["strain"], "output": output,
                      "resumed": resumed}))
    return 0


def cmd_bench(args):
    from . import bench
    return bench.main(args)


def cmd_convert(args):
    from . import io
    if not os.path.isfile(args.run):
        raise FileNotFoundError(f"{args.run}: no such run file")
    io.export(args.run, args.out, step=args.step)
    print(json.dumps({"run": args.run, "output": args.out, "step": args.step}))
    return 0


def parser(prog="pympm"):
    from .bench import MATERIALS
    from .grid import INTERPS
    ap = argparse.ArgumentParser(prog=prog, description="pympm: material point method")
    sub = ap.add_subparsers(dest="command", required=True)
    threads = {"type": _threads, "metavar": "N"}

    r = sub.add_parser("run", help="run a TOML scene file; prints one JSON line")
    r.add_argument("scene", help="TOML scene file")
    r.add_argument("--output", "-o", help="HDF5 output file (overrides [run].output)")
    r.add_argument("--threads", default=None, **threads,
                   help="OpenMP threads (overrides [solver].threads; 0 = OpenMP default)")
    r.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    r.add_argument("--checkpoint", help="checkpoint file (overrides [run].checkpoint)")
    r.add_argument("--resume", action="store_true",
                   help="continue from the checkpoint if it exists (bit for bit the "
                        "uninterrupted run; the output file is continued)")
    r.set_defaults(func=cmd_run)

    b = sub.add_parser("bench", help="time the standard block (elastic, sand or clay); "
                                     "prints one JSON line")
    b.add_argument("--particles", type=int, default=100000, help="about this many particles")
    b.add_argument("--steps", type=int, default=None,
                   help="timed steps (default: about 1-2 s of work)")
    b.add_argument("--interp", choices=INTERPS, default="mpm")
    b.add_argument("--threads", default=0, **threads, help="OpenMP threads, 0 = default")
    b.add_argument("--scheme", choices=("usf", "usl", "musl"), default="usf")
    b.add_argument("--bodies", type=int, default=1,
                   help="cut the block into this many layers with contact between them")
    b.add_argument("--material", choices=tuple(MATERIALS), default="elastic",
                   help="elastic block (default), or the seed's sand or clay, (nearly) "
                        "fully plastic")
    b.add_argument("--fbar", action="store_true",
                   help="F-bar averaging of the volumetric deformation (solver key fbar)")
    b.add_argument("--transfer", default="flip",
                   help="velocity transfer: flip, apic or tpic; a comma list (flip,apic) "
                        "times them in turn, interleaved, --rounds times each")
    b.add_argument("--rounds", type=int, default=3,
                   help="runs of each transfer of a --transfer list (default 3)")
    b.set_defaults(func=cmd_bench)

    c = sub.add_parser("convert", help="write one snapshot of an HDF5 run as VTU or legacy VTK "
                                       "(through meshio)")
    c.add_argument("run", help="HDF5 run file")
    c.add_argument("out", help="output file (.vtu or .vtk)")
    c.add_argument("--step", type=int, default=None, help="step to convert (default: the last)")
    c.add_argument("--threads", default=None, **threads,
                   help="accepted like every subcommand's; the conversion runs on one thread")
    c.set_defaults(func=cmd_convert)
    return ap


def main(argv=None, prog="pympm"):
    """Run the command line; returns the exit status."""
    args = parser(prog).parse_args(argv)
    from ._core import MpmError
    try:
        return args.func(args)
    except MpmError as exc:
        print(f"pympm: {type(exc).__name__}: {exc}", file=sys.stderr)
    except NotImplementedError as exc:
        print(f"pympm: {exc}", file=sys.stderr)
    except USER_ERRORS as exc:
        msg = str(exc).strip() or type(exc).__name__
        print(f"pympm: {msg.splitlines()[0]}", file=sys.stderr)
    except KeyboardInterrupt:
        print("pympm: interrupted", file=sys.stderr)
        return 130
    return 1


def console():
    """Entry point of the ``pympm`` console script."""
    sys.exit(main())
