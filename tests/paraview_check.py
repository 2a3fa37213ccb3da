"""Open a pympm run in ParaView's own readers and render it (``make paraview-check``).

Two steps, two interpreters:

``python tests/paraview_check.py write RUN.h5``
    runs a sand column collapsing under gravity (Mohr-Coulomb, c = 0,
    phi = 30 degrees) with output, and writes ``RUN.json``: the particle
    count, the point arrays with their component counts and the range of the
    plastic strain at the last snapshot;
``pvbatch tests/paraview_check.py check RUN.xdmf PICTURE.png``
    opens ``RUN.xdmf`` with ``OpenDataFile`` (which picks ParaView's default
    XDMF reader), asserts the reader, the snapshot times, the point count,
    the array names and the plastic-strain range, does the same with the
    other two XDMF readers, and renders the last snapshot coloured by the
    plastic strain (up to its 95th percentile) into ``PICTURE.png``.

Not a pytest module: it needs ParaView (Debian's ``paraview`` and
``python3-paraview``).
"""
import json
import os
import sys


def write(h5):
    import numpy as np

    import pympm
    from pympm.geometry import rectangle
    h = 0.025
    grid = pympm.Grid(h=h, nx=100, ny=36, bc={"ymin": "fixed", "xmin": "slip", "xmax": "slip"})
    scene = pympm.Scene(grid, interp="ugimp", dt=1e-4, gravity=(0.0, -9.81))
    scene.add_particles(rectangle(0.0, 0.0, 0.6, 0.8, h),
                        pympm.MohrCoulomb(E=5e6, nu=0.3, rho=1800.0, c=0.0, phi=30.0))
    sim = scene.build()
    sim.run(6000, every=500, output=h5)
    mesh = pympm.io.mesh(h5)
    eps = mesh.point_data["plastic_strain"]
    expect = {"points": sim.n, "times": [s["time"] for s in pympm.io.read(h5)],
              "arrays": {k: int(np.shape(v)[1]) for k, v in mesh.point_data.items()},
              "plastic_strain": [float(eps.min()), float(eps.max())],
              "plastic_strain_p95": float(np.percentile(eps, 95))}
    with open(os.path.splitext(h5)[0] + ".json", "w") as f:
        json.dump(expect, f, indent=1)
    print(f"paraview-check: {h5}: {sim.n} particles, {len(expect['times'])} snapshots")


def loaded(src, t):
    """Point count, arrays and plastic-strain range of reader ``src`` at time t."""
    src.UpdatePipeline(t)
    info = src.GetDataInformation()
    arrays = {a.GetName(): a.GetNumberOfComponents() for a in src.PointData}
    rng = list(src.PointData["plastic_strain"].GetRange()) if "plastic_strain" in arrays else None
    return info.GetNumberOfPoints(), info.GetNumberOfCells(), arrays, rng


def check(xdmf, png):
    from paraview import simple as pv
    with open(os.path.splitext(xdmf)[0] + ".json") as f:
        expect = json.load(f)
    src = pv.OpenDataFile(xdmf)
    name = src.GetXMLName()
    assert name in ("Xdmf3ReaderS", "Xdmf3ReaderT"), name
    times = list(src.TimestepValues)
    assert len(times) == len(expect["times"]), (times, expect["times"])
    assert max(abs(a - b) for a, b in zip(times, expect["times"])) < 1e-9, times
    for reader in (src, pv.Xdmf3ReaderT(FileName=[xdmf]), pv.XDMFReader(FileNames=[xdmf])):
        points, cells, arrays, rng = loaded(reader, times[-1])
        label = reader.GetXMLName()
        assert points == cells == expect["points"], (label, points, cells)
        assert arrays == expect["arrays"], (label, arrays)
        lo, hi = expect["plastic_strain"]
        assert abs(rng[0] - lo) <= 1e-12 * hi and abs(rng[1] - hi) <= 1e-12 * hi, (label, rng)
        print(f"paraview-check: {label}: {points} points, {cells} vertex cells, "
              f"{len(arrays)} arrays, plastic strain {rng[0]:.3g}..{rng[1]:.3g}")
    # the picture: the last snapshot, points coloured by the plastic strain
    view = pv.GetActiveViewOrCreate("RenderView")
    view.ViewSize = [1400, 560]
    view.ViewTime = times[-1]
    view.OrientationAxesVisibility = 0
    view.Background = [1.0, 1.0, 1.0]
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    disp = pv.Show(src, view)
    disp.SetRepresentationType("Points")
    disp.PointSize = 4
    pv.ColorBy(disp, ("POINTS", "plastic_strain"))
    lut = pv.GetColorTransferFunction("plastic_strain")
    lut.ApplyPreset("Viridis (matplotlib)", True)
    lut.RescaleTransferFunction(0.0, expect["plastic_strain_p95"])  # the toe's few above
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "equivalent plastic strain"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0.1, 0.1, 0.1]
    bar.Visibility = 1
    text = pv.Text(Text=f"sand column, c = 0, phi = 30 deg, t = {times[-1]:.2f} s "
                        f"({expect['points']} particles), read by {name}")
    tdisp = pv.Show(text, view)
    tdisp.Color = [0.1, 0.1, 0.1]
    tdisp.WindowLocation = "Upper Center"
    view.InteractionMode = "2D"
    pv.ResetCamera(view)
    view.CameraPosition = [0.75, 0.36, 5.0]
    view.CameraFocalPoint = [0.75, 0.36, 0.0]
    view.CameraParallelScale = 0.47
    pv.Render(view)
    pv.SaveScreenshot(png, view, ImageResolution=[1400, 560])
    print(f"paraview-check: {png}")


if __name__ == "__main__":
    mode, *args = sys.argv[1:]
    {"write": write, "check": check}[mode](*args)
