"""The velocity transfers (solver key ``transfer``): APIC (Jiang et al.
2015) and TPIC (Nakamura et al. 2023) beside FLIP and the PIC blend.

Closed-form fact checked: with torque-free forces (no gravity, free sides,
no light-node guard, symmetric stress) the APIC transfers conserve angular
momentum exactly, so the grid's angular momentum sum_i x_i x pi_i after
every P2G of a spinning elastic disk is constant to round-off (csrc/affine.h:
B_p carried, D_p^-1 at the P2G); PIC (pic = 1) dissipates the spin, FLIP
and TPIC drift (measured bounds below)."""
import numpy as np
import pytest

import pympm
from pympm.bench import bench_sim, checksum
from pympm.geometry import disk
from pympm.scene_file import scene_from_dict

W = 2.0        # spin [rad/s]
STEPS = 300
# 300 steps of round-off on a sum of ~1000 particles: measured 9.5e-14
# (ugimp) and 1.6e-15 (gauss2); 300 x 16 eps bounds a linear worst case
ROUNDOFF = STEPS * 16 * np.finfo(float).eps


def spinning_disk(transfer, interp, scheme="usf", pic=0.0):
    grid = pympm.Grid(h=0.05, nx=20, ny=20)
    sc = pympm.Scene(grid, interp=interp, scheme=scheme, dt=1e-3, pic=pic, mass_tol=0.0,
                     transfer=transfer, threads=1)
    ps = disk(0.5, 0.5, 0.3, h=0.05, ppc=2)
    x, y = ps.pos[:, 0] - 0.5, ps.pos[:, 1] - 0.5
    sc.add_particles(ps, pympm.Elastic(1e5, 0.3, 1000.0), velocity=np.stack([-W * y, W * x], 1))
    return sc.build()


def grid_angular_momentum_drift(sim, steps=STEPS):
    """max_k |L_k - L_1| / |L_1| of the grid angular momentum after the P2G
    of steps 1..steps (the first step starts from B = 0)."""
    X, Y = sim.grid_nodes()
    L = []
    for _ in range(steps):
        sim.run(1, progress=False)
        sim.map()
        mom = sim.grid_field("momentum")
        L.append(np.sum((X[None, :] - 0.5) * mom[..., 1] - (Y[:, None] - 0.5) * mom[..., 0]))
    L = np.array(L)
    return float(np.max(np.abs(L - L[0])) / abs(L[0]))


@pytest.mark.parametrize("interp", ["ugimp", "gauss2", "bspline2", "bspline3", "cpdi"])
@pytest.mark.parametrize("scheme", ["usf", "usl", "musl"])
def test_apic_conserves_angular_momentum(interp, scheme):
    # measured (USF): bspline2 4.3e-16, bspline3 4.4e-14, cpdi 1.1e-15
    assert grid_angular_momentum_drift(spinning_disk("apic", interp, scheme)) < ROUNDOFF


def test_flip_pic_and_tpic_do_not():
    """The others, measured on ugimp, USF: FLIP 1.3e-2, PIC ~1, TPIC 1.8e-4
    (TPIC on MPM hats, which is also APIC's form there: 2.6e-3)."""
    assert grid_angular_momentum_drift(spinning_disk("flip", "ugimp")) > 1e-3
    assert grid_angular_momentum_drift(spinning_disk("flip", "ugimp", pic=1.0), 100) > 0.1
    tpic = grid_angular_momentum_drift(spinning_disk("tpic", "ugimp"))
    assert 1e-6 < tpic < 1e-2
    mpm = grid_angular_momentum_drift(spinning_disk("apic", "mpm"))
    assert 1e-6 < mpm < 1e-2


def test_affine_field_and_settings():
    sim = spinning_disk("flip", "ugimp")
    assert "affine" not in sim.fields()
    with pytest.raises(pympm.InvalidInputError, match="affine"):
        sim.affine
    sim.set_solver(transfer="apic")
    assert sim.solver["transfer"] == "apic"
    assert np.all(np.asarray(sim.affine) == 0.0)
    sim.run(5, progress=False)
    B = np.array(sim.affine)
    assert B.shape == (sim.n, 4)
    # B_yx - B_xy = W (D_xx + D_yy) > 0 for the spin
    assert np.all(B[:, 2] - B[:, 1] > 0.0)
    sim.set_solver(transfer="tpic")            # another matrix: reset
    assert np.all(np.asarray(sim.affine) == 0.0)
    sim.set_solver(transfer="flip")            # kept (views may be held)
    assert "affine" in sim.fields()


def test_bad_transfer_input():
    grid = pympm.Grid(h=0.1, nx=4, ny=4)
    with pytest.raises(pympm.InvalidInputError, match="transfer"):
        pympm.Scene(grid, dt=1e-3, transfer="polypic")
    with pytest.raises(pympm.InvalidInputError, match="transfer"):
        pympm.Scene(grid, dt=1e-3, transfer=1)
    with pytest.raises(pympm.InvalidInputError, match="pic"):
        pympm.Scene(grid, dt=1e-3, transfer="apic", pic=0.1).build()
    sim = spinning_disk("apic", "ugimp")
    with pytest.raises(pympm.InvalidInputError, match="pic"):
        sim.set_solver(pic=0.5)
    sim.affine[0, 0] = np.nan
    with pytest.raises(pympm.NonFiniteError, match="affine"):
        sim.run(1, progress=False)


def test_toml_transfer_key():
    scene, _ = scene_from_dict({
        "grid": {"h": 0.1, "nx": 10, "ny": 10},
        "solver": {"dt": 1e-3, "interp": "ugimp", "transfer": "tpic"},
        "material": [{"name": "m", "kind": "elastic", "E": 1e5, "nu": 0.3, "rho": 1000}],
        "body": [{"shape": "rectangle", "x0": 0.2, "y0": 0.2, "x1": 0.6, "y1": 0.6,
                  "ppc": 2, "material": "m"}]})
    assert scene.build().solver["transfer"] == "tpic"


@pytest.mark.parametrize("transfer", ["apic", "tpic"])
def test_thread_count_does_not_change_the_bits(transfer):
    """Two bodies in contact, sand, MUSL (the remap) and USF on 6000 particles."""
    for scheme in ("usf", "musl"):
        sums = []
        for threads in (1, 2):
            sim = bench_sim(6000, "ugimp", scheme, threads, material="sand", bodies=2,
                            transfer=transfer)
            sim.run(20, progress=False)
            sums.append((checksum(sim), np.array(sim.affine).tobytes()))
        assert sums[0] == sums[1]
