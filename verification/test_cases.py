"""Every registered verification case meets its tolerance at its default
parameters; no case file is left unregistered."""
import importlib
import pathlib

import pytest

from verification.cases import CASES

HERE = pathlib.Path(__file__).parent


def test_every_case_file_is_registered():
    files = {p.stem for p in (HERE / "cases").glob("*.py") if p.stem != "__init__"}
    assert files == set(CASES), f"unregistered: {files - set(CASES)}, missing: {set(CASES) - files}"


@pytest.mark.parametrize("name", CASES)
def test_case_within_tolerance(name):
    mod = importlib.import_module(f"verification.cases.{name}")
    result = mod.run(mod.Params())
    err = mod.error(result)
    assert err < mod.TOL, f"{name}: error {err:.3e} >= tolerance {mod.TOL:.3e}"
