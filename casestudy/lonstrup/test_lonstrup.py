"""Lønstrup case study: data, cross-section, scene and initial stress (fast)."""
from dataclasses import replace

import numpy as np
import pytest

import pympm
from casestudy.lonstrup import geometry as geo
from casestudy.lonstrup import scene as S


# ---------------------------------------------------------------- data files
def test_csvs_load():
    prof = geo.read_profile(geo.DATA / "pre_slide_profile.csv")
    surv = geo.read_profile(geo.DATA / "post_slide_survey.csv")
    layers = geo.read_layers(geo.DATA / "layers.csv")
    for a in (prof, surv):
        assert a.ndim == 2 and a.shape[1] == 2 and len(a) >= 2
        assert np.all(np.diff(a[:, 0]) > 0)
    assert layers and all(m in (geo.CLAY, geo.SAND) for _, m, _ in layers)
    assert any(m == geo.CLAY for _, m, _ in layers)


def test_survey_labelled_as_reconstruction():
    text = (geo.DATA / "post_slide_survey.csv").read_text(encoding="utf-8")
    assert "RECONSTRUCTION" in text and "NOT THE SURVEY" in text


def test_non_monotonic_x_is_refused(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text("# comment\nx,z\n0,1\n10,2\n5,3\n", encoding="utf-8")
    with pytest.raises(ValueError, match="increase strictly"):
        geo.read_profile(f)


@pytest.mark.parametrize("body, match", [
    ("x,z\n0,1\n", "at least 2"),
    ("x,y\n0,1\n1,2\n", "no column 'z'"),
    ("x,z\n0,1\n1,abc\n", "not a number"),
    ("# only a comment\n", "no header"),
])
def test_bad_profile_csv(tmp_path, body, match):
    f = tmp_path / "bad.csv"
    f.write_text(body, encoding="utf-8")
    with pytest.raises(ValueError, match=match):
        geo.read_profile(f)


def test_bad_layers_csv(tmp_path):
    f = tmp_path / "layers.csv"
    f.write_text("interface,above,x,z\na,gravel,0,1\na,gravel,1,2\n", encoding="utf-8")
    with pytest.raises(ValueError, match="above"):
        geo.read_layers(f)
    f.write_text("interface,above,x,z\na,clay,0,1\na,clay,5,2\na,clay,4,3\n", encoding="utf-8")
    with pytest.raises(ValueError, match="increase strictly"):
        geo.read_layers(f)


def test_interface_ending_underground_is_refused():
    p = geo.Params()
    prof = geo.read_profile(geo.DATA / "pre_slide_profile.csv")
    with pytest.raises(ValueError, match="below the ground"):
        geo.section(p, profile=prof, layers=[("x", geo.CLAY, np.array([[100.0, -5.0],
                                                                         [120.0, 0.0]]))])


# ---------------------------------------------------------------- the section
@pytest.fixture(scope="module")
def sec():
    return geo.section()


@pytest.fixture(scope="module")
def pts(sec):
    return geo.points(sec)


def test_grid_and_points_as_stated(sec, pts):
    """80 x 32 cells and 3 x 3 points per cell (paper 3.3); the count near 10 977."""
    p = sec.params
    assert (p.nx, p.ny, p.ppc) == (80, 32, 3)
    ps, _ = pts
    total, filled = geo.cell_counts(sec, ps.pos)
    assert total == 2560
    # every full cell holds exactly 9 points
    i = np.floor((ps.pos[:, 0] - p.x_left) / p.h).astype(int)
    j = np.floor((ps.pos[:, 1] - p.z_base) / p.h).astype(int)
    per_cell = np.bincount(j * p.nx + i)
    assert per_cell.max() == 9
    # the reconstruction's count, within 1 % of the paper's (see geometry.py)
    n = len(ps)
    assert abs(n - geo.PAPER_POINTS) / geo.PAPER_POINTS < 0.01, n
    assert n == 10956  # the shipped reconstruction; change with the CSVs


def test_beach_at_six_percent(sec):
    s = sec.surface
    x0 = geo.read_profile(geo.DATA / "pre_slide_profile.csv")[0, 0]
    beach = s[s[:, 0] <= x0]
    grad = np.diff(beach[:, 1]) / np.diff(beach[:, 0])
    np.testing.assert_allclose(grad, 0.06, rtol=1e-12)


def test_classification(sec, pts):
    ps, mat = pts
    assert np.any(mat == geo.CLAY) and np.any(mat == geo.SAND)
    (_, above, line), = sec.interfaces
    assert above == geo.CLAY
    zi = np.interp(ps.pos[:, 0], line[:, 0], line[:, 1])
    inside = (ps.pos[:, 0] >= line[0, 0]) & (ps.pos[:, 0] <= line[-1, 0])
    clay = mat == geo.CLAY
    assert np.all(ps.pos[clay, 1] > zi[clay]) and np.all(inside[clay])
    assert not np.any(clay & ~inside)
    assert np.all(mat[inside & (ps.pos[:, 1] < zi)] == geo.SAND)
    # everything below the ground surface
    assert np.all(ps.pos[:, 1] < geo.surface_at(sec.surface, ps.pos[:, 0]))


def test_generator_matches_its_description():
    """The parametric generator: 10 m sampling, toe and crest where stated."""
    p = geo.Params()
    prof = geo.synthetic_profile(p)
    assert np.allclose(np.diff(prof[:, 0]), p.gis_dx)
    assert prof[0, 0] == p.x_toe and prof[0, 1] == p.z_toe
    # the crest (x_crest = 145 m) falls between two 10 m stations: the face
    # function reaches the plateau there, the sampled profile from the next station
    assert np.isclose(geo._face(p, p.x_crest), p.z_toe + p.cliff_height)
    assert np.all(prof[prof[:, 0] >= p.x_crest, 1] == p.z_toe + p.cliff_height)
    itf = geo.synthetic_interface(prof, p)
    seg = np.diff(itf, axis=0)
    np.testing.assert_allclose(np.degrees(np.arctan2(seg[:, 1], seg[:, 0])),
                               [p.dip_toe, p.dip_low, p.dip])
    assert np.isclose(itf[1, 0], p.x_bend) and np.isclose(itf[2, 0], p.x_kink)
    surv, angle = geo.reconstruct_survey(prof, itf, p)
    full = geo.extend_beach(prof, p)
    a0 = geo.area_below(full, p.z_base, p.x_left, p.x_right)
    a1 = geo.area_below(np.vstack([full[full[:, 0] < surv[0, 0]], surv]), p.z_base,
                        p.x_left, p.x_right)
    assert abs(a1 - a0) / a0 < 2e-3 and 0 < angle < 30


def test_write_data_roundtrip(tmp_path):
    geo.write_data(directory=tmp_path)
    p = geo.Params(profile_csv=str(tmp_path / "pre_slide_profile.csv"),
                   layers_csv=str(tmp_path / "layers.csv"),
                   survey_csv=str(tmp_path / "post_slide_survey.csv"))
    assert len(geo.points(geo.section(p))[0]) == len(geo.points(geo.section())[0])


def test_plot_configuration(pts):
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    import matplotlib.pyplot as plt
    ps, mat = pts
    fig, ax = plt.subplots()
    geo.plot_configuration(ax, ps.pos, mat, geo.stripes(ps.pos))
    plt.close(fig)


# ---------------------------------------------------------------- the scene
def test_scene_builds_and_steps():
    b = S.build()
    sim = b.sim
    assert sim.n == 10956
    body = np.asarray(sim.body)
    assert set(np.unique(body)) == {0, 1}
    assert np.all(body[b.material == geo.CLAY] == 0)
    assert sim.solver["dt"] == 0.002
    g = sim.grid
    assert (g.nx, g.ny, g.h) == (80, 32, 2.5)
    assert g.bc["ymin"] == "fixed" and g.bc["xmin"] == g.bc["xmax"] == "slip"
    m = sim.materials
    assert (m[0].c, m[0].phi, m[0].psi) == (100e3, 1.0, 0.0)
    assert (m[1].c, m[1].phi, m[1].psi) == (0.0, 35.0, 5.0)
    sim.run(5)
    assert sim.step == 5 and np.all(np.isfinite(sim.pos))


def test_clay_density_sets_clay_mass_only():
    b0 = S.build(S.coarse())
    b1 = S.build(replace(S.coarse(), clay_density=2200.0))
    clay = b0.material == geo.CLAY
    m0, m1 = np.asarray(b0.sim.mass), np.asarray(b1.sim.mass)
    np.testing.assert_allclose(m1[clay] / m0[clay], 2200.0 / 1900.0)
    np.testing.assert_allclose(m1[~clay], m0[~clay])


# ---------------------------------------------------------------- initial stress and K0
@pytest.fixture(scope="module")
def settled_coarse():
    return S.initial_stress(S.coarse())


def test_initial_stress_settles(settled_coarse):
    st = settled_coarse
    assert not st.failure and st.settled and st.ratio < 1e-6
    assert st.steps > st.ramp_steps


def test_k0_comparison_coarse(settled_coarse):
    """sigma_yy against rho g depth and the lateral ratio against
    nu / (1 - nu) under the level ground, at 40 x 16 cells, 2 x 2 points."""
    c = S.k0_compare(settled_coarse)
    assert np.isfinite(c["syy_level"]) and c["n_level"] > 100
    assert c["syy_level"] < S.K0_TOL["syy_level"], c
    k0 = 0.40 / 0.60
    assert abs(c["K_level"] - k0) / k0 < S.K0_TOL["K_level"], c


def test_k0_level_layer_control():
    """A level layer (no slope): the settled state is the 1D K0 state up to
    the discretisation error."""
    p = S.coarse()
    sec = geo.section(p.geometry, profile=np.array([[0.0, 20.0], [200.0, 20.0]]), layers=[])
    c = S.k0_compare(S.initial_stress(p, section=sec))
    assert c["syy_level"] < S.K0_TOL["syy_control"], c
    assert c["sxx_level"] < S.K0_TOL["sxx_control"], c
    assert abs(c["K_level"] - 0.40 / 0.60) < 0.02, c


def test_single_field_stands_coarse(settled_coarse):
    """Switched to the Mohr-Coulomb clay and sand (one shared field), the
    settled section stays put: 2 s undamped, every point within 0.25 m
    (a tenth of the full-resolution cell; measured 0.05 m, a slide moves
    metres)."""
    r = S.stability(settled_coarse, T=2.0)
    assert not r["failure"], r["failure"]
    assert r["disp_max"] < 0.25, r["disp_max"]
