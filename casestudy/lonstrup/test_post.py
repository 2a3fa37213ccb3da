"""Lønstrup post-processing on synthetic inputs with known answers (fast),
the slide module on the coarse grid, and the report notebook in quick mode."""
import json
import os
import pathlib

import numpy as np
import pytest

from casestudy.lonstrup import geometry as geo
from casestudy.lonstrup import post

ROOT = pathlib.Path(__file__).resolve().parents[2]


def lattice_below(profile, h=2.5, ppc=3, z_base=-22.0, x0=0.0, x1=200.0):
    """Points of a ppc x ppc lattice per cell below a profile, and their areas."""
    a = h / ppc
    xs = x0 + (np.arange(int(round((x1 - x0) / a))) + 0.5) * a
    zs = z_base + (np.arange(int(round(80 / a))) + 0.5) * a
    X, Z = np.meshgrid(xs, zs)
    keep = Z < np.interp(X, profile[:, 0], profile[:, 1])
    pos = np.column_stack([X[keep], Z[keep]])
    return pos, np.full(len(pos), a * a)


def test_surface_of_a_level_lattice_is_the_level():
    prof = np.array([[0.0, 10.0], [200.0, 10.0]])
    pos, vol = lattice_below(prof)
    s = post.surface_from_points(pos, vol, 0.0, 200.0, 2.5)
    assert s.shape == (80, 2)
    np.testing.assert_allclose(s[:, 0], 1.25 + 2.5 * np.arange(80))
    # the lattice row tops sit on the level to within one point spacing
    assert np.all(np.abs(s[:, 1] - 10.0) <= 2.5 / 3 + 1e-9)
    # without the lift: the centres, half a spacing lower
    s0 = post.surface_from_points(pos, None, 0.0, 200.0, 2.5)
    np.testing.assert_allclose(s[:, 1] - s0[:, 1], 2.5 / 6)


def test_surface_follows_a_slope_and_marks_empty_columns():
    prof = np.array([[0.0, 0.0], [100.0, 0.0], [150.0, 30.0], [200.0, 30.0]])
    pos, vol = lattice_below(prof)
    pos = pos[(pos[:, 0] < 50) | (pos[:, 0] > 55)]          # an empty column at 50-55
    vol = np.full(len(pos), vol[0])
    s = post.surface_from_points(pos, vol, 0.0, 200.0, 2.5)
    assert np.isnan(s[20, 1]) and np.isnan(s[21, 1])
    ok = np.isfinite(s[:, 1])
    # within the column's rise plus one spacing of the true profile at the centre
    err = s[ok, 1] - np.interp(s[ok, 0], prof[:, 0], prof[:, 1])
    assert np.all(np.abs(err) <= 0.6 * 2.5 * 1.25 + 2.5 / 3)


def test_toe_and_crest_of_a_known_profile():
    prof = np.array([[0.0, -6.0], [100.0, 0.0], [110.0, 5.0], [150.0, 40.0], [160.0, 42.0],
                     [200.0, 42.0]])
    line = (100.0, 0.0, 0.06)
    # the profile leaves the beach line at x = 100; 0.5 m above it at
    # 100 + 0.5 / (0.5 - 0.06) on the first segment (slope 0.5)
    assert post.toe_x(prof, line, tol=0.5) == pytest.approx(100 + 0.5 / 0.44)
    # within 0.5 m of the plateau 42 from x = 160 - 0.5 / 0.2 inland
    assert post.crest_x(prof, 42.0, tol=0.5) == pytest.approx(160 - 0.5 / 0.2)
    # a deposit on the beach moves the toe seaward: runout 20 m
    dep = np.vstack([[0.0, -6.0], [78.0, -1.32], [80.0, 3.0], prof[1:]])
    assert post.toe_x(dep, line, tol=0.5) < 80.0
    assert post.toe_x(dep, line, tol=0.5) > 78.0
    # a retreated crest
    ret = prof.copy()
    ret[4] = (170.0, 42.0)
    assert post.crest_x(ret, 42.0) == pytest.approx(170 - 0.5 / 0.1)   # segment slope 2/20
    assert np.isnan(post.toe_x(np.array([[0.0, -6.0], [200.0, 6.0]]), line))


def test_rms_and_area():
    ref = np.column_stack([np.arange(0.0, 201.0, 5.0), np.full(41, 10.0)])
    prof = np.array([[0.0, 11.0], [200.0, 11.0]])
    rms, n = post.rms_misfit(prof, ref)
    assert rms == pytest.approx(1.0) and n == 41
    rms, n = post.rms_misfit(prof, ref, x_range=(50, 100))
    assert n == 11
    assert post.area_below_surface(prof, -22.0, 0.0, 200.0) == pytest.approx(33.0 * 200)
    # a triangle: z = x/10 on [0, 100] above base 0
    tri = np.array([[0.0, 0.0], [100.0, 10.0]])
    assert post.area_below_surface(tri, 0.0, 0.0, 100.0) == pytest.approx(500.0)
    # held level beyond the stations
    assert post.area_below_surface(tri, 0.0, 0.0, 110.0) == pytest.approx(600.0)


def test_clay_front_and_top_material():
    pos = np.array([[70.0, 0.0], [71.0, 1.0], [80.0, 0.0], [80.0, 2.0], [90.0, 5.0]])
    mat = np.array([geo.SAND, geo.CLAY, geo.SAND, geo.CLAY, geo.SAND])
    lo, p1 = post.clay_front(pos, mat)
    assert lo == 71.0 and 71.0 <= p1 < 80.0
    xc, top = post.clay_on_sand(pos, mat, 2.5, 0.0, 100.0)
    assert top[28] == geo.CLAY and top[32] == geo.CLAY and top[36] == geo.SAND
    assert top[0] == -1


def test_metrics_on_the_shipped_profiles():
    """The reconstruction balances the area by construction, the pre-slide
    profile has no runout against itself, and the reconstruction's deposit
    front is at 70 m (its runout about 20 m from the toe at 90 m)."""
    sec = geo.section()
    pre = geo.read_profile(geo.DATA / "pre_slide_profile.csv")
    pos, vol = lattice_below(sec.surface, z_base=sec.params.z_base)
    surf = post.surface_from_points(pos, vol, 0.0, 200.0, 2.5)
    mat = np.full(len(pos), geo.SAND)
    m = post.metrics(surf, surf, pre, sec.survey, sec, pos, mat, vol, vol, vol, vol)
    assert abs(m["area_survey_change"]) < 1e-3
    assert m["runout"] == 0.0 and m["crest_retreat"] == 0.0
    assert 88.0 < m["toe_pre"] < 93.0
    assert 69.0 < m["toe_survey"] < 73.0
    assert 15.0 < m["runout_survey"] < 23.0
    assert m["rms_pre_vs_survey"] > 1.0
    assert m["rms_initial_vs_pre"] < 2.5 / 3
    assert m["mass_change"] == 0.0 and m["particle_area_change"] == 0.0
    # the lifted lattice surface matches the area below the profile to a few tenths of a %
    assert abs(m["area_initial"] / m["area_pre"] - 1) < 5e-3


# ---------------------------------------------------------------- the slide (coarse)
def test_contact_params():
    """slide.Params carries the whole contact choice: pympm's defaults by
    default, the earlier setting (the README's "earlier contact") on request."""
    import pympm
    from casestudy.lonstrup import slide as L
    c, d = L.contact(L.Params()), pympm.Contact()
    assert (c.normals, c.detect, c.min_share) == (d.normals, d.detect, d.min_share)
    assert (c.normals, c.detect, c.min_share) == ("colour", "domains", 0.03)
    o = L.contact(L.Params(normals="hierarchy", detect="velocity", min_share=0.0))
    assert (o.normals, o.detect, o.min_share) == ("hierarchy", "velocity", 0.0)
    assert o.order == [geo.SAND, geo.CLAY] and o.mu(geo.CLAY, geo.SAND) == 0.6


def test_slide_quick_runs_and_writes(tmp_path):
    """Coarse grid: with pympm's default contact and with the earlier one
    (normals="hierarchy", detect="velocity", min_share=0) the natural
    density does not meet the quick trigger criterion, and the stop
    criterion ends the default run with the clay where it was; a heavy
    clay slides along the interface and reaches the beach,
    the HDF5 file holds the paper's snapshot times reached and the history,
    and the evaluation returns finite metrics.

    "Stands" is tested as the bisection's own criterion over its own
    duration (threshold 1 m in T_short = 1.5 s in quick mode)."""
    from dataclasses import replace
    from casestudy.lonstrup import slide as L
    import h5py
    p = L.QUICK()
    st = L.settle(p)
    # the natural density stands with the default contact (min_share 0.03;
    # measured on this grid: 0.42 m in 1.5 s; full grid 0.92 m in 3 s) and
    # with the earlier one (0.21 m; full grid 0.40 m).  With min_share 0.2,
    # an intermediate default, it slid (1.48 m; full grid 3.27 m; README
    # "Earlier and default contact").
    po = replace(p, normals="hierarchy", detect="velocity", min_share=0.0)   # the earlier contact
    for q in (p, po):
        r0 = L.run(st, q, 1900.0, t_end=p.T_short, stop=False, keep=())
        assert not r0.failure and not L.slid(r0, q), (q.min_share, r0.history["disp_clay"].max())
    # at the natural density the stop criterion (the clay's windowed sliding
    # kinetic energy below 1 % of its peak) ends the run well before t_end,
    # with the clay front where it started (measured, default contact:
    # 5.00 s, 0.6 m; earlier contact 4.15 s, 0.23 m)
    rs = L.run(st, p, 1900.0, keep=())
    h = rs.history
    assert rs.stopped == "kinetic" and h["t"][-1] < p.t_end - 1.0, (rs.stopped, h["t"][-1])
    assert abs(h["clay_front"][-1] - h["clay_front"][0]) < 1.0 and not L.reached_beach(rs, p)
    assert np.isnan(h["slide_kinetic"][0]) and np.nanmax(h["slide_kinetic"]) > 0
    # a heavy clay reaches the beach by the paper's 5.8 s (the runout bisection's criterion)
    rb = L.run(st, p, 8000.0, t_end=p.T_beach, stop=False, keep=())
    assert L.reached_beach(rb, p), np.nanmin(rb.history["clay_front"])
    out = tmp_path / "slide.h5"
    r = L.run(st, p, 8000.0, t_end=3.0, output=out)
    assert not r.failure, r.failure
    assert r.history["disp_clay"][-1] > 1.0
    assert r.contact["bodies"][:2] == [0, 1]
    with h5py.File(out, "r") as f:
        times = sorted(float(f["step"][s].attrs["time"]) for s in f["step"])
        assert "history" in f and len(f["history/t"]) == len(r.history["t"])
        rec = json.loads(f["history"].attrs["params"])
    assert (rec["normals"], rec["detect"], rec["min_share"]) == (p.normals, p.detect, p.min_share)
    for t in (0.0, 2.9, 3.0):
        assert any(abs(t - x) < 1e-9 for x in times), times
    assert (tmp_path / "slide.xdmf").exists()
    ev = L.evaluate(r)
    m = ev["metrics"]
    assert np.isfinite(m["runout"]) and m["runout"] > 0
    assert m["mass_change"] == 0.0


def test_report_notebook_quick(tmp_path, monkeypatch):
    """The report executes in quick mode (coarse grid, short runs)."""
    import jupytext
    from nbclient import NotebookClient
    monkeypatch.setenv("PYMPM_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("PYMPM_CASESTUDY_OUT", str(tmp_path))
    monkeypatch.setenv("PYTHONPATH", str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    nb = jupytext.read(ROOT / "casestudy" / "lonstrup" / "report.py")
    NotebookClient(nb, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(ROOT)}}).execute()
    assert (tmp_path / "slide.h5").exists() and (tmp_path / "slide.xdmf").exists()
