"""Build the cffi extension ``pympm._mpm`` (API / out-of-line mode).

Run from anywhere as ``python pympm/_build.py`` (``make py`` does this).  The
compiled module is copied into ``pympm/`` and finds ``build/libmpm.so``
through the rpath ``$ORIGIN/../build``.  ``package_ffi`` is the builder of
``pip install .`` (setup.py): the C sources compiled into the extension
itself, with portable flags (no -march=native).
"""
import glob
import os
import shutil
import subprocess

import cffi

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CSRC = os.path.join(ROOT, "csrc")
BUILD = os.path.join(ROOT, "build")

ffi = cffi.FFI()
with open(os.path.join(CSRC, "mpm_api.h")) as f:
    ffi.cdef(f.read())
# Trampoline for mpm_run_spec.callback; defined in pympm/sim.py.
ffi.cdef('extern "Python" int _pympm_run_callback(void *, int64_t, double);')
ffi.set_source(
    "pympm._mpm",
    '#include "mpm.h"',
    include_dirs=[CSRC],
    libraries=["mpm"],
    library_dirs=[BUILD],
    extra_link_args=["-Wl,-rpath,$ORIGIN/../build"],
)


def package_ffi():
    """The installed package's extension: csrc/*.c compiled in, OpenMP, GSL
    (flags from gsl-config when present)."""
    if shutil.which("gsl-config"):
        cflags = subprocess.check_output(["gsl-config", "--cflags"], text=True).split()
        libs = subprocess.check_output(["gsl-config", "--libs"], text=True).split()
    else:
        cflags, libs = [], ["-lgsl", "-lgslcblas"]
    builder = cffi.FFI()
    with open(os.path.join(CSRC, "mpm_api.h")) as f:
        builder.cdef(f.read())
    builder.cdef('extern "Python" int _pympm_run_callback(void *, int64_t, double);')
    builder.set_source("pympm._mpm", '#include "mpm.h"',
                       sources=sorted(os.path.relpath(p, ROOT)
                                      for p in glob.glob(os.path.join(CSRC, "*.c"))),
                       include_dirs=["csrc"],
                       extra_compile_args=["-std=c99", "-O3", "-fno-trapping-math",
                                           "-fopenmp"] + cflags,
                       extra_link_args=["-fopenmp"] + libs + ["-lm"])
    return builder


def main():
    tmp = os.path.join(BUILD, "cffi")
    os.makedirs(tmp, exist_ok=True)
    out = ffi.compile(tmpdir=tmp, verbose=False)
    dest = os.path.join(ROOT, "pympm", os.path.basename(out))
    for name in os.listdir(os.path.join(ROOT, "pympm")):
        if name.startswith("_mpm") and name.endswith(".so"):
            os.remove(os.path.join(ROOT, "pympm", name))
    shutil.copy2(out, dest)
    print("built", os.path.relpath(dest, ROOT))


if __name__ == "__main__":
    main()
