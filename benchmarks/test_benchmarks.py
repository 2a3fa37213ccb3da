"""Quick versions of the benchmark sweeps: the machinery, not the speed.

Nothing here asserts a time or a rate (speed is measured by ``make bench``);
the tests check the Pareto front, the stability search, the automatic time
step against a fixed one, and that the sweeps and the notebook run.
"""
import json
import math
import os
import subprocess
import sys

import pytest

import pympm
from benchmarks import accuracy, cheapest, dominated, pareto_front, scaling, stability
from verification.cases import incline

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_pareto_front_is_non_dominated_and_complete():
    recs = [{"wall": w, "error": e} for w, e in
            [(1, 0.5), (2, 0.1), (2, 0.2), (3, 0.1), (4, 0.01), (0.5, 0.9), (5, 0.02),
             (6, math.inf), (1, 0.5)]]
    recs.append({"wall": 7, "error": None})
    front = pareto_front(recs)
    assert [(r["wall"], r["error"]) for r in front] == [(0.5, 0.9), (1, 0.5), (2, 0.1),
                                                        (4, 0.01)]
    finite = [r for r in recs if r["error"] is not None and math.isfinite(r["error"])]
    for r in front:
        assert not dominated(r, finite)
    for r in finite:
        if r not in front:
            assert dominated(r, front) or any(f["wall"] == r["wall"] and f["error"] == r["error"]
                                              for f in front)
    tab = dict(cheapest(recs, (0.1, 0.01, 0.001)))
    assert tab[0.1]["wall"] == 2 and tab[0.01]["wall"] == 4 and tab[0.001] is None


def test_quick_accuracy_sweep():
    out = accuracy.run_all(quick=True, cases=("bar",))
    recs = out["records"]
    assert len(recs) == len(accuracy.configurations("bar", quick=True))
    for r in recs:
        assert r["particles"] > 0 and r["steps"] > 0 and r["wall"] > 0
        assert r["error"] is not None and 0 < r["error"] < 1
    front = [recs[i] for i in out["fronts"]["bar"]]
    assert front and all(not dominated(r, recs) for r in front)
    # the table picks, for each target, the cheapest run that reaches it
    for row in out["table"]:
        ok = [r for r in recs if r["error"] <= row["target"]]
        if ok:
            assert row["wall"] == min(r["wall"] for r in ok)
        else:
            assert "wall" not in row


def test_failed_run_is_recorded_not_raised():
    # MPM hats with one point per cell at 256 cells lose the bar (measured:
    # JacobianError with USL); a failure becomes a record without an error
    r = accuracy.run_one("bar", 256, 1, "mpm", "usl")
    assert r["error"] is None and r["failure"].startswith("JacobianError")


def test_disks_in_the_sweep():
    out = accuracy.run_all(quick=True, cases=("disks",))
    recs = out["records"]
    assert {r["variant"] for r in recs} == {"domains", "velocity", "gap1"}
    for r in recs:
        assert not r["failure"] and r["steps"] == 3500 and r["particles"] == 416
        # the error is the energy change the rebound and energy records measure
        assert r["error"] == pytest.approx(abs(r["energy_loss"]), rel=0, abs=0)
        assert 0 < r["error"] < 0.2 and 0.5 < r["rebound"] < 1.0 and r["separated"]
    assert {t["target"] for t in out["table"]} == set(accuracy.TARGETS)
    assert out["table_rebound"] and all(t["case"] == "disks" for t in out["table_rebound"])


def test_disks_blow_up_is_a_failure_not_a_result():
    # the paper's velocity test alone at h = 0.025 with uGIMP: a particle
    # leaves the grid at t = 2.2 s (docs/MEASUREMENTS.md, Contact)
    r = accuracy.run_one("disks", 0.025, 2, "ugimp", "usf", 0.0, "velocity")
    assert r["error"] is None and r["failure"].split(":")[0] in stability.UNSTABLE_NAMES
    assert 1000 < r["steps"] < 3500
    rows = accuracy.table([r])
    assert all(not t["reached"] and "best_error" not in t for t in rows)
    assert accuracy.fronts([r]) == {"disks": []}


def test_table_says_when_a_target_is_not_reached():
    recs = [{"case": "c", "res_name": "n", "res": n, "ppc": 2, "interp": "ugimp",
             "scheme": "usf", "wall": w, "error": e, "particles": 1, "steps": 1, "failure": f}
            for n, w, e, f in [(4, 1.0, 0.2, ""), (8, 2.0, 0.05, ""), (16, 3.0, 0.02, ""),
                               (32, 0.5, 0.0001, "not settled")]]
    rows = {t["target"]: t for t in accuracy.table(recs)}
    assert rows[0.1]["reached"] and rows[0.1]["res"] == 8
    # the unsettled run is not a result: 1 % and 0.1 % are not reached
    assert not rows[0.01]["reached"] and rows[0.01]["best_error"] == 0.02
    assert rows[0.01]["best_res"] == 16 and "wall" not in rows[0.001]


def test_stability_search_finds_the_limit():
    recs = stability.courant_sweep("block", interps=("ugimp",), ppcs=(2,),
                                   courants=(0.5, 3.0), bisect=2)
    grid = [r for r in recs if not r["refine"]]
    assert [r["stable"] for r in grid] == [True, False]
    assert grid[1]["failure"] in stability.UNSTABLE_NAMES
    lim = stability.largest_stable(recs)[("block", "usf", "ugimp", 2)]
    lo, hi, _ = lim
    assert 0.5 <= lo < hi <= 3.0
    # the bisection narrowed the bracket: two runs inside (0.5, 3.0)
    assert hi - lo == pytest.approx(2.5 / 4)


def test_unstable_run_is_reported_with_step():
    r = stability.block_run("mpm", 2, 3.0)
    assert not r["stable"] and r["fail_step"] > 0
    assert f"step {r['fail_step']}" in r["message"]


def test_auto_dt_is_stable_where_a_large_fixed_dt_is_not():
    fixed = stability.block_run("ugimp", 2, 3.0)
    auto = stability.block_run("ugimp", 2, 0.3, auto=True)
    assert not fixed["stable"]
    assert auto["stable"] and auto["time"] == pytest.approx(
        max(stability.block_t_end(), stability.MIN_STEPS * 0.3 * stability.BLOCK["h"]
            / pympm.Elastic(1e6, 0.3, 1000.0).wave_speed()), rel=1e-9)
    twin = stability.block_run("ugimp", 2, 0.3)
    # the automatic step is never longer than the fixed one at rest
    assert auto["steps"] >= twin["steps"]


def _reported_as_pympm_error(r):
    """A stable record has a finite energy peak below the growth bound; an
    unstable one names a pympm error class and carries no result."""
    if r["stable"]:
        return not r["failure"] and (r["peak"] is None or r["peak"] < stability.GROWTH)
    return r["failure"] in stability.UNSTABLE_NAMES and r["message"]


def test_quick_stability_and_scaling_run():
    s = stability.run_all(quick=True)
    assert s["limits"] and all(r["unstable"] is not None for r in s["limits"])
    # a stability map and a largest stable Courant number for every update scheme
    assert {r["scheme"] for r in s["limits"]} == set(stability.SCHEMES)
    assert {(r["scheme"], r["interp"]) for r in s["per_scheme"]} == \
        {(r["scheme"], r["interp"]) for r in s["limits"]}
    for r in s["per_scheme"]:
        assert 0.3 <= r["stable"] < 3.0 and not r["capped"]
    assert all(r["stable"] for r in s["auto"][0::2])
    for part in ("courant", "auto", "contrast", "collapse", "slide"):
        assert s[part] and all(_reported_as_pympm_error(r) for r in s[part]), part
    # stiffness contrast up to 10^4
    assert max(r["ratio"] for r in s["contrast"]) == 1e4
    # large deformation: the collapsing column ends below half its height
    # (measured 0.36 for uGIMP at C = 0.6); a failed run has no height
    for r in s["collapse"]:
        assert (r["height"] is not None and r["height"] < 0.5) if r["stable"] else \
            r["height"] is None
    assert any(r["stable"] for r in s["collapse"])
    # a block sliding over many cells, within the incline case's tolerance
    for r in s["slide"]:
        assert r["stable"] and r["cells"] > 20 and r["error"] < incline.TOL
    g = scaling.run_all(quick=True)
    assert {r["threads"] for r in g["n_sweep"]} == {1, 2}
    assert all(r["nodes"] > 0 and r["pups"] > 0 and r["pups_cpu"] > 0 for r in g["n_sweep"])
    one = [r for r in g["n_sweep"] if r["threads"] == 1]
    assert all(r["step_seconds"] == r["cpu_seconds"] / r["steps"] for r in one)
    assert len(g["model_check"]) == len(one) and g["cost"]["fits"]
    rows = {r["row"] for r in g["savings"]}
    assert any("body" in r for r in rows) and any("Mohr" in r for r in rows)
    assert any("grid" in r for r in rows) and any("gauss" in r for r in rows)
    # the skip conditions themselves: contact enabled with one body present,
    # a Mohr-Coulomb material that takes the yield test and never returns
    assert any("contact on with one body" in r for r in rows)
    never = [r for r in g["savings"] if "never yields" in r["row"]]
    assert never and never[0]["note"].endswith(": 0")
    for r in g["savings"]:
        assert r["t_a"] > 0 and r["t_b"] > 0 and r["condition"] and r["speedup_wall"] > 0
        assert r["per_particle"] == pytest.approx(r["speedup"] * r["n_a"] / r["n_b"])


def test_cli_and_notebook(tmp_path):
    out = tmp_path / "b.json"
    env = dict(os.environ, PYTHONPATH=ROOT, MPLBACKEND="Agg")
    subprocess.run([sys.executable, "-m", "benchmarks", "--quick", "--only", "accuracy",
                    "--out", str(out)], check=True, cwd=ROOT, env=env, capture_output=True)
    data = json.loads(out.read_text())
    assert data["meta"]["quick"] and data["accuracy"]["records"]
    # the notebook runs on these data (only its accuracy part has any)
    pytest.importorskip("jupytext")
    nb = tmp_path / "b.ipynb"
    bindir = os.path.dirname(sys.executable)
    subprocess.run([os.path.join(bindir, "jupytext"), "--quiet", "--to", "ipynb", "-o", str(nb),
                    os.path.join(ROOT, "benchmarks", "notebooks", "benchmarks.py")],
                   check=True, env=env)
    subprocess.run([os.path.join(bindir, "jupyter"), "nbconvert", "--to", "html", "--execute",
                    "--ExecutePreprocessor.kernel_name=python3",
                    "--output-dir", str(tmp_path), "--output", "b", str(nb)],
                   check=True, env=dict(env, BENCH_JSON=str(out)), capture_output=True)
    assert (tmp_path / "b.html").stat().st_size > 0
