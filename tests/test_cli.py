"""Command line: TOML scenes and the benchmark."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import pympm
from pympm import io as pio

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def cli(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "pympm", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, env=env, timeout=300)


def test_run_scene_file(tmp_path):
    out = tmp_path / "block.h5"
    r = cli("run", EXAMPLES / "falling_block.toml", "--output", out)
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    assert summary["steps"] == 500 and summary["time"] == pytest.approx(0.1)
    snaps = pio.read(out)
    assert [s["step"] for s in snaps] == list(range(0, 501, 50))
    assert snaps[-1]["pos"].shape == (summary["particles"], 2)  # (n, k)
    assert (tmp_path / "block.xdmf").exists()
    assert "100%" in r.stderr and "t = 0.1/0.1 s" in r.stderr  # progress in a log


@pytest.mark.parametrize("name", ["falling_block.toml", "disk_on_wedge.toml"])
def test_examples_load(name):
    scene, opts = pympm.load_scene(EXAMPLES / name)
    assert scene.n > 0 and ("t_end" in opts or "steps" in opts)
    scene.build()


def test_unknown_key_is_named(tmp_path):
    text = (EXAMPLES / "falling_block.toml").read_text().replace("pic = 0.0", "picc = 0.0")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    with pytest.raises(pympm.InvalidInputError, match="picc"):
        pympm.load_scene(bad)
    r = cli("run", bad)
    assert r.returncode != 0 and "picc" in r.stderr


def test_scene_file_errors(tmp_path):
    base = (EXAMPLES / "falling_block.toml").read_text()
    for old, new, word in [('shape = "rectangle"', 'shape = "hexagon"', "hexagon"),
                           ('material = "rubber"', 'material = "steel"', "steel"),
                           ("[run]", "[run]\ncolour = 1", "colour"),
                           ("E = 1e6", "E = 1e6\nyield = 3", "yield")]:
        p = tmp_path / "s.toml"
        p.write_text(base.replace(old, new))
        with pytest.raises(pympm.InvalidInputError, match=word):
            pympm.load_scene(p)


def bench(threads, interp="ugimp", *extra):
    # above 4096 particles, below which the core runs on one thread
    r = cli("bench", "--particles", 6000, "--steps", 20, "--interp", interp,
            "--threads", threads, *extra)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 1
    return json.loads(lines[0])


def test_bench_json_and_thread_checksums():
    one, two = bench(1), bench(2)
    for rec in (one, two):
        assert {"pups", "particles", "steps", "threads", "interp", "scheme", "seconds",
                "checksum", "openmp"} <= set(rec)
        assert rec["steps"] == 20 and rec["interp"] == "ugimp" and rec["pups"] > 0
        assert abs(rec["particles"] - 6000) < 600
    assert (one["threads"], two["threads"]) == (1, 2)
    assert one["checksum"] == two["checksum"]


@pytest.mark.parametrize("material", ["sand", "clay"])
def test_bench_plastic_materials_return_everywhere(material):
    """The soil benches are (nearly) fully plastic, and thread-independent."""
    one, two = (bench(t, "ugimp", "--material", material) for t in (1, 2))
    assert one["checksum"] == two["checksum"] and one["returns"] == two["returns"]
    ret = one["returns"]
    assert one["material"] == material and ret["returned"] > 0.95
    regions = ret["plane"] + ret["compression line"] + ret["extension line"] + ret["apex"]
    assert abs(regions - ret["returned"]) < 1e-12
