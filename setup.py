"""`pip install .`: the C core is compiled into the cffi extension
(pympm/_build.py, package_ffi); metadata in pyproject.toml."""
from setuptools import setup

setup(cffi_modules=["pympm/_build.py:package_ffi"])
