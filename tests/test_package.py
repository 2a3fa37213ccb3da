"""The installed package: `import pympm` from anywhere, the `pympm` command,
its one-line errors, and the build's GSL check."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from pympm import io as pio

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
PYMPM = Path(sys.executable).parent / "pympm"
# A small, quick scene: the falling block cut to 40 steps.
SMALL = (EXAMPLES / "falling_block.toml").read_text()


def small_scene(tmp_path, text=SMALL, steps=40):
    p = tmp_path / "scene.toml"
    lines = [ln for ln in text.splitlines() if not ln.strip().startswith(("t_end", "steps"))]
    text = "\n".join(lines).replace("[run]", f"[run]\nsteps = {steps}")
    p.write_text(text)
    return p


def pympm(*args, cwd):
    """The console script, run outside the repository without PYTHONPATH."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    return subprocess.run([str(PYMPM), *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, env=env, timeout=300)


def one_line_error(r):
    assert r.returncode == 1, (r.returncode, r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pympm: "), r.stderr
    assert "Traceback" not in r.stderr
    return lines[0]


def test_import_from_any_directory(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run([sys.executable, "-c", "import pympm; print(pympm.__file__)"],
                       cwd=tmp_path, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    # .venv's editable install: the package of this repository
    assert Path(r.stdout.strip()).parent == ROOT / "pympm"


def test_console_script_runs_a_scene(tmp_path):
    assert PYMPM.exists()
    scene = small_scene(tmp_path)
    runs = []
    for threads in (1, 2):
        r = pympm("run", scene, "--threads", threads, "--quiet", "--output",
                  f"t{threads}.h5", cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        runs.append(json.loads(r.stdout.strip().splitlines()[-1]))
        assert (tmp_path / f"t{threads}.h5").exists()
    assert runs[0]["steps"] == 40
    # deterministic for any thread count
    assert runs[0]["kinetic"] == runs[1]["kinetic"]


def test_help_lists_the_subcommands(tmp_path):
    r = pympm("--help", cwd=tmp_path)
    assert r.returncode == 0
    for word in ("run", "bench", "convert"):
        assert word in r.stdout


@pytest.mark.parametrize("case", ["missing", "syntax", "value", "key", "threads"])
def test_user_errors_are_one_line(tmp_path, case):
    if case == "missing":
        line = one_line_error(pympm("run", tmp_path / "nope.toml", cwd=tmp_path))
        assert "nope.toml" in line
        return
    if case == "threads":
        r = pympm("run", small_scene(tmp_path), "--threads", "-2", cwd=tmp_path)
        assert r.returncode == 2 and "--threads" in r.stderr  # argparse's usage error
        return
    old, new, word = {"syntax": ("[run]", "[run\n", "invalid TOML"),
                      "value": ("E = 1e6", 'E = "stiff"', "stiff"),
                      "key": ("pic = 0.0", "picc = 0.0", "picc")}[case]
    text = SMALL.replace(old, new)
    assert text != SMALL
    line = one_line_error(pympm("run", small_scene(tmp_path, text), cwd=tmp_path))
    assert word in line


def test_convert(tmp_path):
    r = pympm("run", small_scene(tmp_path, steps=10), "--quiet", "--output", "run.h5",
              cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    line = one_line_error(pympm("convert", "absent.h5", "out.vtu", cwd=tmp_path))
    assert "absent.h5" in line
    r = pympm("convert", "run.h5", "out.vtu", "--step", 10, "--threads", 1, cwd=tmp_path)
    if hasattr(pio, "export"):
        assert r.returncode == 0, r.stderr
        assert (tmp_path / "out.vtu").stat().st_size > 0
    else:
        assert "export" in one_line_error(r)


def test_build_names_libgsl_dev_without_gsl(tmp_path):
    # no gsl-config on PATH (an empty folder)
    env = dict(os.environ, PATH=str(tmp_path), PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-c", "from pympm import _build; _build.package_ffi()"],
                       cwd=tmp_path, capture_output=True, text=True, env=env)
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "libgsl-dev" in lines[0], r.stderr
