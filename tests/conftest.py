"""Fixtures for tests/."""
import pytest

from pympm_testutil import block_scene


@pytest.fixture
def sim():
    return block_scene().build()
