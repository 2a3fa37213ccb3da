"""Property-based tests (hypothesis): generated scenes, solver settings, TOML
scene files and API call sequences, valid and invalid.

Every generated case is valid or has exactly one bad parameter.  A valid case
must build and run a few steps; an invalid one must raise a pympm error
(``MpmError``) whose message names the bad parameter.  Anything else is a
defect: another exception type (a raw ValueError or TypeError from a
conversion), a pympm error that does not name the parameter, or a bad value
accepted silently.  Crashes end the process (faulthandler prints the stack);
a hang ends it after HANG_S seconds (``faulthandler.dump_traceback_later``).

The valid ranges keep a run of a few steps physically safe: the body sits
two cells inside the box, dt is a Courant fraction of h / (c + |v|), and the
speeds move a particle by at most a fifth of a cell.

Profiles (environment variable PYMPM_FUZZ): "ci" (default, part of
``make test``, about 10 s) and "fuzz" (``make fuzz``, >= 20 000 examples in
all); both derandomized (a fixed seed), so a failure repeats.  With "fuzz" the
tests record every defect instead of stopping at the first, and print the
tally (tried / clear errors / other exceptions / unnamed / silent) at the end;
the run fails if any defect was seen.
"""
import contextlib
import faulthandler
import io
import json
import math
import os
import sys
from collections import Counter

import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis import given

import pympm
from pympm import cli, geometry

PROFILE = os.environ.get("PYMPM_FUZZ", "ci")
#: examples per test: ci, fuzz (3 x 8 500 with fuzz, plus test_constructors,
#: which runs out of distinct values first); PYMPM_FUZZ_EXAMPLES overrides
EXAMPLES = int(os.environ.get("PYMPM_FUZZ_EXAMPLES", {"ci": 60, "fuzz": 8500}[PROFILE]))
HANG_S = 120.0
TALLY_ONLY = PROFILE == "fuzz"
_COMMON = dict(derandomize=True, deadline=None, database=None, print_blob=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                      HealthCheck.filter_too_much],
               max_examples=EXAMPLES)
settings.register_profile("ci", **_COMMON)
settings.register_profile("fuzz", **_COMMON)
FUZZ = settings.get_profile(PROFILE)

#: outcome -> count, over all tests of the module
TALLY = Counter()
#: (test, parameter, value, what happened), one entry per distinct defect
DEFECTS = {}

NAN, INF = float("nan"), float("inf")
HUGE = 2 ** 63          # one past int64
HUGER = 10 ** 400       # beyond float


# ------------------------------------------------------------------ value strategies
def reals(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


NOT_A_NUMBER = [NAN, INF, -INF, "x", None, [1.0], HUGER]
NOT_A_COUNT = [1.5, NAN, INF, "3", None, HUGE, 2 ** 70, [2]]
NOT_A_NUMBER_OR_NONE = [v for v in NOT_A_NUMBER if v is not None]


def bad(*extra, base=NOT_A_NUMBER):
    return st.sampled_from(list(extra) + base)


# ------------------------------------------------------------------ scene cases
@st.composite
def scenes(draw, invalid=True):
    """(case, bad): a nested dict laid out as a TOML scene file, and the
    (table, key) of its one bad parameter or None."""
    h = draw(reals(0.05, 2.0))
    nx, ny = draw(st.integers(8, 20)), draw(st.integers(8, 20))
    origin = [draw(reals(-100, 100)), draw(reals(-100, 100))]
    sides = draw(st.lists(st.sampled_from(["xmin", "xmax", "ymin", "ymax", "left", "right",
                                           "bottom", "top"]), unique_by=lambda s: {
        "left": "xmin", "right": "xmax", "bottom": "ymin", "top": "ymax"}.get(s, s), max_size=4))
    bc = {s: draw(st.sampled_from(["free", "fixed", "slip", "friction"])) for s in sides}
    grid = {"origin": origin, "h": h, "nx": nx, "ny": ny}
    if bc:
        grid["bc"] = bc
    fric = [s for s, k in bc.items() if k == "friction"]
    if fric and draw(st.booleans()):
        grid["wall_mu"] = {s: draw(reals(0, 1)) for s in fric}

    kind = draw(st.sampled_from(["elastic", "mohr-coulomb"]))
    E, nu, rho = draw(reals(1e3, 1e8)), draw(reals(-0.9, 0.49)), draw(reals(10, 1e4))
    mat = {"name": "m", "kind": kind, "E": E, "nu": nu, "rho": rho}
    if kind == "mohr-coulomb":
        phi = draw(reals(0, 60))
        mat.update(c=draw(reals(1.0, 1e5)), phi=phi, psi=draw(reals(0, phi)))
        if draw(st.booleans()):
            e0 = draw(reals(0.3, 1.0))
            mat.update(e0=e0, e_max=draw(st.sampled_from([0.0, e0 + 0.5])))
    c = pympm.Elastic(E, nu, rho).wave_speed()

    u = draw(reals(0.0, 0.05))            # particle speed / wave speed
    ang = draw(reals(0, 2 * math.pi))
    vel = [u * c * math.cos(ang), u * c * math.sin(ang)]
    courant = draw(reals(0.01, 0.3))
    solver = {"interp": draw(st.sampled_from(pympm.grid.INTERPS)),
              "scheme": draw(st.sampled_from(["usf", "usl", "musl"])),
              "pic": draw(reals(0, 1)), "gravity": [draw(reals(-20, 20)), draw(reals(-20, 20))],
              "damping": draw(reals(0, 0.99)), "mass_tol": draw(reals(0, 1e-2)),
              "threads": draw(st.sampled_from([0, 1, 2])), "n_state": draw(st.integers(0, 8))}
    auto = draw(st.booleans())
    if auto:
        solver["dt"] = "auto"
        solver["courant"] = courant
        if draw(st.booleans()):
            solver["dt_max"] = courant * h / (c * (1 + u))
    else:
        solver["dt"] = courant * h / (c * (1 + u))

    # bodies: one or two rectangles stacked in y, two cells inside the box
    i0, w = draw(st.integers(0, nx - 8)), draw(st.integers(1, 3))
    j0 = draw(st.integers(0, ny - 8))
    nbody = draw(st.integers(1, 2))
    ids = draw(st.lists(st.integers(0, 31), min_size=nbody, max_size=nbody, unique=True))
    bodies, y = [], origin[1] + h * (2 + j0)
    for b in range(nbody):
        x0 = origin[0] + h * (2 + i0)
        body = {"shape": "rectangle", "x0": x0, "y0": y, "x1": x0 + h * w, "y1": y + h,
                "ppc": draw(st.integers(1, 3)), "material": "m", "velocity": vel, "id": ids[b]}
        if draw(st.booleans()):
            s = E * 1e-4
            body["stress"] = [draw(reals(-s, s)) for _ in range(3)] + [draw(reals(-s, s))]
        bodies.append(body)
        y += h
    case = {"grid": grid, "solver": solver, "material": [mat], "body": bodies,
            "run": {"steps": draw(st.integers(0, 4)), "every": draw(st.integers(0, 3))}}
    if case["run"]["every"] and draw(st.booleans()):
        case["run"]["stop_ratio"] = draw(reals(0, 1))
    if nbody == 2 and draw(st.booleans()):
        detect = draw(st.sampled_from(["domains", "velocity"]))
        contact = {"friction": draw(reals(0, 1)), "detect": detect,
                   "normals": draw(st.sampled_from(sorted(pympm.contact.NORMALS))),
                   "min_share": draw(reals(0, 0.49)),
                   "order": draw(st.permutations(ids)),
                   "pairs": {f"{ids[0]},{ids[1]}": draw(reals(0, 1))}}
        if detect == "velocity":
            contact["gap"] = draw(reals(0, 2))
        case["contact"] = contact

    if not invalid or draw(st.integers(0, 9)) == 0:
        return case, None
    # one bad parameter
    options = [
        ("grid", "origin", bad([NAN, 0.0], [0.0, INF], [1.0, 2.0, 3.0], "ab", base=[])),
        ("grid", "h", bad(0.0, -0.1)),
        ("grid", "nx", bad(0, -3, 10 ** 9, base=NOT_A_COUNT)),   # 1e9 x 8 cells: too large
        ("grid", "ny", bad(0, -1, base=NOT_A_COUNT)),
        ("grid", "bc", bad({"north": "fixed"}, {"ymin": "sticky"}, {"ymin": 1}, {"ymin": [1]},
                           ["ymin"], "ymin", base=[])),
        ("solver", "interp", bad("linear", "gauss5", 3, None, ["mpm"], base=[])),
        ("solver", "scheme", bad("rk4", 0, None, base=[])),
        ("solver", "dt", bad(0.0, -1e-4, "fast")),
        ("solver", "pic", bad(-0.1, 1.5)),
        ("solver", "damping", bad(-0.1, 1.0)),
        ("solver", "mass_tol", bad(-1.0)),
        ("solver", "gravity", bad([NAN, 0.0], [0.0, INF], [1.0], [1.0, 2.0, 3.0], "down", 5.0,
                                  None, base=[])),
        ("solver", "threads", bad(-1, 1025, base=NOT_A_COUNT)),
        ("solver", "n_state", bad(-1, 65, base=NOT_A_COUNT)),
        ("material", "E", bad(0.0, -1.0)),
        ("material", "nu", bad(0.5, 0.7, -1.0, -1.5)),
        ("material", "rho", bad(0.0, -1.0)),
        ("body", "ppc", bad(0, -1, base=NOT_A_COUNT)),
        ("body", "velocity", bad([NAN, 0.0], [INF, 0.0], [1.0, 2.0, 3.0], "fast", base=[])),
        ("body", "stress", bad([NAN, 0, 0, 0], [1.0, 2.0, 3.0], "x", base=[])),
        ("body", "id", bad(-1, 32, base=NOT_A_COUNT)),
        ("run", "steps", bad(-1, base=NOT_A_COUNT)),
        ("run", "every", bad(-1, base=NOT_A_COUNT)),
        ("run", "stop_ratio", bad(-1.0)),
        ("run", "max_energy_growth", bad(-1.0)),
    ]
    if auto:
        options += [("solver", "courant", bad(0.0, -0.1, 2.5, base=NOT_A_NUMBER_OR_NONE)),
                    ("solver", "dt_max", bad(0.0, -1.0, base=NOT_A_NUMBER_OR_NONE))]
    else:
        options.append(("solver", "dt_max", st.just(1e-3)))   # only with dt = "auto"
    if kind == "mohr-coulomb":
        options += [("material", "c", bad(-1.0)), ("material", "phi", bad(-1.0, 90.0, 100.0)),
                    ("material", "psi", bad(-1.0, mat["phi"] + 5.0)),
                    ("material", "e0", bad(-0.1)),
                    ("material", "e_max", bad(-1.0, mat.get("e0", 0.5)))]
    if fric:
        options.append(("grid", "wall_mu", st.sampled_from(
            [{fric[0]: v} for v in (-1.0, NAN, INF, "x", None, [0.1])])))
    named = {pympm.grid.SIDE_ALIASES.get(s, s) for s in bc}
    free = [s for s in ("xmin", "xmax", "ymin", "ymax") if s not in named]
    if free:
        options.append(("grid", "wall_mu", st.just({free[0]: 0.3})))  # not a friction side
    if "contact" in case:
        options += [("contact", "friction", bad(-0.1)),
                    ("contact", "min_share", bad(-0.1, 0.5)),
                    ("contact", "normals", bad("bogus", 3, None, base=[])),
                    ("contact", "detect", bad("bogus", 3, None, base=[])),
                    ("contact", "order", bad([ids[0], ids[0]], [-1], [32], [1.5], ["x"],
                                             [HUGE], base=[])),
                    ("contact", "pairs", bad({f"{ids[0]},{ids[1]}": -1.0},
                                             {f"{ids[0]},{ids[1]}": NAN},
                                             {f"{ids[0]},32": 0.5}, {"ab": 0.5}, base=[]))]
        if case["contact"]["detect"] == "domains":
            options.append(("contact", "gap", st.just(1.0)))   # only with detect = "velocity"
        else:
            options.append(("contact", "gap", bad(-1.0)))
    table, key, values = draw(st.sampled_from(options))
    value = draw(values)
    target = case[table][0] if table in ("material", "body") else case[table]
    target[key] = value
    return case, (table, key)


#: words a message may use for a parameter besides its own name
ALIASES = {
    "nx": ("cells",), "ny": ("cells",), "E": ("young",), "nu": ("poisson",),
    "bc": ("side", "condition"), "wall_mu": ("friction",), "phi": ("friction angle",),
    "psi": ("dilation",), "id": ("body",), "stop_ratio": ("every",),
    "max_energy_growth": ("every",), "dt_max": ("dt",), "c": ("cohesion",),
    "pos": ("outside", "position"), "F": ("det f", "deformation gradient"),
}


def names(key, message):
    m = message.lower()
    return any(w.lower() in m for w in (key,) + ALIASES.get(key, ()))


#: defects found and left for later: (parameter, outcome) -> what happens
KNOWN = {}


def record(test, bad, outcome, exc=None, value=None):
    """Count an outcome; a defect fails at once (ci) or is kept (fuzz)."""
    TALLY["tried"] += 1
    if bad is not None and (bad[1], outcome) in KNOWN:
        outcome = "known"
    TALLY[outcome] += 1
    if outcome in ("ran", "clear", "known"):
        return
    key = (test, bad[1] if bad else None, outcome,
           type(exc).__name__ if exc is not None else None)
    text = (f"{test}: {outcome}: parameter {bad[1] if bad else None!r} = {value!r}: "
            f"{type(exc).__name__ + ': ' + str(exc) if exc is not None else 'accepted'}")
    DEFECTS.setdefault(key, text)
    if not TALLY_ONLY:
        raise AssertionError(text) from exc


PHYSICAL = (pympm.BoundsError, pympm.JacobianError, pympm.NonFiniteError, pympm.UnstableError)


def judge(test, bad, value, action):
    """Run ``action``; classify as ran / clear / other / unnamed / silent / refused."""
    faulthandler.dump_traceback_later(HANG_S, exit=True)
    try:
        action()
    except pympm.MpmError as exc:
        if bad is None and isinstance(exc, PHYSICAL):
            # valid input whose motion fails (a point leaves the box, F
            # inverts): reported with its step and particle, as it must be
            record(test, bad, "ran", exc, value)
        elif bad is None:
            record(test, bad, "refused", exc, value)
        elif names(bad[1], str(exc)):
            record(test, bad, "clear", exc, value)
        else:
            record(test, bad, "unnamed", exc, value)
    except Exception as exc:  # noqa: BLE001 - any other type is the defect sought
        record(test, bad, "other", exc, value)
    else:
        record(test, bad, "silent" if bad is not None else "ran", None, value)
    finally:
        faulthandler.cancel_dump_traceback_later()


def _run_opts(run):
    return {k: v for k, v in run.items()}


def build_api(case):
    """The case through the Python API: Grid, Scene, materials, bodies, Contact."""
    g = case["grid"]
    grid = pympm.Grid(g["origin"], g["h"], g["nx"], g["ny"], g.get("bc"), g.get("wall_mu"))
    s = dict(case["solver"])
    contact = None
    if "contact" in case:
        c = dict(case["contact"])
        pairs = {}
        for k, mu in c.pop("pairs").items():
            a, _, b = k.partition(",")
            pairs[(a, b) if not (a.isdigit() and b.isdigit()) else (int(a), int(b))] = mu
        contact = pympm.Contact(pairs=pairs, **c)
    scene = pympm.Scene(grid, dt=s.pop("dt"), contact=contact, **s)
    m = dict(case["material"][0])
    del m["name"]
    mat = pympm.materials.from_dict(m)
    for b in case["body"]:
        ps = geometry.rectangle(b["x0"], b["y0"], b["x1"], b["y1"], h=g["h"], ppc=b["ppc"],
                                origin=g["origin"])
        scene.add_particles(ps, mat, velocity=b["velocity"], stress=b.get("stress"),
                            body=b["id"])
    return scene.build()


def run_case(sim, run, callback=None):
    run = dict(run)
    sim.run(run.pop("steps"), progress=False, callback=callback, **run)


@given(scenes())
@FUZZ
def test_scene_api(cb):
    case, bad = cb
    value = _value(case, bad)
    judge("scene_api", bad, value, lambda: run_case(build_api(case), case["run"]))


def _value(case, bad):
    if bad is None:
        return None
    t = case[bad[0]]
    return (t[0] if isinstance(t, list) else t)[bad[1]]


# ------------------------------------------------------------------ TOML files
def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if v != v else ("inf" if v == INF else "-inf" if v == -INF else repr(v))
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {toml_value(x)}"
                               for k, x in v.items()) + "}"
    raise TypeError(v)


def toml_text(case):
    out = []
    for table in ("grid", "solver", "contact", "run"):
        if table in case:
            out.append(f"[{table}]")
            out += [f"{k} = {toml_value(v)}" for k, v in case[table].items()]
    for table in ("material", "body"):
        for t in case[table]:
            out.append(f"[[{table}]]")
            out += [f"{k} = {toml_value(v)}" for k, v in t.items()]
    return "\n".join(out) + "\n"


def _has_none(v):
    if v is None:
        return True
    if isinstance(v, (list, tuple)):
        return any(_has_none(x) for x in v)
    if isinstance(v, dict):
        return any(_has_none(x) for x in v.values())
    return False


#: Scene keywords that the [solver] table does not take (scene_file.SOLVER):
#: none since the solver keys are one list (pympm/solver.py)
TOML_UNSUPPORTED = ()


@given(scenes())
@FUZZ
def test_scene_toml(tmp_path_factory, cb):
    """The same cases as TOML files: load_scene + build + run, then the
    ``pympm run`` command (in-process): exit 0 for a valid file, else 1 and
    one line on stderr."""
    case, bad = cb
    value = _value(case, bad)
    if _has_none(value) or (bad and bad[1] in TOML_UNSUPPORTED):
        return  # TOML has no null
    for key in TOML_UNSUPPORTED:
        case["solver"].pop(key, None)
    path = tmp_path_factory.mktemp("toml") / "scene.toml"
    path.write_text(toml_text(case))

    def action():
        scene, opts = pympm.load_scene(path)
        sim = scene.build()
        sim.run(opts.get("steps", 0), every=opts.get("every", 0),
                stop_ratio=opts.get("stop_ratio", 0.0),
                max_energy_growth=opts.get("max_energy_growth", 0.0), progress=False)
    judge("scene_toml", bad, value, action)
    err, outp = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(outp):
        rc = cli.main(["run", "--quiet", str(path)])
    lines = err.getvalue().strip().splitlines()
    if bad is None:
        assert rc == 0, err.getvalue()
    elif rc == 0:
        record("scene_toml_cli", bad, "silent", None, value)
    else:
        assert rc == 1 and len(lines) == 1 and lines[0].startswith("pympm: "), err.getvalue()


# ------------------------------------------------------------------ API call sequences
def small_sim():
    grid = pympm.Grid(h=0.1, nx=12, ny=12, bc={"ymin": "slip"})
    scene = pympm.Scene(grid, interp="ugimp", dt=1e-4, gravity=(0, -9.81))
    scene.add_particles(geometry.rectangle(0.4, 0.2, 0.8, 0.6, h=0.1),
                        pympm.MohrCoulomb(1e6, 0.3, 1000, 1e3, 30, 5))
    return scene.build()


SOLVER_GOOD = {"dt": reals(1e-6, 1e-4), "pic": reals(0, 1), "damping": reals(0, 0.99),
               "mass_tol": reals(0, 1e-2), "threads": st.sampled_from([0, 1, 2]),
               "interp": st.sampled_from(pympm.grid.INTERPS),
               "scheme": st.sampled_from(["usf", "usl", "musl"]),
               "gravity": st.tuples(reals(-20, 20), reals(-20, 20))}
SOLVER_BAD = {"dt": bad(0.0, -1.0, "fast"), "pic": bad(-0.1, 1.5), "damping": bad(-0.1, 1.0),
              "mass_tol": bad(-1.0), "threads": bad(-1, 1025, base=NOT_A_COUNT),
              "interp": bad("linear", 3, None, base=[]), "scheme": bad("rk4", 0, None, base=[]),
              "gravity": bad([NAN, 0.0], [1.0], "down", 5.0, None, base=[]),
              # None is their default (a valid value)
              "courant": bad(-0.1, 2.5, base=NOT_A_NUMBER_OR_NONE),
              "dt_max": bad(0.0, -1.0, base=NOT_A_NUMBER_OR_NONE)}
FIELD_BAD = {"mass": [0.0, -1.0, NAN], "vol0": [-1.0, NAN], "pos": [NAN, 1e3, -1e3],
             # F_xx = 0 leaves det F = -F_xy F_yx, positive after a rotation: -1 does not
             "vel": [NAN, INF], "stress": [NAN, INF], "F": [NAN, -1.0],
             "state": [NAN, INF]}


@st.composite
def calls(draw):
    """A list of (name, kwargs, bad) API calls on small_sim(); at most one bad."""
    out = []
    bad_at = draw(st.integers(-1, 4))
    for i in range(draw(st.integers(1, 5))):
        is_bad = i == bad_at
        kind = draw(st.sampled_from(["set_solver", "set_time", "region", "run", "callback",
                                     "move_region"]))
        if kind == "set_solver":
            keys = draw(st.lists(st.sampled_from(sorted(SOLVER_GOOD)), min_size=1, max_size=3,
                                 unique=True))
            kw = {k: draw(SOLVER_GOOD[k]) for k in keys}
            if draw(st.booleans()):
                kw["dt"] = "auto"
                kw["courant"] = draw(reals(0.05, 0.5))
                if draw(st.booleans()):
                    kw["dt_max"] = draw(reals(1e-6, 1e-4))
            b = None
            if is_bad:
                k = draw(st.sampled_from(sorted(SOLVER_BAD)))
                if k in ("courant", "dt_max"):
                    kw["dt"] = "auto"
                    kw.setdefault("courant", 0.3)
                kw[k] = draw(SOLVER_BAD[k])
                b = ("set_solver", k)
            out.append(("set_solver", kw, b))
        elif kind == "set_time":
            kw = {"time": draw(reals(0, 1e3)), "step": draw(st.integers(0, 10 ** 6))}
            b = None
            if is_bad:
                k = draw(st.sampled_from(["time", "step"]))
                kw[k] = draw(bad() if k == "time" else bad(-1, base=NOT_A_COUNT))
                b = ("set_time", k)
            out.append(("set_time", kw, b))
        elif kind in ("region", "move_region"):
            x0, y0 = draw(reals(0.3, 0.9)), draw(reals(0.5, 0.8))
            kw = {"box": [x0, x0 + 0.2, y0, y0 + 0.2]}
            if kind == "region":
                kw["vx"] = draw(st.one_of(st.none(), reals(-0.1, 0.1)))
                kw["vy"] = draw(reals(-0.1, 0.1)) if kw["vx"] is None or draw(
                    st.booleans()) else None
            b = None
            if is_bad:
                k = draw(st.sampled_from(["box", "vx"] if kind == "region" else ["box"]))
                if k == "box":
                    kw["box"] = draw(bad([NAN, 1, 0, 1], [1.0, 0.5, 0, 1], [0, 1, 0], "x",
                                         [50.0, 60.0, 50.0, 60.0], None, base=[]))
                else:
                    kw["vx"] = draw(bad(base=[NAN, INF, "x", [0.1]]))
                b = (kind, k)
            out.append((kind, kw, b))
        elif kind == "run":
            kw = {"steps": draw(st.integers(0, 3)), "every": draw(st.integers(0, 2))}
            b = None
            if is_bad:
                k = draw(st.sampled_from(["steps", "every", "stop_ratio", "snapshots",
                                          "checkpoint_every", "t_end"]))
                kw[k] = draw({"steps": bad(-1, base=NOT_A_COUNT),
                              "every": bad(-1, base=NOT_A_COUNT),
                              "checkpoint_every": bad(-1, base=NOT_A_COUNT),
                              "stop_ratio": bad(-1.0),
                              "t_end": bad(-1.0, base=[NAN, INF, "x", [1.0], HUGER]),
                              "snapshots": bad([NAN], [INF], 5.0, base=[])}[k])
                b = ("run", k)
            out.append(("run", kw, b))
        else:
            kw = {"steps": draw(st.integers(1, 3)), "every": 1}
            b = None
            if is_bad:
                k = draw(st.sampled_from(sorted(FIELD_BAD)))
                kw["field"], kw["value"] = k, draw(st.sampled_from(FIELD_BAD[k]))
                b = ("callback", k)
            out.append(("callback", kw, b))
    return out


def apply_calls(sim, seq):
    rid = []
    for name, kw, _ in seq:
        kw = dict(kw)
        if name == "set_solver":
            sim.set_solver(**kw)
        elif name == "set_time":
            sim.set_time(kw["time"], kw["step"])
        elif name == "region":
            if len(rid) < 8:
                rid.append(sim.add_velocity_region(**kw))
        elif name == "move_region":
            if rid:
                sim.move_velocity_region(rid[-1], kw["box"])
            else:
                rid.append(sim.add_velocity_region(kw["box"], vy=0.0))
        elif name == "run":
            sim.run(kw.pop("steps"), progress=False, **kw)
        else:
            field, value = kw.get("field"), kw.get("value")

            def cb(s, step, time):
                s.pos.sum()
                if field is not None:
                    getattr(s, field).reshape(s.n, -1)[0, 0] = value
                return False
            sim.run(kw["steps"], every=kw["every"], callback=cb, progress=False)


@given(calls())
@FUZZ
def test_api_sequences(seq):
    """set_solver, set_time, velocity regions and runs (with a callback that
    may write a bad value through a view) on a small Mohr-Coulomb block."""
    bads = [c[2] for c in seq if c[2] is not None]
    bad = bads[0] if bads else None
    value = None
    for name, kw, b in seq:
        if b is not None:
            value = kw.get("value", kw.get(b[1]))
    sim = small_sim()
    judge("api_sequences", bad, value, lambda: apply_calls(sim, seq))


# ------------------------------------------------------------------ grid and materials alone
CTOR_BAD = {"h": [0, -1, NAN, INF, "x", None, [0.1], HUGER, 1j, {}],
            "nx": [0, -1, 1.5, NAN, INF, "12", None, HUGE, 2 ** 70, [12], {}],
            "ny": [0, -1, 1.5, NAN, -INF, "12", None, HUGE, [12], 1j],
            "origin": [NAN, "x", None, [0.0], [0.0, NAN], [0.0, INF], HUGER, 1j, {}],
            "E": [0, -1.0, NAN, INF, "x", None, [1e6], HUGER, {}],
            "nu": [0.5, -1.0, 0.7, NAN, "x", None, [0.3], HUGER],
            "rho": [0, -1.0, NAN, INF, "x", None, [1e3], HUGER],
            "c": [-1.0, NAN, INF, "x", None, [1.0], HUGER],
            "phi": [-1.0, 90.0, 1e3, NAN, "x", None, HUGER],
            "psi": [-1.0, 31.0, NAN, "x", None, HUGER]}


@given(st.sampled_from(sorted(CTOR_BAD)).flatmap(
    lambda k: st.tuples(st.just(k), st.sampled_from(CTOR_BAD[k]))))
@FUZZ
def test_constructors(kv):
    """Grid and MohrCoulomb built with one bad value, then a scene built with
    them: the error names the parameter."""
    key, value = kv
    kw = {"h": 0.1, "nx": 12, "ny": 12, "origin": (0.0, 0.0)}
    mkw = {"E": 1e6, "nu": 0.3, "rho": 1000.0, "c": 1e3, "phi": 30.0, "psi": 5.0}
    (kw if key in kw else mkw)[key] = value

    def action():
        grid = pympm.Grid(**kw)
        scene = pympm.Scene(grid, dt=1e-4)
        scene.add_particles(geometry.rectangle(0.4, 0.4, 0.6, 0.6, h=0.1),
                            pympm.MohrCoulomb(**mkw))
        scene.build().run(1, progress=False)
    judge("constructors", ("ctor", key), value, action)


# ------------------------------------------------------------------ the tally
@pytest.fixture(scope="module", autouse=True)
def _tally():
    yield
    if not TALLY_ONLY:
        return
    keys = ["tried", "ran", "clear", "other", "unnamed", "silent", "refused", "known"]
    print("\nfuzz tally: " + ", ".join(f"{k} {TALLY[k]}" for k in keys), file=sys.__stderr__)
    for text in DEFECTS.values():
        print("  defect: " + text.splitlines()[0][:400], file=sys.__stderr__)


def test_zz_no_defects():
    """With the fuzz profile, fail once at the end if any defect was recorded."""
    if TALLY_ONLY:
        assert not DEFECTS, f"{len(DEFECTS)} distinct defects (see the tally)"
