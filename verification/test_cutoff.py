"""The dilation cut-off (issue 4, case 5)."""
import dataclasses

import numpy as np

from verification.cases import cutoff


def test_element_stops_dilating_at_e_max():
    r = cutoff.run_element()
    q = cutoff.element_ratios(r)
    assert abs(q["t_cut"] - r.t_cut_exact) < 0.5 * r.params.dt, q
    assert abs(q["before"] - cutoff.dilatancy(r.params.psi)) < 1e-6, q
    assert q["after_max_dev"] == 0.0 and q["after_deq"] > 0.05, q
    assert np.all(r.flag[r.t >= r.t_cut_exact] > 0)


def test_loose_sand_becomes_a_body_and_slides():
    r = cutoff.run(cutoff.Params())
    assert r.bodies[0] == [0, 1] or r.n_cut[0] == 0
    assert r.bodies[-1] == [0, 1] and r.n_cut[-1] > 100
    assert r.consistent
    assert cutoff.error(r) < cutoff.TOL, (r.v_loose, r.v_dense)


SWEEP = (0.2, 0.25, 0.29, 0.2999999, 0.3, 0.30000001)


def test_layer_at_rest_without_the_plate():
    """The at-rest state is an equilibrium of the box, whatever the time
    step: with the plate held still nothing moves and nothing is cut.  (With
    free ends, as before, the cohesionless ends slumped at once: 0.3 m/s
    after 0.05 s, 78 points cut after 0.1 s.)"""
    for c in SWEEP:
        r = cutoff.run(dataclasses.replace(cutoff.Params(), courant=c, plate_v=0.0, t_end=0.1,
                                           samples=1))
        assert r.v_max.max() < 1e-3 and r.n_cut[-1] == 0, (c, r.v_max, r.n_cut)


def test_shear_box_courant_sweep_quick():
    """The start of the shear, for Courant numbers around the default: the
    same cut to one point in a hundred (measured 139 and 140 points with the
    default contact; the seed's contact gave the same count at every
    Courant number), every cut point in the new body, nothing much faster
    than the plate (the slumping free ends reached 38 times its speed by
    0.4 s)."""
    cuts = set()
    for c in SWEEP[::2] + SWEEP[3:4]:
        r = cutoff.run(dataclasses.replace(cutoff.Params(), courant=c, t_end=0.4, samples=2))
        assert r.bodies[-1] == [0, 1] and r.consistent, c
        assert r.v_max.max() < 10 * r.params.plate_v, (c, r.v_max)
        cuts.add(int(r.n_cut[-1]))
    assert min(cuts) > 100 and max(cuts) - min(cuts) <= 0.01 * min(cuts), cuts
