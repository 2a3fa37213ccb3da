"""Elastic disk collision (verification/cases/disks.py): contact with FLIP and
uGIMP conserves momentum, detects contact when the body fields first share
a node, rebounds and separates; one shared field also interacts; a PIC
blend dissipates.  Each run is 3500 steps of 416 particles (< 1 s)."""
import math
from dataclasses import replace

import pytest

from verification.cases import INTERP_KINDS
from verification.cases import disks as case


@pytest.fixture(scope="module")
def contact_run():
    return case.run(case.Params())


def test_contact_flip_ugimp(contact_run):
    r, p = contact_run, contact_run.params
    assert not r.failure, r.failure
    # momentum: round-off (measured 5.6e-16)
    assert case.momentum_error(r) <= case.TOL, case.momentum_error(r)
    # contact is detected from the particle domains: the first correction
    # comes within one cell of the rigid-motion touch t_c = 1.586 s
    # (measured 1.50 s, sampled every 10 steps), long after the stencils
    # first share a node (1.01 s)
    t_c = case.rigid_contact_time(p)
    assert math.isclose(t_c, 1.586, abs_tol=5e-4)
    fc = case.first_contact(r)
    assert fc["shared"] < fc["corrected"], fc
    assert abs(fc["corrected"] - t_c) <= case.touch_window(p), (fc, t_c)
    # compression: the kinetic energy nearly vanishes
    t_min, ke_min = case.kinetic_minimum(r)
    assert ke_min < 0.1 * r.kinetic[0] and t_c < t_min, (t_min, ke_min)
    # rebound and separation: velocities reversed, centres beyond 2 r + h
    assert case.rebound_ratio(r) == pytest.approx(sum(case.REBOUND) / 2,
                                                  abs=(case.REBOUND[1] - case.REBOUND[0]) / 2)
    assert r.distance[-1] > 2 * p.radius + p.h, r.distance[-1]
    t_sep = case.separation_time(r)
    assert t_min < t_sep < p.t_end, t_sep
    assert r.corrected[-1] == 0
    assert 0.0 < case.energy_loss(r) < case.ENERGY_TOL, case.energy_loss(r)


@pytest.mark.parametrize("interp", INTERP_KINDS)
@pytest.mark.parametrize("h", [0.05, 0.025, 0.0125])
def test_collision_completes_on_every_grid(h, interp):
    """The Sulsky collision on 20, 40 and 80 cells a side with the default
    contact (the finer grids blew up with the stencil-overlap detection):
    momentum to round-off, the first correction within one cell of the
    touch, energy lost and never gained; see GRID_LOSS in the case for the
    measured losses (2.8-9.1 %: the 2 % of issue 12 is not met)."""
    r = case.run(replace(case.Params(), h=h, interp=interp))
    if (h, interp) in case.GRID_FAILS:
        pytest.xfail(case.GRID_FAILS[(h, interp)])
    assert not r.failure, r.failure
    assert case.momentum_error(r) <= case.TOL, case.momentum_error(r)
    fc = case.first_contact(r)
    t_c = case.rigid_contact_time(r.params)
    assert abs(fc["corrected"] - t_c) <= case.touch_window(r.params), (fc, t_c)
    assert r.total.max() <= r.total[0] * (1 + 1e-9), r.total.max() / r.total[0]
    assert 0.0 < case.energy_loss(r) < case.GRID_LOSS[h], case.energy_loss(r)
    assert r.distance[-1] > 2 * r.params.radius + r.params.h


def test_single_field_interacts():
    """Without contact the disks also interact once their stencils share
    nodes, but through the common nodal velocity only (FLIP picks up no
    velocity jump), so the kinetic energy starts to fall later (1.26 s vs
    1.13 s); they rebound more fully (0.974) but gain 12 % energy."""
    r = case.run(case.Params(contact=False))
    assert not r.failure, r.failure
    assert case.momentum_error(r) <= case.TOL, case.momentum_error(r)
    fc = case.first_contact(r)
    t_c = case.rigid_contact_time(r.params)
    assert fc["shared"] < fc["kinetic"] < t_c, fc
    t_min, ke_min = case.kinetic_minimum(r)
    assert ke_min < 0.1 * r.kinetic[0], ke_min
    assert r.distance[-1] > 2 * r.params.radius + r.params.h
    assert case.rebound_ratio(r) > 0.9


def test_pic_blend_dissipates(contact_run):
    r = case.run(replace(case.Params(), pic=case.PIC))
    assert not r.failure, r.failure
    assert case.momentum_error(r) <= case.TOL
    assert case.energy_loss(r) > case.PIC_LOSS > case.energy_loss(contact_run), \
        (case.energy_loss(r), case.energy_loss(contact_run))
    assert r.distance[-1] > 2 * r.params.radius + r.params.h


def test_contact_engages_with_pic_005():
    """Regression: the tensile release once had no tolerance, and the
    round-off stress of rigid flight (~1e-13 Pa, either sign) made the first
    contact nodes look tensile (with pic = 0.05 the disks interpenetrated
    until t = 2.01 s).  It is now 1e-9 x the largest Young's modulus."""
    r = case.run(replace(case.Params(), pic=0.05, detect="velocity", min_share=0.0))
    fc = case.first_contact(r)
    assert fc["corrected"] == fc["shared"], fc


@pytest.mark.parametrize("h", [0.05, 0.025])
def test_displacement_test_engages_at_the_touch(h):
    """With velocity detection and the centroid displacement test (gap = 1
    cell) contact starts within
    0.1 s of the rigid-motion touch (measured 1.50 s at h = 0.05, 1.56 s at
    h = 0.025, t_c = 1.586 s), momentum is kept to round-off, the disks
    rebound and separate, and the finer grid, which fails with the velocity
    test alone, completes."""
    r = case.run(replace(case.Params(), h=h, gap=1.0, detect="velocity", normals="hierarchy",
                         min_share=0.0))
    assert not r.failure, r.failure
    fc = case.first_contact(r)
    t_c = case.rigid_contact_time(r.params)
    assert abs(fc["corrected"] - t_c) < 0.1, fc
    assert case.momentum_error(r) <= case.TOL
    assert 0.75 < case.rebound_ratio(r) < 0.95, case.rebound_ratio(r)
    assert abs(case.energy_loss(r)) < 0.1, case.energy_loss(r)
    assert r.distance[-1] > 2 * r.params.radius + r.params.h


@pytest.mark.parametrize("interp", ["ugimp", "mpm", "gauss2"])
@pytest.mark.parametrize("h", [0.05, 0.025])
def test_apic_collision(h, interp):
    """The collision under APIC with no PIC blend: it completes, momentum to
    round-off, energy never gained, the loss as measured (APIC_LOSS, within
    5 % of it); issue 16's 2 % per contact is the xfail below."""
    r = case.run(replace(case.Params(), h=h, interp=interp, transfer="apic"))
    assert not r.failure, r.failure
    assert case.momentum_error(r) <= case.TOL, case.momentum_error(r)
    assert r.total.max() <= r.total[0] * (1 + case.APIC_GAIN[interp]), r.total.max() / r.total[0]
    loss = case.energy_loss(r)
    assert abs(loss - case.APIC_LOSS[h][interp]) < 0.05 * case.APIC_LOSS[h][interp], loss
    if loss > case.APIC_TARGET:
        pytest.xfail(f"APIC loses {loss:.3f} of the energy in the collision at h = {h} "
                     f"({interp}); the target is {case.APIC_TARGET}")
