"""Build the cffi extension ``pympm._mpm``: the C core (csrc/*.c) compiled
into it, API (out-of-line) mode.

``setup.py`` hands :func:`package_ffi` to cffi's setuptools hook
(``cffi_modules``), so ``pip install .``, ``pip install -e .`` and
``pip wheel .`` all build it; ``make py`` is the editable install.

Compiler flags, chosen by environment variables at build time:

- default: portable, ``-march=x86-64-v2`` (SSE4.2, POPCNT: any x86-64 CPU
  since about 2009) with ``-mtune=generic``; the hot kernels carry
  ``target_clones`` (``MPM_DISPATCH``, see csrc/mpm_internal.h) so that a CPU
  with AVX2/FMA or AVX-512 runs code built for it, picked at load time.
  Other architectures get the compiler's default target.
- ``PYMPM_NATIVE=1``: ``-march=native`` (this CPU only; ``make`` uses it).
- ``PYMPM_OPENMP=0``: no OpenMP threads (``-fopenmp-simd`` keeps the
  ``omp simd`` loops vectorised), for ``make bench``'s comparison.
- ``PYMPM_SANITIZE=1``: AddressSanitizer and UndefinedBehaviorSanitizer
  (``-O1 -g``, UBSan aborting on the first report), for ``make sanitize``;
  the interpreter must load the ASan runtime first (``LD_PRELOAD``).

GSL is found through ``gsl-config``; without it (or without its headers) the
build stops with one line naming Debian's ``libgsl-dev``.
"""
import glob
import os
import platform
import shutil
import subprocess
import sys

import cffi

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CSRC = os.path.join(ROOT, "csrc")
#: The portable baseline of the default build (x86-64 only).
BASELINE = "x86-64-v2"
#: Flags of the sanitized build (PYMPM_SANITIZE=1); the later -O1 wins over -O3.
SANITIZE = ["-O1", "-g", "-fno-omit-frame-pointer", "-fsanitize=address,undefined",
            "-fno-sanitize-recover=undefined"]


def _flag(name, default):
    return os.environ.get(name, default).strip() not in ("", "0")


def gsl_flags():
    """(cflags, libs) from gsl-config; exit with one line if GSL is missing."""
    hint = ("pympm: GSL development files not found: install libgsl-dev "
            "(Debian/Ubuntu: apt-get install libgsl-dev) so that gsl-config and "
            "gsl/gsl_integration.h exist")
    if shutil.which("gsl-config") is None:
        sys.exit(hint)
    cflags = subprocess.check_output(["gsl-config", "--cflags"], text=True).split()
    libs = subprocess.check_output(["gsl-config", "--libs"], text=True).split()
    incs = [f[2:] for f in cflags if f.startswith("-I")] + ["/usr/include", "/usr/local/include"]
    if not any(os.path.exists(os.path.join(d, "gsl", "gsl_integration.h")) for d in incs):
        sys.exit(hint)
    return cflags, libs


def arch_flags(native=None):
    """Target flags: -march=native, or the portable baseline with dispatch."""
    if native is None:
        native = _flag("PYMPM_NATIVE", "0")
    if native:
        return ["-march=native"]
    if platform.machine().lower() in ("x86_64", "amd64"):
        return [f"-march={BASELINE}", "-mtune=generic", "-DMPM_DISPATCH"]
    return []


def package_ffi():
    """The cffi builder of ``pympm._mpm`` (setup.py's ``cffi_modules``)."""
    cflags, libs = gsl_flags()
    omp = ["-fopenmp"] if _flag("PYMPM_OPENMP", "1") else ["-fopenmp-simd"]
    san = SANITIZE if _flag("PYMPM_SANITIZE", "0") else []
    ffi = cffi.FFI()
    with open(os.path.join(CSRC, "mpm_api.h")) as f:
        ffi.cdef(f.read())
    # Trampoline for mpm_run_spec.callback; defined in pympm/sim.py.
    ffi.cdef('extern "Python" int _pympm_run_callback(void *, int64_t, double);')
    # Paths relative to the project root, where setuptools runs the build.
    sources = sorted(os.path.relpath(p, ROOT) for p in glob.glob(os.path.join(CSRC, "*.c")))
    ffi.set_source("pympm._mpm", '#include "mpm.h"', sources=sources,
                   include_dirs=["csrc"],
                   # -fno-wrapv undoes the -fwrapv of Python's own CFLAGS, which
                   # kept gcc from simplifying the index arithmetic of the P2G
                   # loops (callgrind: 9 % more instructions in the mass pass)
                   extra_compile_args=["-std=c99", "-O3", "-fno-trapping-math", "-fno-wrapv"]
                   + arch_flags() + omp + cflags + san,
                   extra_link_args=omp + libs + ["-lm"] + san)
    return ffi
