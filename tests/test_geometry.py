"""Particle lattices."""
import numpy as np
import pytest

import pympm
from pympm import geometry


def test_rectangle_lattice():
    ps = geometry.rectangle(0.0, 0.0, 1.0, 0.5, h=0.25, ppc=2)
    assert len(ps) == 8 * 4
    np.testing.assert_allclose(ps.vol0, 0.125 ** 2)
    np.testing.assert_allclose(ps.half0, 0.0625)
    np.testing.assert_allclose(sorted(set(ps.pos[:, 0])), 0.0625 + 0.125 * np.arange(8))
    assert ps.vol0.sum() == pytest.approx(0.5)


def test_lattice_aligned_with_origin():
    ps = geometry.rectangle(0.1, 0.1, 0.5, 0.3, h=0.2, ppc=2, origin=(0.1, 0.1))
    assert len(ps) == 4 * 2
    np.testing.assert_allclose(ps.pos.min(axis=0), [0.15, 0.15])


def test_disk_and_polygon():
    d = geometry.disk(1.0, 1.0, 0.5, h=0.05, ppc=2)
    assert np.all(np.hypot(d.pos[:, 0] - 1, d.pos[:, 1] - 1) < 0.5)
    assert d.vol0.sum() == pytest.approx(np.pi * 0.25, rel=0.02)
    tri = geometry.polygon([(0, 0), (1, 0), (0, 1)], h=0.05, ppc=2)
    assert tri.vol0.sum() == pytest.approx(0.5, rel=0.05)
    assert np.all(tri.pos.sum(axis=1) < 1.0)
    sq = geometry.polygon([(0, 0), (1, 0), (1, 1), (0, 1)], h=0.25)
    np.testing.assert_allclose(sq.pos, geometry.rectangle(0, 0, 1, 1, h=0.25).pos)


def test_bad_geometry():
    with pytest.raises(pympm.InvalidInputError, match="h"):
        geometry.rectangle(0, 0, 1, 1, h=0.0)
    with pytest.raises(pympm.InvalidInputError, match="ppc"):
        geometry.rectangle(0, 0, 1, 1, h=0.1, ppc=0)
    with pytest.raises(pympm.InvalidInputError, match="vertices"):
        geometry.polygon([(0, 0), (1, 1)], h=0.1)
    with pytest.raises(pympm.InvalidInputError, match="r"):
        geometry.disk(0, 0, -1, h=0.1)
