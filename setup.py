"""Build of ``pip install .``, ``pip install -e .`` and ``pip wheel .``.

Backend: setuptools with cffi's build hook (``cffi_modules``).  cffi's API
mode generates the extension's C wrapper from csrc/mpm_api.h at build time;
its setuptools hook does that and compiles csrc/*.c into the same extension
(pympm/_build.py, package_ffi), with no build step of our own.  The other
well-kept backends (scikit-build-core, meson-python) have no cffi support, so
they would need a custom generator step and a second build description.
Metadata lives in pyproject.toml.
"""
from setuptools import setup

setup(cffi_modules=["pympm/_build.py:package_ffi"],
      # Rebuild every time: build/lib* persists between builds, and an
      # extension found up to date would keep the flags of the last build
      # (PYMPM_NATIVE, PYMPM_OPENMP).
      options={"build_ext": {"force": True}})
