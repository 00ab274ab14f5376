"""One floating-point code path on every x86-64 CPU: the kernels that pick themselves by CPU,
pinned before they load.

A rollout's numbers depend on the CPU only through the libraries that choose their code by CPU
when they load. NumPy's OpenBLAS runs the small matrix products of every control tick (the arm's
resolved-rate law, the efforts' wrench) with kernels picked by CPU: on an AMD EPYC, its
Sandybridge or Prescott kernels instead of the Haswell ones it picks there moved all 18 episodes
of ``baselines/fingerprint.py`` from their first step. NumPy's own loops have AVX-512 versions
of its transcendental functions, and torch (the learners) dispatches its kernels and MKL's by
CPU as well. MuJoCo's wheel has one code path (AVX, no FMA, no CPU dispatch), and glibc's libm
picks its FMA variants on every CPU that has FMA.

So ``import mp_gym``, when it comes before NumPy's, sets on Linux x86-64 with AVX2 and FMA
(Intel's Core and Xeon CPUs since Haswell, AMD's since Zen):

- ``OPENBLAS_CORETYPE=Haswell``: OpenBLAS's AVX2 + FMA kernels;
- ``MKL_CBWR=AVX2``, ``ATEN_CPU_CAPABILITY=avx2``, ``ONEDNN_MAX_CPU_ISA=AVX2``: torch's BLAS
  (MKL), its own kernels and its oneDNN kernels at AVX2;
- ``NPY_DISABLE_CPU_FEATURES``: NumPy's AVX-512 loops off, only where the CPU has AVX-512.

On the AMD EPYC the committed results come from, these are what the libraries choose by
themselves (its fingerprints are the same with and without them), so they move nothing there.
NumPy's OpenBLAS runs these Haswell kernels for its Zen and Skylake types too
(``OPENBLAS_CORETYPE=Zen`` and ``=Skylake`` report ``Haswell``); what the pin replaces is an
AVX-512 CPU's own (SkylakeX's and later kernels, NumPy's AVX-512 loops, torch's AVX-512 paths), by
code that every CPU with AVX2 and FMA runs alike. Child processes (the experiments' workers,
pytest-xdist's) inherit the variables.

Nothing is pinned where ``MPGYM_NATIVE_NUMERICS=1`` asks for the native kernels, on other
systems and CPUs, or where NumPy was imported first: its OpenBLAS has chosen already, and the
process then sets ``MPGYM_NATIVE_NUMERICS=parent`` so that the workers it starts run what it runs.
A variable already in the environment is left as it is. :func:`status` says what this process
runs, and every result's provenance records it.

This module imports nothing but the standard library: it runs before NumPy is imported.
"""

from __future__ import annotations

import contextlib
import os
import platform
import sys
from typing import Any

#: ``MPGYM_NATIVE_NUMERICS=1``: leave the libraries to choose their kernels by CPU.
OPT_OUT = "MPGYM_NATIVE_NUMERICS"
#: The variables set on every CPU with AVX2 and FMA.
PINNED = {
    "OPENBLAS_CORETYPE": "Haswell",
    "MKL_CBWR": "AVX2",
    "ATEN_CPU_CAPABILITY": "avx2",
    "ONEDNN_MAX_CPU_ISA": "AVX2",
}
NUMPY_FEATURES = "NPY_DISABLE_CPU_FEATURES"
#: ``MPGYM_NATIVE_NUMERICS`` as a process that could not pin leaves it for its children.
INHERITED = "parent"
#: Every variable this module sets or reads: what a worker needs to run what its parent runs.
VARIABLES = (*PINNED, NUMPY_FEATURES, OPT_OUT)

#: What :func:`pin` did in this process, for :func:`status`.
_outcome = "not pinned: mp_gym.numerics.pin() did not run"


def cpu_flags() -> frozenset[str]:
    """The CPU's feature flags (``/proc/cpuinfo``), empty where there is none to read."""
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("flags"):
                    return frozenset(line.split(":", 1)[1].split())
    except OSError:
        pass
    return frozenset()


def numpy_avx512_targets(numpy_version: str) -> str:
    """The names NumPy ``numpy_version`` gives its AVX-512 dispatch targets (they changed in 2.4
    and 2.3; a name it does not dispatch makes it print a warning)."""
    try:
        major, minor = (int(part) for part in numpy_version.split(".")[:2])
    except ValueError:
        major, minor = 2, 4
    if (major, minor) >= (2, 4):
        return "X86_V4 AVX512_ICL AVX512_SPR"
    old = "AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL"
    return old + " AVX512_SPR" if (major, minor) >= (2, 3) else old


def plan(
    environ: dict[str, str],
    *,
    system: str,
    machine: str,
    flags: frozenset[str],
    numpy_loaded: bool,
    numpy_version: str | None,
) -> tuple[dict[str, str], str]:
    """What to set, and why: ``(variables, outcome)``. They never replace a pinned variable
    that ``environ`` holds already; a process too late to pin sets only
    ``MPGYM_NATIVE_NUMERICS=parent``, and one that may not, nothing."""
    opt_out = environ.get(OPT_OUT, "")
    if opt_out == INHERITED:
        return {}, "not pinned: the parent process runs the native kernels"
    if opt_out not in ("", "0"):
        return {}, f"not pinned: {OPT_OUT}={opt_out} asks for the native kernels"
    if system != "Linux" or machine not in ("x86_64", "AMD64"):
        return {}, f"not pinned: only Linux x86-64 is pinned, this is {system} {machine}"
    if not {"avx2", "fma"} <= flags:
        return {}, "not pinned: the CPU lacks AVX2 or FMA, which the pinned kernels need"
    if numpy_loaded:  # too late here: and the workers this process starts must not pin either
        return {OPT_OUT: INHERITED}, (
            "not pinned: NumPy was imported before mp_gym (import mp_gym first to pin)"
        )
    wanted = dict(PINNED)
    if "avx512f" in flags and numpy_version is not None:
        wanted[NUMPY_FEATURES] = numpy_avx512_targets(numpy_version)
    # a parent's pin arrives as the same values: only other values are the environment's own
    kept = sorted(name for name, value in wanted.items() if environ.get(name, value) != value)
    variables = {name: value for name, value in wanted.items() if name not in environ}
    if kept:
        return variables, "pinned, but the environment's own " + ", ".join(kept) + " kept"
    return variables, "pinned"


def pin() -> str:
    """Set the variables of :func:`plan` for this process and its children (``import mp_gym``
    calls it first of all); the outcome, as :func:`status` gives it."""
    global _outcome
    flags = cpu_flags()
    numpy_version = None
    if "avx512f" in flags:  # only then are NumPy's loops switched, by names of its version
        from importlib import metadata

        with contextlib.suppress(metadata.PackageNotFoundError):
            numpy_version = metadata.version("numpy")
    variables, _outcome = plan(
        dict(os.environ),
        system=platform.system(),
        machine=platform.machine(),
        flags=flags,
        numpy_loaded="numpy" in sys.modules,
        numpy_version=numpy_version,
    )
    os.environ.update(variables)
    return _outcome


def worker_environment() -> dict[str, str]:
    """The variables of this module that this process holds, for workers that do not inherit
    its environment (a Ray cluster's): with them they run what it runs."""
    return {name: os.environ[name] for name in VARIABLES if name in os.environ}


def blas_core() -> str | None:
    """The kernel set the OpenBLAS that NumPy loaded runs (``Haswell``, ``SkylakeX``, ...), read
    from the library itself; None where NumPy is not loaded or its BLAS is not OpenBLAS."""
    if "numpy" not in sys.modules:
        return None
    import ctypes

    try:
        with open("/proc/self/maps", encoding="ascii", errors="replace") as f:
            paths = {line.split()[-1] for line in f if "openblas" in line.lower()}
    except OSError:
        return None
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for symbol in (
            "scipy_openblas_get_corename64_",
            "scipy_openblas_get_corename",
            "openblas_get_corename64_",
            "openblas_get_corename",
        ):
            get = getattr(lib, symbol, None)
            if get is not None:
                get.restype = ctypes.c_char_p
                name = get()
                return name.decode("ascii", "replace") if name else None
    return None


def status() -> dict[str, Any]:
    """What this process runs: ``outcome`` of :func:`pin`, ``blas_core`` (:func:`blas_core`),
    ``numpy_simd`` (NumPy's dispatch targets in use) and the pinned variables as they are."""
    simd = None
    if "numpy" in sys.modules:
        try:  # NumPy's own record of its dispatch; a provenance must not fail for want of it
            try:
                from numpy._core import _multiarray_umath as umath
            except ImportError:  # NumPy < 2
                from numpy.core import _multiarray_umath as umath
            simd = [t for t in umath.__cpu_dispatch__ if umath.__cpu_features__.get(t)]
        except (ImportError, AttributeError):
            simd = None
    return {
        "outcome": _outcome,
        "blas_core": blas_core(),
        "numpy_simd": simd,
        "environment": {name: os.environ.get(name) for name in VARIABLES},
    }
