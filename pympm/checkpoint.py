"""Checkpoint and restart, bit for bit.

A checkpoint is an HDF5 file holding the C core's checkpoint buffer
(``mpm_sim_checkpoint_write``: settings, materials, particles, the tile
listing that fixes the summation order, velocity regions, contact with the
bodies the dilation cut-off created, time and step) and, as attributes, what
the Python object adds: the materials' descriptions, the contact settings,
the particles' input order.  A run resumed from it reaches the state of the
uninterrupted run bit for bit (tests/test_checkpoint.py).

The file is written to a temporary name and renamed over the previous
checkpoint, so a process killed while writing leaves the previous checkpoint
whole.  A checkpoint is read back by the same pympm build (the buffer is the
build's own structures; another build is refused with a message).
"""
import json
import os

import h5py
import numpy as np

from ._core import InvalidInputError, _check, context, ffi, lib
from .contact import Contact
from .materials import from_dict

__all__ = ["save", "load", "FORMAT"]

FORMAT = "pympm-checkpoint-1"


def save(sim, path):
    """Write the checkpoint of ``sim`` to ``path`` (atomically)."""
    size = ffi.new("int64_t *")
    _check(lib.mpm_sim_checkpoint_size(sim._ctx, sim._ptr, size), sim._ctx)
    buf = np.empty(int(size[0]), np.uint8)
    _check(lib.mpm_sim_checkpoint_write(sim._ctx, sim._ptr, ffi.from_buffer(buf), buf.size),
           sim._ctx)
    path = os.fspath(path)
    tmp = path + ".tmp"
    with h5py.File(tmp, "w") as f:
        f.attrs["format"] = FORMAT
        f.attrs["time"] = sim.time
        f.attrs["step"] = sim.step
        f.attrs["materials"] = json.dumps([m.as_dict() for m in sim._materials])
        c = getattr(sim, "contact", None)
        f.attrs["contact"] = json.dumps(c.as_dict() if c is not None else None)
        f.attrs["vregion_mask"] = json.dumps(getattr(sim, "_vregion_mask", {}))
        f.create_dataset("core", data=buf)
        f.create_dataset("order", data=np.asarray(getattr(sim, "order", np.arange(sim.n))))
        f.flush()
        os.fsync(f.id.get_vfd_handle())
    os.replace(tmp, path)


def load(path, threads=None):
    """The simulation stored in checkpoint ``path``; ``threads`` replaces the
    stored thread count (results do not depend on it)."""
    from .sim import Simulation
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise InvalidInputError(f"checkpoint: {path}: no such file")
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != FORMAT:
                raise InvalidInputError(f"checkpoint: {path} is not a pympm checkpoint "
                                        f"(format {f.attrs.get('format')!r})")
            buf = np.ascontiguousarray(f["core"][...], np.uint8)
            materials = json.loads(f.attrs["materials"])
            contact = json.loads(f.attrs["contact"])
            vmask = {int(k): v for k, v in json.loads(f.attrs["vregion_mask"]).items()}
            order = np.array(f["order"])
    except OSError as exc:
        raise InvalidInputError(f"checkpoint: {path} cannot be read ({exc})") from None
    sim = object.__new__(Simulation)
    sim._ctx = context()
    pp = ffi.new("mpm_sim **")
    t = -1 if threads is None else int(threads)
    _check(lib.mpm_sim_checkpoint_read(sim._ctx, ffi.from_buffer(buf), buf.size, t, pp), sim._ctx)
    sim._ptr = ffi.gc(pp[0], lib.mpm_sim_free)
    sim._materials = [from_dict(d, where=f"checkpoint material {i}")
                      for i, d in enumerate(materials)]
    if contact is not None:
        contact["pairs"] = {tuple(int(b) for b in k.split(",")): mu
                            for k, mu in contact["pairs"].items()}
        contact["body_normals"] = {int(b): tuple(v) for b, v in contact["body_normals"].items()}
        sim.contact = Contact(**contact)
    if vmask:
        sim._vregion_mask = vmask
    sim.order = order
    return sim
