"""No point leaves through a slip, fixed or frictional wall (issue 12).

A cohesionless Mohr-Coulomb column (0.2 x 0.4 m, h = 0.01, 120 x 120 cells: sand that hits the far wall splashes up)
collapses against walls at xmin, ymin and xmax for 10 000 steps; its points
spread along the floor, press into the corner and run into the far wall
(frictionless slip: the sand does not stop before it).  The nodes on and beyond a wall do not move into it, but a
point's stencil also holds interior nodes that do, so without the
position clamp of the particle update a centre was carried past the wall
(seen: 9.8e-8 m at step 3 988, then BoundsError on the next step).
"""
import numpy as np
import pytest

import pympm
from pympm.geometry import rectangle
from pympm.grid import INTERPS

H = 0.01


def _column(interp, wall, steps):
    bc = {"xmin": wall, "ymin": wall, "xmax": wall}
    mu = {"xmin": 0.3, "ymin": 0.3, "xmax": 0.3} if wall == "friction" else None
    grid = pympm.Grid(h=H, nx=120, ny=120, bc=bc, wall_mu=mu)
    mat = pympm.MohrCoulomb(E=2e6, nu=0.3, rho=2000.0, c=0.0, phi=30.0)
    dt = 0.3 * H / mat.wave_speed()
    scene = pympm.Scene(grid, interp=interp, dt=dt, gravity=(0.0, -9.81))
    scene.add_particles(rectangle(0.0, 0.0, 0.2, 0.4, H), mat)
    sim = scene.build()
    low = []
    sim.run(steps, every=100,
            callback=lambda s, step, t: low.append((s.pos[:, 0].min(), s.pos[:, 1].min(),
                                                    1.2 - s.pos[:, 0].max())))
    return sim, np.array(low)


@pytest.mark.parametrize("interp", INTERPS)
def test_no_point_leaves_through_a_slip_wall(interp):
    sim, low = _column(interp, "slip", 10_000)
    assert sim.step == 10_000
    assert low.min() >= 0.0, f"{interp}: a centre at {low.min():.3e} m, past the wall"
    # the column did collapse: points spread along the floor, away from the wall
    assert sim.pos[:, 0].max() > 0.3, f"{interp}: runout {sim.pos[:, 0].max():.3f} m"


@pytest.mark.parametrize("wall", ["fixed", "friction"])
def test_no_point_leaves_through_other_walls(wall):
    sim, low = _column("ugimp", wall, 10_000)
    assert low.min() >= 0.0, f"{wall}: a centre at {low.min():.3e} m, past the wall"
