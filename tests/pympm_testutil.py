"""Small scenes for the tests that build and run in milliseconds."""
import pympm
from pympm import geometry

E, NU, RHO = 1e6, 0.3, 1000.0


def block_scene(interp="mpm", dt=1e-4, velocity=(0.0, 0.0), gravity=(0.0, -9.81),
                nx=12, ny=12, h=0.1, box=(0.4, 0.0, 0.8, 0.4), bc=None, **kw):
    grid = pympm.Grid(h=h, nx=nx, ny=ny, bc=bc if bc is not None else {"ymin": "slip"})
    scene = pympm.Scene(grid, interp=interp, dt=dt, gravity=gravity, **kw)
    scene.add_particles(geometry.rectangle(*box, h=h), pympm.Elastic(E, NU, RHO),
                        velocity=velocity)
    return scene

