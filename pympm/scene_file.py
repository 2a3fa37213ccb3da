"""TOML scene files.

::

    [grid]      origin = [0, 0], h, nx, ny
    [grid.bc]   xmin/xmax/ymin/ymax (or left/right/bottom/top) = "free"|"fixed"|"slip"|"friction"
                (a table naming at least one side; without it every side is free)
    [grid.wall_mu]  side = friction coefficient of a "friction" side
    [solver]    the solver keys of Scene (pympm.solver.KEYS: interp, scheme, dt, dt_max,
                courant, pic, gravity, damping, mass_tol, threads), and n_state
    [[material]] name, kind = "elastic", E, nu, rho
    [[body]]    shape = "rectangle" (x0, y0, x1, y1) | "disk" (cx, cy, r)
                | "polygon" (vertices), ppc, material (a name), velocity, stress,
                id (the body id; default: the index of the [[body]] table)
    [contact]   friction (every pair), pairs = {"0,1" = 0.6, ...}, order = [0, 1, ...],
                normals = "colour"|"hierarchy"|"smoothed"|"difference"|"independent",
                detect = "domains"|"velocity", gap (cells, with detect = "velocity"),
                min_share, body_normals = {"0" = [nx, ny]}
                (without [contact], one shared field)
    [run]       t_end or steps, every, output, stop_ratio, max_energy_growth,
                checkpoint, checkpoint_every

Unknown keys raise InvalidInputError naming the key; so do values of the wrong
type or out of range (the [run] numbers are checked as ``Simulation.run``
checks its arguments).
"""
import contextlib
import tomllib

from . import geometry
from ._core import InvalidInputError, MpmError, as_count, as_number
from .contact import Contact
from .grid import Grid
from .materials import from_dict
from .running import run_counts
from .scene import Scene
from .solver import SOLVER_KEYS

__all__ = ["load_scene", "scene_from_dict"]

TOP = {"grid", "solver", "material", "body", "run", "contact"}
GRID = {"origin", "h", "nx", "ny", "bc", "wall_mu"}
CONTACT = {"friction", "pairs", "order", "normals", "gap", "min_share", "body_normals",
           "detect"}
SOLVER = set(SOLVER_KEYS) | {"n_state"}
RUN = {"t_end", "steps", "every", "output", "stop_ratio", "max_energy_growth", "checkpoint",
       "checkpoint_every"}
SHAPES = {"rectangle": ("x0", "y0", "x1", "y1"), "disk": ("cx", "cy", "r"),
          "polygon": ("vertices",)}
BODY_COMMON = {"shape", "ppc", "material", "velocity", "stress", "id"}


def _keys(table, allowed, where):
    if not isinstance(table, dict):
        raise InvalidInputError(f"{where}: expected a table")
    for key in table:
        if key not in allowed:
            raise InvalidInputError(f"{where}: unknown key {key!r} "
                                    f"(allowed: {', '.join(sorted(allowed))})")


@contextlib.contextmanager
def _table(where):
    """Turn a raw conversion error (a NaN, inf, string or huge integer where
    a number is expected) raised while building from table ``where`` into an
    InvalidInputError naming it."""
    try:
        yield
    except MpmError:
        raise
    except (TypeError, ValueError, OverflowError, AttributeError, ZeroDivisionError,
            KeyError, IndexError) as exc:
        raise InvalidInputError(f"{where}: bad value ({type(exc).__name__}: {exc})") from None


def _bc(g):
    """The [grid.bc] table: side -> condition; an array or an empty table is
    refused (omitting bc leaves every side free)."""
    bc = g.get("bc")
    if bc is None:
        return None
    if not isinstance(bc, dict) or not bc:
        raise InvalidInputError(
            f"grid.bc: expected a table naming sides, e.g. bc = {{ ymin = \"fixed\", "
            f"xmin = \"slip\", xmax = \"slip\" }} (sides xmin, xmax, ymin, ymax or left, "
            f"right, bottom, top; conditions free, fixed, slip, friction), got {bc!r}; "
            f"omit bc to leave every side free")
    return bc


def _run_options(run):
    """The [run] table, checked as ``Simulation.run`` checks its arguments."""
    _keys(run, RUN, "run")
    if "t_end" in run and "steps" in run:
        raise InvalidInputError("run: give t_end or steps, not both")
    out = dict(run)
    try:
        steps, every = run_counts(run.get("steps", 0), run.get("every", 0))
        for key in ("t_end", "stop_ratio", "max_energy_growth"):
            if key in run:
                out[key] = as_number(run[key], key)
    except InvalidInputError as exc:
        raise InvalidInputError(f"run.{exc.message}") from None
    if "steps" in run:
        out["steps"] = steps
    if "every" in run:
        out["every"] = every
    for key in ("output", "checkpoint"):
        if key in run and not isinstance(run[key], str):
            raise InvalidInputError(f"run.{key}: expected a file name, got {run[key]!r}")
    if "checkpoint_every" in run:
        try:
            out["checkpoint_every"] = as_count(run["checkpoint_every"], "checkpoint_every")
        except InvalidInputError as exc:
            raise InvalidInputError(f"run.{exc.message}") from None
        if "checkpoint" not in run:
            raise InvalidInputError("run.checkpoint_every: needs run.checkpoint (the file)")
    return out


def _array(data, key):
    """The array of tables ``key`` ([[material]], [[body]]), or []."""
    value = data.get(key, [])
    if not isinstance(value, list):
        raise InvalidInputError(f"{key}: expected an array of tables ([[{key}]]), got {value!r}")
    return value


def _need(table, key, where):
    if key not in table:
        raise InvalidInputError(f"{where}: missing key {key!r}")
    return table[key]


def load_scene(path):
    """Read a TOML scene file.

    Returns
    -------
    scene : Scene
    run_options : dict
        The ``[run]`` table (t_end or steps, every, output, ...).
    """
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise InvalidInputError(f"{path}: invalid TOML: {exc}") from None
    return scene_from_dict(data)


def _contact(c):
    """The [contact] table -> Contact."""
    _keys(c, CONTACT, "contact")
    pairs = {}
    for key, mu in (c.get("pairs") or {}).items():
        try:
            a, b = (int(v) for v in str(key).split(","))
        except ValueError:
            raise InvalidInputError(f"contact.pairs: key {key!r} is not 'a,b' "
                                    "(two body ids)") from None
        pairs[(a, b)] = mu
    return Contact(friction=c.get("friction", 0.0), pairs=pairs, order=c.get("order"),
                   normals=c.get("normals", "colour"), gap=c.get("gap", 0.0),
                   min_share=c.get("min_share", 0.03),
                   body_normals=c.get("body_normals"),
                   detect=c.get("detect", "velocity" if c.get("gap") else "domains"))


def _body(scene, grid, materials, b, i, where):
    """Add the particles of [[body]] table ``b`` (index i) to ``scene``."""
    if not isinstance(b, dict):
        raise InvalidInputError(f"{where}: expected a table")
    shape = _need(b, "shape", where)
    if shape not in SHAPES:
        raise InvalidInputError(f"{where}.shape: unknown shape {shape!r} "
                                f"(known: {', '.join(SHAPES)})")
    _keys(b, BODY_COMMON | set(SHAPES[shape]), where)
    mname = _need(b, "material", where)
    if mname not in materials:
        raise InvalidInputError(f"{where}.material: unknown material {mname!r}")
    args = [_need(b, k, where) for k in SHAPES[shape]]
    ps = getattr(geometry, shape)(*args, h=grid.h, ppc=b.get("ppc", 2), origin=grid.origin)
    if len(ps) == 0:
        raise InvalidInputError(f"{where}: the shape holds no particles")
    scene.add_particles(ps, materials[mname], velocity=b.get("velocity", (0.0, 0.0)),
                        stress=b.get("stress"), body=b.get("id", i))


def scene_from_dict(data):
    """Build (Scene, run_options) from the parsed TOML mapping."""
    _keys(data, TOP, "scene")
    g = _need(data, "grid", "scene")
    _keys(g, GRID, "grid")
    with _table("grid"):
        grid = Grid(g.get("origin", (0.0, 0.0)), _need(g, "h", "grid"), _need(g, "nx", "grid"),
                    _need(g, "ny", "grid"), _bc(g), g.get("wall_mu"))

    s = _need(data, "solver", "scene")
    _keys(s, SOLVER, "solver")
    s = dict(s)
    dt = _need(s, "dt", "solver")
    del s["dt"]
    contact = None
    if "contact" in data:
        with _table("contact"):
            contact = _contact(data["contact"])
    with _table("solver"):
        scene = Scene(grid, dt=dt, contact=contact, **s)

    materials = {}
    for i, m in enumerate(_array(data, "material")):
        where = f"material[{i}]"
        with _table(where):
            if not isinstance(m, dict):
                raise InvalidInputError(f"{where}: expected a table")
            m = dict(m)
            name = _need(m, "name", where)
            del m["name"]
            if name in materials:
                raise InvalidInputError(f"{where}.name: duplicate material name {name!r}")
            materials[name] = scene.add_material(from_dict(m, where))

    for i, b in enumerate(_array(data, "body")):
        where = f"body[{i}]"
        with _table(where):
            _body(scene, grid, materials, b, i, where)

    return scene, _run_options(data.get("run", {}))
