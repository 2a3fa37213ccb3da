"""HDF5 run files, their XDMF sidecars, and export of a snapshot through meshio.

Array layout: every particle dataset is (n, k), one row per particle and one
column per component, k = 1 included (shape (n, 1)), as numpy and meshio
expect; the simulation's views have the same layout (its scalar fields are
(n,) views, written as (n, 1)).

Layout of ``run.h5`` (one file per run):

* root attributes ``version``, ``git`` (commit or "unknown"), ``params``
  (JSON: grid, solver, materials, particle count) and ``units`` (JSON);
* ``/step/<nnnnnn>/particles/<field>`` (n, k), gzip-compressed: ``pos`` and
  ``vel`` (n, 2), ``mass`` and ``vol0`` (n, 1), ``half0`` (n, 2), ``F``
  (n, 4: F11, F12, F21, F22), ``stress`` (n, 4: xx, yy, zz, xy),
  ``material`` and ``body`` (n, 1, int32); one (n, 1) dataset per state
  variable, named by the materials' ``state_names`` (Mohr-Coulomb:
  ``plastic_strain``, ``plastic_volumetric_strain``, ``dilation_cutoff``;
  ``state_<i>`` where no material names it); ``void_ratio`` (n, 1) when a
  material has an initial void ratio (Mohr-Coulomb).  The group
  ``/step/<nnnnnn>`` carries the attributes ``time`` [s], ``step`` and
  ``status`` ("ok" or the error name of a failed run's last snapshot);
* ``/step/<nnnnnn>/xdmf/xyz`` and ``/step/<nnnnnn>/xdmf/velocity`` (n, 3):
  position and velocity with z = 0, for 3D viewers;
* ``/xdmf/polyvertex_<n>`` (n, 1), int64, 0..n-1: the connectivity of a cloud
  of n points (one vertex cell per particle), shared by all snapshots of n
  particles.

The file is flushed after every snapshot, so a run that fails keeps all that
was written readable.

``run.xdmf`` beside it is an XDMF 3 temporal collection: per snapshot a grid
with Polyvertex topology, XYZ geometry and one attribute per dataset above
(plain HDF5 items, no hyperslabs), read by ParaView's default XDMF readers and
by ``meshio.xdmf.TimeSeriesReader``.  It is rewritten after every snapshot
into a temporary file that then replaces it, so a run killed at any moment
leaves the last complete sidecar; the text of earlier snapshots is kept, so
each snapshot costs the same.  ``meshio.read`` takes single-grid files only:
:func:`mesh` and :func:`export` give one snapshot (VTU or legacy VTK).
"""
import json
import os
import subprocess
import textwrap
import xml.etree.ElementTree as ET

import h5py
import numpy as np

from ._core import InvalidInputError, OutputError, ffi, lib

__all__ = ["RunWriter", "read", "read_attrs", "xdmf_path", "git_commit", "state_names",
           "mesh", "export", "UNITS", "EXPORT_FORMATS"]

UNITS = {
    "length": "m", "time": "s", "mass": "kg per unit thickness (kg/m)",
    "stress": "Pa", "pos": "m", "vel": "m/s", "velocity": "m/s (z = 0)", "mass_field": "kg/m",
    "vol0": "m^2", "half0": "m", "F": "- (F11, F12, F21, F22)",
    "stress_field": "Pa (xx, yy, zz, xy)",
    "plastic_strain": "- (equivalent plastic strain, Mohr-Coulomb)",
    "plastic_volumetric_strain": "- (Mohr-Coulomb)",
    "dilation_cutoff": "- (0 dense; 1, 2 the void ratio reached e_max)",
    "void_ratio": "- ((1 + e0) det F - 1, Mohr-Coulomb materials; NaN for others)",
    "body": "- (body id; new ids appear where the dilation cut-off moves points)",
}
#: Output suffix -> meshio format of :func:`export`.
EXPORT_FORMATS = {".vtu": "vtu", ".vtk": "vtk"}
_GZIP = {"compression": "gzip", "compression_opts": 4, "shuffle": True}


def git_commit():
    """Commit hash of the pympm source tree, or "unknown"."""
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else "unknown"


def xdmf_path(h5path):
    return os.path.splitext(str(h5path))[0] + ".xdmf"


def _version():
    from . import __version__
    return f"pympm {__version__}, libmpm {ffi.string(lib.mpm_version()).decode()}"


def state_names(materials, k):
    """Names of the ``k`` state variables: the first material naming index i
    gives its name, ``state_<i>`` otherwise."""
    names = [None] * k
    for m in materials:
        for i, name in enumerate(m.entry.state_names[:k]):
            names[i] = names[i] or name
    return [name or f"state_{i}" for i, name in enumerate(names)]


def _particle_arrays(sim):
    """The datasets of one snapshot, name -> (n, k) array."""
    out = {}
    for name, view in sim.fields().items():
        rows = view.reshape(len(view), -1)  # (n,) scalar views as (n, 1)
        if name == "state":
            for i, label in enumerate(state_names(sim.materials, rows.shape[1])):
                out[label] = rows[:, i:i + 1]
        else:
            out[name] = rows
    if any(hasattr(m, "e0") for m in sim.materials):
        out["void_ratio"] = sim.void_ratio()[:, None]
    return out


class RunWriter:
    """Writes snapshots of a Simulation to an HDF5 file plus XDMF sidecar.

    Parameters
    ----------
    path : str or path-like
        HDF5 file; overwritten.
    sim : Simulation
        Source of fields and parameters.
    append : bool, default False
        Continue an existing file (a run resumed from a checkpoint): its
        snapshots up to the simulation's step are kept, later ones dropped
        (the resumed run writes them again, bit for bit the same).
    """

    def __init__(self, path, sim, append=False):
        self.path = str(path)
        self.xdmf = xdmf_path(self.path)
        self._grids = {}  # group name -> XML text of its grid, in writing order
        if append and os.path.isfile(self.path):
            self._reopen(sim)
            return
        try:
            self.f = h5py.File(self.path, "w")
        except OSError as exc:
            raise OutputError(lib.MPM_EIO, f"output: cannot create {self.path!r}: {exc}") from None
        a = self.f.attrs
        a["version"] = _version()
        a["git"] = git_commit()
        a["params"] = json.dumps(sim.params(), sort_keys=True)
        a["units"] = json.dumps(UNITS, sort_keys=True)
        self.f.create_group("step")
        self.f.flush()

    def write(self, sim, status="ok"):
        """Append the current state of ``sim`` as ``/step/<step>``."""
        step, n = sim.step, sim.n
        name = f"{step:06d}"
        try:
            if name in self.f["step"]:
                del self.f["step"][name]
                self._grids.pop(name, None)
            g = self.f["step"].create_group(name)
            g.attrs["time"] = sim.time
            g.attrs["step"] = step
            g.attrs["status"] = status
            p = g.create_group("particles")
            arrays = _particle_arrays(sim)
            for fname, arr in arrays.items():
                p.create_dataset(fname, data=arr, **_GZIP)
            x = g.create_group("xdmf")
            for fname, view in (("xyz", sim.pos), ("velocity", sim.vel)):
                xyz = np.zeros((n, 3))
                xyz[:, :2] = view
                x.create_dataset(fname, data=xyz, **_GZIP)
            conn = f"/xdmf/polyvertex_{n}"
            if conn not in self.f:
                self.f.create_dataset(conn, data=np.arange(n, dtype=np.int64)[:, None], **_GZIP)
            self.f.flush()
        except (OSError, ValueError) as exc:
            raise OutputError(lib.MPM_EIO, f"output: writing step {step} to {self.path!r} "
                              f"failed: {exc}") from None
        self._grids[name] = self._grid_xml(name, sim.time, n, conn, arrays)
        self._write_xdmf()

    def _reopen(self, sim):
        try:
            self.f = h5py.File(self.path, "a")
            steps = self.f["step"]
            for name in sorted(steps):
                g = steps[name]
                if int(g.attrs["step"]) > sim.step:
                    del steps[name]
                    continue
                arrays = dict(g["particles"].items())
                n = g["xdmf/xyz"].shape[0]
                self._grids[name] = self._grid_xml(name, g.attrs["time"], n,
                                                   f"/xdmf/polyvertex_{n}", arrays)
            self.f.flush()
        except (OSError, KeyError) as exc:
            raise OutputError(lib.MPM_EIO, f"output: cannot continue {self.path!r}: "
                              f"{exc}") from None
        self._write_xdmf()

    @property
    def last_step(self):
        """Step of the last snapshot written, or None."""
        return int(next(reversed(self._grids))) if self._grids else None

    def close(self):
        if getattr(self, "f", None) is not None:
            self.f.close()
            self.f = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -------------------------------------------------------------- XDMF
    def _grid_xml(self, name, time, n, conn, arrays):
        """XML text of the grid of snapshot ``name`` (``arrays`` as written)."""
        h5 = os.path.basename(self.path)
        base = f"{h5}:/step/{name}"
        grid = ET.Element("Grid", Name=f"step{name}", GridType="Uniform")
        ET.SubElement(grid, "Time", Value=repr(float(time)))
        topo = ET.SubElement(grid, "Topology", TopologyType="Polyvertex",
                             NumberOfElements=str(n), NodesPerElement="1")
        _hdf_item(topo, f"{h5}:{conn}", (n, 1), np.dtype(np.int64))
        vec = (n, 3), np.dtype(np.float64)
        _hdf_item(ET.SubElement(grid, "Geometry", GeometryType="XYZ"), f"{base}/xdmf/xyz", *vec)
        items = [("velocity", f"{base}/xdmf/velocity", *vec)]
        items += [(k, f"{base}/particles/{k}", a.shape, a.dtype) for k, a in arrays.items()
                  if k not in ("pos", "vel")]
        for label, path, shape, dtype in items:
            kind = "Scalar" if shape[1] == 1 else "Vector" if shape[1] == 3 else "Matrix"
            att = ET.SubElement(grid, "Attribute", Name=label, AttributeType=kind,
                                Center="Node")
            _hdf_item(att, path, shape, dtype)
        ET.indent(grid)
        return textwrap.indent(ET.tostring(grid, encoding="unicode"), "      ") + "\n"

    def _write_xdmf(self):
        tmp = self.xdmf + ".tmp"
        with open(tmp, "w") as fh:
            fh.write('<?xml version="1.0" ?>\n<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>\n'
                     '<Xdmf Version="3.0">\n  <Domain>\n'
                     '    <Grid Name="run" GridType="Collection" CollectionType="Temporal">\n')
            fh.write("".join(self._grids.values()))
            fh.write("    </Grid>\n  </Domain>\n</Xdmf>\n")
        os.replace(tmp, self.xdmf)


def _hdf_item(parent, path, shape, dtype):
    kind = "Int" if dtype.kind == "i" else "Float"
    item = ET.SubElement(parent, "DataItem", Dimensions=" ".join(map(str, shape)),
                         NumberType=kind, Precision=str(dtype.itemsize), Format="HDF")
    item.text = path


def read_attrs(path):
    """Root attributes of a run file, with ``params`` and ``units`` decoded."""
    with h5py.File(path, "r") as f:
        a = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    for k in ("params", "units"):
        if k in a:
            a[k] = json.loads(a[k])
    return a


def read(path):
    """All snapshots of a run file, in step order.

    Returns
    -------
    list of dict
        Each with ``step`` (int), ``time`` [s], ``status`` and one array per
        particle dataset, shaped (n, k) (see the module docstring).
    """
    out = []
    with h5py.File(path, "r") as f:
        for name in sorted(f["step"]):
            g = f["step"][name]
            snap = {"step": int(g.attrs["step"]), "time": float(g.attrs["time"]),
                    "status": str(g.attrs.get("status", "ok"))}
            for fname, ds in g["particles"].items():
                snap[fname] = ds[()]
            out.append(snap)
    return out


def mesh(run_path, step=None):
    """One snapshot of a run file as a ``meshio.Mesh``: a cloud of vertex cells.

    Parameters
    ----------
    run_path : str or path-like
        HDF5 run file.
    step : int, optional
        Step of the snapshot; the last one by default.

    Returns
    -------
    meshio.Mesh
        Points (n, 3) [m] with z = 0, one vertex cell per particle, and the
        point data of the XDMF sidecar (``velocity`` (n, 3) and every
        particle dataset but ``pos`` and ``vel``).

    Raises
    ------
    InvalidInputError
        No snapshot at ``step``.
    OutputError
        The file cannot be read.
    """
    import meshio
    try:
        f = h5py.File(run_path, "r")
    except OSError as exc:
        raise OutputError(lib.MPM_EIO, f"export: cannot read {str(run_path)!r}: {exc}") from None
    with f:
        names = sorted(f["step"])
        if not names:
            raise InvalidInputError(f"step: {str(run_path)!r} holds no snapshot")
        name = names[-1] if step is None else f"{int(step):06d}"
        if step is not None and (int(step) != step or name not in f["step"]):
            raise InvalidInputError(
                f"step: no snapshot at step {step!r} in {str(run_path)!r} ({len(names)} "
                f"snapshots, steps {int(names[0])}..{int(names[-1])})")
        g = f["step"][name]
        n = g["xdmf/xyz"].shape[0]
        data = {"velocity": g["xdmf/velocity"][()]}
        data.update((k, v[()]) for k, v in g["particles"].items() if k not in ("pos", "vel"))
        return meshio.Mesh(g["xdmf/xyz"][()], [("vertex", np.arange(n)[:, None])],
                           point_data=data)


def export(run_path, out_path, step=None):
    """Write one snapshot of a run file through meshio, e.g. for ParaView.

    Parameters
    ----------
    run_path : str or path-like
        HDF5 run file.
    out_path : str or path-like
        Output file; its suffix picks the format: ``.vtu`` (VTK XML
        unstructured grid) or ``.vtk`` (legacy VTK).
    step : int, optional
        Step of the snapshot; the last one by default.

    Raises
    ------
    InvalidInputError
        Unknown suffix or no snapshot at ``step``.
    OutputError
        The run file cannot be read.
    """
    suffix = os.path.splitext(str(out_path))[1].lower()
    if suffix not in EXPORT_FORMATS:
        hint = " (meshio writes no VTK PolyData; use .vtu)" if suffix == ".vtp" else ""
        raise InvalidInputError(f"out_path: unknown suffix {suffix!r} of {str(out_path)!r}"
                                f"{hint}; known: {', '.join(EXPORT_FORMATS)}")
    mesh(run_path, step).write(out_path, file_format=EXPORT_FORMATS[suffix])
