"""The run files as other tools read them: meshio (XDMF time series, VTU
export), the atomic XDMF sidecar, and progress with dt = "auto"."""
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

import pympm
from pympm import io as pio
from pympm.geometry import rectangle

# the XDMF / export point arrays of a Mohr-Coulomb scene
ARRAYS = {"velocity": 3, "mass": 1, "vol0": 1, "half0": 2, "F": 4, "stress": 4, "material": 1,
          "body": 1, "plastic_strain": 1, "plastic_volumetric_strain": 1, "dilation_cutoff": 1,
          "void_ratio": 1}


def sand_scene(dt=5e-4, **kw):
    """A cohesionless column collapsing under gravity: it yields at once."""
    grid = pympm.Grid(h=0.1, nx=30, ny=12, bc={"ymin": "fixed", "xmin": "slip", "xmax": "slip"})
    sc = pympm.Scene(grid, dt=dt, gravity=(0.0, -9.81), **kw)
    sc.add_particles(rectangle(0.0, 0.0, 0.6, 0.8, 0.1),
                     pympm.MohrCoulomb(E=5e6, nu=0.3, rho=1800.0, c=0.0, phi=30.0))
    return sc


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    path = tmp_path_factory.mktemp("run") / "sand.h5"
    sim = sand_scene().build()
    sim.run(200, every=50, output=path)
    return sim, path


def expected(sim):
    """The point arrays the files must hold, from the simulation's views
    (the files keep a column per component, (n, 1) for a scalar)."""
    vel = np.zeros((sim.n, 3))
    vel[:, :2] = sim.vel
    out = {"velocity": vel, "stress": sim.stress, "F": sim.F, "mass": sim.mass[:, None],
           "material": sim.material[:, None], "void_ratio": sim.void_ratio()[:, None]}
    for i, name in enumerate(("plastic_strain", "plastic_volumetric_strain", "dilation_cutoff")):
        out[name] = sim.state[:, i:i + 1]
    return out


def check_points(points, cells, pos):
    assert points.shape == (len(pos), 3)
    np.testing.assert_array_equal(points[:, :2], pos)
    assert np.all(points[:, 2] == 0.0)
    assert [c.type for c in cells] == ["vertex"] and len(cells[0].data) == len(pos)


def check_data(data, sim):
    assert {k: (v.shape[1] if v.ndim == 2 else 1) for k, v in data.items()} == ARRAYS
    for name, value in expected(sim).items():
        np.testing.assert_array_equal(np.reshape(data[name], value.shape), value, err_msg=name)
    assert data["plastic_strain"].max() > 0  # the column has yielded


def test_xdmf_time_series_with_meshio(run):
    sim, path = run
    with meshio.xdmf.TimeSeriesReader(pio.xdmf_path(path)) as reader:
        points, cells = reader.read_points_cells()
        assert reader.num_steps == 5
        times = []
        for k in range(reader.num_steps):
            t, data, _ = reader.read_data(k)
            times.append(t)
    assert times == pytest.approx([0.0, 0.025, 0.05, 0.075, 0.1])
    # meshio takes the points of the first grid (a fixed mesh); the data are the last
    check_points(points, cells, pio.read(path)[0]["pos"])
    check_data(data, sim)


def test_export_vtu_last_and_any_step(run, tmp_path):
    sim, path = run
    pio.export(path, tmp_path / "last.vtu")
    m = meshio.read(tmp_path / "last.vtu")
    check_points(m.points, m.cells, sim.pos)
    check_data(m.point_data, sim)
    pio.export(path, tmp_path / "s50.vtk", step=50)
    first = pio.read(path)[1]
    assert first["step"] == 50
    m = meshio.read(tmp_path / "s50.vtk")
    np.testing.assert_array_equal(m.points[:, :2], first["pos"])
    np.testing.assert_array_equal(m.point_data["stress"], first["stress"])
    with pytest.raises(pympm.InvalidInputError, match="no snapshot at step 51.*steps 0..200"):
        pio.export(path, tmp_path / "x.vtu", step=51)
    with pytest.raises(pympm.InvalidInputError, match="unknown suffix '.vtp'.*use .vtu"):
        pio.export(path, tmp_path / "x.vtp")
    with pytest.raises(pympm.OutputError, match="cannot read"):
        pio.export(tmp_path / "missing.h5", tmp_path / "x.vtu")


def test_hdf5_rows_are_particles(run):
    sim, path = run
    last = pio.read(path)[-1]
    assert last["pos"].shape == (sim.n, 2) and last["F"].shape == (sim.n, 4)
    assert last["plastic_strain"].shape == (sim.n, 1) and "state" not in last
    assert pio.state_names(sim.materials, 4)[2:] == ["dilation_cutoff", "state_3"]


def test_sidecar_replaced_atomically_in_constant_work(tmp_path, monkeypatch):
    sim = sand_scene().build()
    path = tmp_path / "kill.h5"
    built = []
    grid_xml = pio.RunWriter._grid_xml
    monkeypatch.setattr(pio.RunWriter, "_grid_xml",
                        lambda self, *a: built.append(a[0]) or grid_xml(self, *a))
    writer = pio.RunWriter(path, sim)
    for _ in range(3):
        writer.write(sim)
        sim.run(10, progress=False)
    assert built == ["000000", "000010", "000020"]  # each snapshot's grid built once

    def killed(src, dst):
        raise KeyboardInterrupt  # as if killed between writing and renaming
    monkeypatch.setattr(pio.os, "replace", killed)
    with pytest.raises(KeyboardInterrupt):
        writer.write(sim)
    writer.close()
    root = ET.parse(pio.xdmf_path(path)).getroot()  # the last complete sidecar
    assert [g.get("Name") for g in root.iter("Grid")][1:] == ["step000000", "step000010",
                                                              "step000020"]


def test_progress_of_run_until_with_auto_dt(capsys):
    sim = sand_scene(dt="auto").build()
    sim.run_until(0.02, progress=True)
    err = capsys.readouterr().err
    assert "100%" in err and f"t = 0.02/0.02 s, {sim.step} steps" in err
    assert "1000000000000" not in err
