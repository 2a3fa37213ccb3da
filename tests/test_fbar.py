"""F-bar (solver key ``fbar``, csrc/fbar.c): the key through Scene,
set_solver and TOML, bad values named, results the same for 1 and 2
threads, and a checkpoint resumed with F-bar on continues bit for bit.
The averaging itself is checked in csrc/tests/t9_fbar.c, its accuracy on
the strip footing in verification/cases/footing.py."""
import hashlib

import numpy as np
import pytest

import pympm
from pympm import bench
from pympm.scene_file import scene_from_dict


def digest(sim):
    h = hashlib.sha256()
    for name in ("pos", "vel", "F", "stress", "state"):
        h.update(np.ascontiguousarray(getattr(sim, name)).tobytes())
    return h.hexdigest()


def clay(threads=1, scheme="usf", interp="ugimp", fbar=True):
    """The bench's undrained clay block (fully plastic, isochoric flow),
    6000 points: above the size below which the core runs on one thread."""
    return bench.bench_sim(6000, interp, scheme, threads, material="clay", fbar=fbar)


def test_key_default_off_and_settable():
    grid = pympm.Grid(h=0.1, nx=4, ny=4)
    assert pympm.Scene(grid, dt=1e-3).solver["fbar"] is False
    sc = pympm.Scene(grid, dt=1e-3, fbar=True)
    sc.add_particles(pympm.geometry.rectangle(0.1, 0.1, 0.3, 0.3, h=0.1),
                     pympm.Elastic(1e6, 0.3, 1000))
    sim = sc.build()
    assert sim.solver["fbar"] is True
    sim.set_solver(fbar=False)
    assert sim.solver["fbar"] is False


def test_toml_key():
    d = {"grid": {"h": 0.1, "nx": 12, "ny": 12},
         "solver": {"dt": 1e-4, "fbar": True},
         "material": [{"name": "m", "kind": "elastic", "E": 1e6, "nu": 0.3, "rho": 1000.0}],
         "body": [{"shape": "rectangle", "x0": 0.4, "y0": 0.0, "x1": 0.6, "y1": 0.2,
                   "material": "m"}]}
    scene, _ = scene_from_dict(d)
    assert scene.solver["fbar"] is True


@pytest.mark.parametrize("value", [1, 0, "yes", None, 1.0])
def test_bad_value_named(value):
    with pytest.raises(pympm.InvalidInputError, match="fbar"):
        pympm.Scene(pympm.Grid(h=0.1, nx=4, ny=4), dt=1e-3, fbar=value)


@pytest.mark.parametrize("scheme", ["usf", "usl", "musl"])
def test_same_bits_for_one_and_two_threads(scheme):
    a, b = clay(1, scheme), clay(2, scheme)
    a.run(20, progress=False)
    b.run(20, progress=False)
    assert digest(a) == digest(b)
    # and F-bar changed the result (it is on)
    c = clay(1, scheme, fbar=False)
    c.run(20, progress=False)
    assert digest(c) != digest(a)


def test_checkpoint_resume_bit_for_bit(tmp_path):
    whole = clay()
    whole.run(30, progress=False)
    part = clay()
    part.run(12, progress=False, checkpoint=tmp_path / "c.h5", checkpoint_every=12)
    back = pympm.Simulation.resume(tmp_path / "c.h5")
    assert back.solver["fbar"] is True and back.step == 12
    back.run(18, progress=False)
    assert digest(back) == digest(whole)
