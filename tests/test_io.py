"""HDF5 output and the XDMF sidecar."""
import json
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

import pympm
from pympm import io as pio
from pympm_testutil import block_scene

FIELDS = {"pos": 2, "vel": 2, "mass": 1, "vol0": 1, "half0": 2, "F": 4, "stress": 4,
          "material": 1, "body": 1}


def test_run_file_layout(sim, tmp_path):
    path = tmp_path / "run.h5"
    sim.run(30, every=10, output=path)
    with h5py.File(path, "r") as f:
        for key in ("version", "git", "params", "units"):
            assert key in f.attrs
        params = json.loads(f.attrs["params"])
        assert params["grid"]["nx"] == 12 and params["solver"]["interp"] == "mpm"
        assert params["materials"][0]["E"] == 1e6
        json.loads(f.attrs["units"])
        assert sorted(f["step"]) == ["000000", "000010", "000020", "000030"]
        g = f["step/000020"]
        assert g.attrs["step"] == 20 and g.attrs["time"] == pytest.approx(2e-3)
        for name, nc in FIELDS.items():
            ds = g["particles"][name]
            assert ds.shape == (sim.n, nc) and ds.compression == "gzip"
        assert "state" not in g["particles"]  # n_state = 0
    snaps = pio.read(path)
    assert [s["step"] for s in snaps] == [0, 10, 20, 30]
    np.testing.assert_array_equal(snaps[-1]["pos"], sim.pos)  # views and files are (n, k)
    np.testing.assert_array_equal(snaps[-1]["stress"], sim.stress)
    assert snaps[0]["material"].dtype == np.int32


def test_output_without_every_has_first_and_last(sim, tmp_path):
    path = tmp_path / "ends.h5"
    sim.run(15, output=path)
    assert [s["step"] for s in pio.read(path)] == [0, 15]


def test_failed_run_keeps_snapshots(tmp_path):
    sim = block_scene(velocity=(20.0, 0.0), gravity=(0.0, 0.0), bc={}).build()
    path = tmp_path / "fail.h5"
    with pytest.raises(pympm.BoundsError) as ei:
        sim.run(1000, every=5, output=path)
    fail_step = ei.value.step
    snaps = pio.read(path)
    ok = [s for s in snaps if s["status"] == "ok"]
    assert len(ok) >= 2 and ok[-1]["step"] < fail_step
    assert [s["step"] for s in ok] == list(range(0, ok[-1]["step"] + 1, 5))
    assert snaps[-1]["status"] == "BoundsError"
    for s in ok:
        assert s["pos"].shape == (sim.n, 2) and np.all(np.isfinite(s["pos"]))
    # the sidecar lists every snapshot written
    root = ET.parse(pio.xdmf_path(path)).getroot()
    assert len(root.findall("./Domain/Grid/Grid")) == len(snaps)


def test_xdmf_well_formed(sim, tmp_path):
    path = tmp_path / "run.h5"
    sim.run(20, every=10, output=path)
    xdmf = tmp_path / "run.xdmf"
    root = ET.parse(xdmf).getroot()
    assert root.tag == "Xdmf"
    coll = root.find("./Domain/Grid")
    assert coll.get("GridType") == "Collection" and coll.get("CollectionType") == "Temporal"
    grids = coll.findall("Grid")
    assert len(grids) == 3
    times = [float(g.find("Time").get("Value")) for g in grids]
    assert times == pytest.approx([0.0, 1e-3, 2e-3])
    with h5py.File(path, "r") as f:
        for g in grids:
            topo = g.find("Topology")
            assert topo.get("TopologyType") == "Polyvertex"
            assert int(topo.get("NumberOfElements")) == sim.n
            assert g.find("Geometry").get("GeometryType") == "XYZ"
            names = {a.get("Name") for a in g.findall("Attribute")}
            assert {"velocity", "mass", "stress", "F", "material"} <= names
            assert "pos" not in names and "vel" not in names  # geometry, velocity
            for item in g.iter("DataItem"):
                if item.get("Format") != "HDF":
                    continue
                fname, dpath = item.text.strip().split(":", 1)
                assert fname == "run.h5"
                dims = tuple(int(d) for d in item.get("Dimensions").split())
                assert f[dpath].shape == dims
        xyz = f["step/000020/xdmf/xyz"][()]
        np.testing.assert_array_equal(xyz[:, :2], sim.pos)
        assert np.all(xyz[:, 2] == 0.0)


def test_read_attrs(sim, tmp_path):
    path = tmp_path / "run.h5"
    sim.run(1, output=path)
    a = pio.read_attrs(path)
    assert a["params"]["n_particles"] == sim.n
    assert a["units"]["stress"] == "Pa"
    assert a["git"]


def test_snapshots_at_requested_times(tmp_path):
    import h5py
    from pympm.geometry import rectangle
    grid = pympm.Grid(h=0.1, nx=20, ny=10, bc={"ymin": "slip"})
    sc = pympm.Scene(grid, dt=1e-3, gravity=(0.0, -9.81))
    sc.add_particles(rectangle(0.5, 0.0, 1.5, 0.5, 0.1), pympm.Elastic(1e6, 0.3, 1000.0))
    sim = sc.build()
    path = tmp_path / "snap.h5"
    sim.run(100, every=40, output=path, snapshots=[0.0123, 0.05, 0.05, 0.5])
    with h5py.File(path, "r") as f:
        times = sorted(float(g.attrs["time"]) for g in f["step"].values())
    # initial, every 40 steps (0.04, 0.08), the requested 0.0123 -> 0.013 and
    # 0.05 (once), the final state; 0.5 lies beyond the run
    assert np.allclose(times, [0.0, 0.013, 0.04, 0.05, 0.08, 0.1]), times
    with pytest.raises(pympm.InvalidInputError, match="output"):
        sim.run(10, snapshots=[0.2])
