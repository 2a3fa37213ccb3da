"""Running: callbacks, early stops, settle, run_until, progress bar."""
import io

import numpy as np
import pytest

import pympm
from pympm.progress import ProgressBar
from pympm_testutil import block_scene


def test_callback_every(sim):
    seen = []
    done = sim.run(50, every=10, callback=lambda s, step, t: seen.append((step, t)))
    assert done == 50 and sim.step == 50
    assert [s for s, _ in seen] == [10, 20, 30, 40, 50]
    np.testing.assert_allclose([t for _, t in seen], np.array([10, 20, 30, 40, 50]) * 1e-4)


def test_callback_sees_live_state(sim):
    ys = []
    sim.run(30, every=10, callback=lambda s, step, t: ys.append(s.pos[:, 1].mean()))
    assert ys[0] > ys[1] > ys[2]  # falling under gravity


def test_callback_true_stops(sim):
    done = sim.run(100, every=5, callback=lambda s, step, t: step >= 15)
    assert done == 15 and sim.step == 15


def test_callback_exception_is_reraised(sim):
    class Boom(Exception):
        pass

    def cb(s, step, t):
        if step == 20:
            raise Boom("from callback")

    with pytest.raises(Boom, match="from callback"):
        sim.run(100, every=10, callback=cb)
    assert sim.step == 20


def test_run_until(sim):
    sim.run_until(5e-3)
    assert sim.step == 50 and sim.time == pytest.approx(5e-3)
    sim.run_until(5e-3)
    assert sim.step == 50
    with pytest.raises(pympm.InvalidInputError, match="t_end"):
        sim.run_until(1e-3)


def test_settle_restores_damping():
    sim = block_scene(dt=2e-4).build()
    done = sim.settle(tol=1e-3, max_steps=20000, every=50)
    assert done < 20000
    assert sim.solver["damping"] == 0.0
    e = sim.energy()
    assert e["kinetic"] < 1e-3 * e["strain"]


def test_settle_warns_when_not_settled():
    sim = block_scene(dt=2e-4).build()
    with pytest.warns(pympm.NotSettledWarning):
        sim.settle(tol=1e-12, max_steps=100, every=50)


def test_energy_and_momentum(sim):
    e0 = sim.energy()
    assert e0["kinetic"] == 0.0 and e0["mass"] == pytest.approx(sim.mass.sum())
    sim.run(10)
    e = sim.energy()
    assert e["momentum"].shape == (2,) and e["momentum"][1] < 0
    t = sim.timing()
    assert t["steps"] == 10 and t["total"] >= 0
    sim.timing_reset()
    assert sim.timing()["steps"] == 0


def test_all_interps_run():
    for interp in ("mpm", "ugimp", "gauss1", "gauss2", "gauss3", "gauss4"):
        for scheme in ("usf", "usl", "musl"):
            sim = block_scene(interp=interp, scheme=scheme).build()
            sim.run(10)
            assert np.all(np.isfinite(sim.stress))


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_shows_anywhere_unless_off():
    log = io.StringIO()
    bar = ProgressBar(10, True, log, dt=0.01)
    bar.update(5, 0.05, force=True)
    bar.close(10, 0.1)
    lines = log.getvalue().splitlines()  # a log file: one line per redraw, no \r
    assert "\r" not in log.getvalue() and "50%" in lines[-2] and "100%" in lines[-1]
    assert "10/10 steps" in lines[-1] and "t = 0.1/0.1 s" in lines[-1]
    tty = _Tty()
    bar = ProgressBar(10, True, tty)
    bar.update(5, 1.0, force=True)
    bar.close(10)
    assert "\r" in tty.getvalue() and " 50%" in tty.getvalue()
    for enabled in (False, None):  # None: quiet for runs shorter than a second
        off = _Tty()
        bar = ProgressBar(10, enabled, off)
        bar.update(5, force=False)
        bar.close(10)
        assert off.getvalue() == ""


def test_progress_in_simulated_time_with_t_end():
    log = io.StringIO()
    bar = ProgressBar(10 ** 12, True, log, t0=0.0, t_end=0.2)  # dt = "auto"
    bar.update(613, 0.1, force=True)
    bar.close(1226, 0.2)
    text = log.getvalue()
    assert "50%" in text and "t = 0.1/0.2 s, 613 steps" in text
    assert "100%" in text and "1226 steps" in text and "1000000000000" not in text


def test_run_shows_progress_in_logs(sim, capsys):
    sim.run(10, progress=True)
    out = capsys.readouterr()
    assert out.out == "" and "10/10 steps, t = 0.001/0.001 s" in out.err
    sim.run(10)  # progress=None: a quick run prints nothing
    assert capsys.readouterr().err == ""
