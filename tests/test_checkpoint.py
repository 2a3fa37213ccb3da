"""Checkpoint and restart (pympm.checkpoint): a run killed with SIGKILL at a
random moment and resumed from its last checkpoint ends bit for bit where
the uninterrupted run ends, for an elastic scene, two bodies in contact, a
Mohr-Coulomb scene, one where the dilation cut-off creates bodies and two
bodies in contact on a moving base under the APIC transfer (whose particles
carry the affine field)."""
import hashlib
import os
import random
import signal
import subprocess
import sys
import textwrap
import time

import h5py
import numpy as np
import pytest

import pympm
from pympm import geometry

SCENES = ("elastic", "contact", "mohr_coulomb", "cutoff", "apic")
STEPS = {"elastic": 3000, "contact": 2500, "mohr_coulomb": 2500, "cutoff": 2500, "apic": 2500}
EVERY = 100                       # steps between checkpoints
SEED = 20261217


def scene(kind):
    """A small scene of each kind (about 1 000 points)."""
    grid = pympm.Grid(h=0.05, nx=40, ny=24, bc={"xmin": "slip", "xmax": "slip", "ymin": "fixed"})
    contact = pympm.Contact(friction=0.3) if kind in ("contact", "cutoff", "apic") else None
    sc = pympm.Scene(grid, interp="ugimp", dt=2e-4, gravity=(0.0, -9.81), contact=contact,
                     transfer="apic" if kind == "apic" else "flip")
    soil = (pympm.Elastic(2e6, 0.3, 1800) if kind in ("elastic", "contact", "apic") else
            pympm.MohrCoulomb(2e6, 0.3, 1800, c=0.0, phi=30, psi=10, e0=0.5,
                              e_max=0.52 if kind == "cutoff" else 0.0))
    sc.add_particles(geometry.rectangle(0.2, 0.0, 1.6, 0.4, h=0.05), soil, body=0)
    if kind in ("contact", "cutoff", "apic"):
        sc.add_particles(geometry.rectangle(0.4, 0.4, 0.9, 0.7, h=0.05),
                         pympm.Elastic(1e6, 0.3, 1000), body=1, velocity=(1.0, 0.0))
    sim = sc.build()
    if kind in ("mohr_coulomb", "cutoff", "apic"):
        sim.add_velocity_region((0.0, 2.0, -0.01, 0.06), vx=0.5)  # a moving base
    return sim


def digest(sim):
    h = hashlib.sha256()
    for name, view in sim.fields().items():  # affine too where the particles carry it
        h.update(np.ascontiguousarray(view).tobytes())
    h.update(np.array([sim.time, sim.step]).tobytes())
    return h.hexdigest()


CHILD = textwrap.dedent("""
    import sys
    sys.path.insert(0, {tests!r})
    from test_checkpoint import scene
    sim = scene({kind!r})
    sim.run({steps}, checkpoint={path!r}, checkpoint_every={every})
""")


def checkpoint_step(path):
    """Step of the checkpoint at path, or -1 if there is none yet."""
    try:
        with h5py.File(path, "r") as f:
            return int(f.attrs["step"])
    except (OSError, KeyError):
        return -1


def killed_run(kind, path, rng):
    """Run the scene in a child process writing checkpoints, and kill it
    with SIGKILL at a random moment: once its checkpoint has reached a random
    step, after a further random delay (possibly during the next write)."""
    code = CHILD.format(tests=os.path.dirname(__file__), kind=kind, steps=STEPS[kind],
                        path=str(path), every=EVERY)
    target = rng.randrange(1, STEPS[kind] // EVERY - 2) * EVERY
    child = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE)
    t0 = time.monotonic()
    while checkpoint_step(path) < target:
        assert child.poll() is None, child.stderr.read().decode()
        assert time.monotonic() - t0 < 300, "the child wrote no checkpoint"
        time.sleep(0.002)
    time.sleep(rng.uniform(0.0, 0.05))
    child.send_signal(signal.SIGKILL)
    child.wait()
    child.stderr.close()
    return child.returncode


@pytest.mark.parametrize("kind", SCENES)
def test_killed_and_resumed_run_is_bitwise_the_uninterrupted_one(kind, tmp_path):
    rng = random.Random(f"{SEED}-{kind}")
    whole = scene(kind)
    whole.run(STEPS[kind])
    path = tmp_path / "run.ck.h5"
    rc = killed_run(kind, path, rng)
    sim = pympm.Simulation.resume(path, threads=1)
    assert sim.step % EVERY == 0
    if rc == -signal.SIGKILL:
        assert sim.step < STEPS[kind]       # killed mid-run
    sim.run(STEPS[kind] - sim.step)
    assert digest(sim) == digest(whole)
    if kind == "cutoff":
        assert len(whole.contact_stats()["bodies"]) > 2   # the cut-off made a body
        assert sim.contact_stats()["bodies"] == whole.contact_stats()["bodies"]


def test_resume_with_another_thread_count(tmp_path):
    """Checkpoint after 300 steps on 1 thread, resume on 2: the same bits."""
    a = scene("contact")
    a.run(800)
    b = scene("contact")
    b.run(300, checkpoint=tmp_path / "c.h5")
    c = pympm.Simulation.resume(tmp_path / "c.h5", threads=2)
    c.run(500)
    assert digest(c) == digest(a)
    assert c.contact.friction == 0.3
    assert [m.as_dict() for m in c.materials] == [m.as_dict() for m in b.materials]


def test_interrupted_write_keeps_the_previous_checkpoint(tmp_path, monkeypatch):
    sim = scene("elastic")
    path = tmp_path / "c.h5"
    sim.run(50, checkpoint=path)
    before = digest(pympm.Simulation.resume(path))

    def killed(*_):
        raise KeyboardInterrupt
    monkeypatch.setattr(os, "replace", killed)
    sim.run(50)
    with pytest.raises(KeyboardInterrupt):
        pympm.checkpoint.save(sim, path)
    assert digest(pympm.Simulation.resume(path)) == before


def test_bad_checkpoint_files(tmp_path):
    with pytest.raises(pympm.InvalidInputError, match="no such file"):
        pympm.Simulation.resume(tmp_path / "absent.h5")
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f.attrs["format"] = "something else"
    with pytest.raises(pympm.InvalidInputError, match="not a pympm checkpoint"):
        pympm.Simulation.resume(tmp_path / "other.h5")
    sim = scene("elastic")
    sim.run(1, checkpoint=tmp_path / "c.h5")
    with h5py.File(tmp_path / "c.h5", "a") as f:
        core = f["core"][...]
        del f["core"]
        f["core"] = core[:-7]
    with pytest.raises(pympm.InvalidInputError, match="ends early"):
        pympm.Simulation.resume(tmp_path / "c.h5")
    with pytest.raises(pympm.InvalidInputError, match="checkpoint_every"):
        sim.run(1, checkpoint_every=10)


SCENE_TOML = """
[grid]
h = 0.1
nx = 12
ny = 12
bc = { ymin = "slip" }

[solver]
interp = "ugimp"
dt = 1e-4
gravity = [0.0, -9.81]

[[material]]
name = "rubber"
kind = "elastic"
E = 1e6
nu = 0.3
rho = 1000.0

[[body]]
shape = "rectangle"
x0 = 0.4
y0 = 0.2
x1 = 0.8
y1 = 0.6
material = "rubber"
velocity = [0.5, -1.0]

[run]
steps = 3000
every = 500
output = "run.h5"
checkpoint = "run.ck.h5"
checkpoint_every = 100
"""


def test_command_line_resume(tmp_path):
    """`pympm run --resume` after a SIGKILL: the same final state and the
    same snapshots as the uninterrupted run."""
    (tmp_path / "scene.toml").write_text(SCENE_TOML)
    whole = tmp_path / "whole"
    whole.mkdir()
    (whole / "scene.toml").write_text(SCENE_TOML)
    cmd = [sys.executable, "-m", "pympm", "run", "--quiet", "scene.toml"]
    subprocess.run(cmd, cwd=whole, check=True, capture_output=True)
    child = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    t0 = time.monotonic()
    while checkpoint_step(tmp_path / "run.ck.h5") < 1200:
        assert child.poll() is None, child.stderr.read().decode()
        assert time.monotonic() - t0 < 300
        time.sleep(0.002)
    child.kill()
    child.communicate()
    r = subprocess.run(cmd + ["--resume"], cwd=tmp_path, check=True, capture_output=True,
                       text=True)
    assert '"resumed": true' in r.stdout
    a = pympm.io.read(whole / "run.h5")
    b = pympm.io.read(tmp_path / "run.h5")
    assert [s["step"] for s in a] == [s["step"] for s in b] == list(range(0, 3001, 500))
    for sa, sb in zip(a, b):
        for key in ("pos", "vel", "stress", "F"):
            np.testing.assert_array_equal(sa[key], sb[key])
    assert (digest(pympm.Simulation.resume(whole / "run.ck.h5"))
            == digest(pympm.Simulation.resume(tmp_path / "run.ck.h5")))
