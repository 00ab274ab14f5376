"""mp_gym.numerics: the CPU-chosen kernels pinned where ``import mp_gym`` comes first, left alone
where it cannot or should not, and what a process runs said the same in its children."""

import json
import multiprocessing as mp
import os
import subprocess
import sys

import pytest

from mp_gym import numerics

LINUX_X86 = {"system": "Linux", "machine": "x86_64"}
AVX2 = frozenset({"sse4_2", "avx", "avx2", "fma"})
AVX512 = AVX2 | {"avx512f", "avx512bw"}
NAMES = numerics.VARIABLES


def _host():
    import platform

    return {"system": platform.system(), "machine": platform.machine()}


def _pinnable() -> bool:
    variables, _ = numerics.plan(
        {}, flags=numerics.cpu_flags(), numpy_loaded=False, numpy_version=None, **_host()
    )
    return bool(variables)


def _status_in_fresh_process(code_before: str = "", **env: str) -> dict:
    """numerics.status() of a new interpreter that runs ``code_before`` and then imports mp_gym
    and NumPy, in an environment without the pinned variables (plus ``env``)."""
    environ = {k: v for k, v in os.environ.items() if k not in NAMES}
    environ.update(env)
    code = (
        f"{code_before}\nimport json, mp_gym, numpy\n"
        "from mp_gym import numerics\nprint(json.dumps(numerics.status()))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], env=environ, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_plan_pins_an_avx2_cpu_and_adds_numpys_avx512_switch_only_where_there_is_avx512():
    variables, outcome = numerics.plan(
        {}, flags=AVX2, numpy_loaded=False, numpy_version="2.4.6", **LINUX_X86
    )
    assert outcome == "pinned" and variables == numerics.PINNED
    variables, _ = numerics.plan(
        {}, flags=AVX512, numpy_loaded=False, numpy_version="2.4.6", **LINUX_X86
    )
    assert variables == {
        **numerics.PINNED,
        "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
    }


@pytest.mark.parametrize(
    ("version", "first", "last"),
    [
        ("2.4.6", "X86_V4", "AVX512_SPR"),
        ("2.3.5", "AVX512F", "AVX512_SPR"),
        ("1.26.4", "AVX512F", "AVX512_ICL"),
    ],
)
def test_numpys_avx512_target_names_follow_its_version(version, first, last):
    names = numerics.numpy_avx512_targets(version).split()
    assert names[0] == first and names[-1] == last


@pytest.mark.parametrize(
    ("environ", "host", "flags", "numpy_loaded", "why"),
    [
        ({"MPGYM_NATIVE_NUMERICS": "1"}, LINUX_X86, AVX2, False, "MPGYM_NATIVE_NUMERICS=1"),
        ({}, {"system": "Darwin", "machine": "arm64"}, frozenset(), False, "Darwin arm64"),
        ({}, LINUX_X86, frozenset({"sse4_2", "avx"}), False, "lacks AVX2 or FMA"),
        ({"MPGYM_NATIVE_NUMERICS": "parent"}, LINUX_X86, AVX2, False, "parent process runs"),
    ],
)
def test_plan_sets_nothing_where_it_cannot_or_should_not(environ, host, flags, numpy_loaded, why):
    variables, outcome = numerics.plan(
        environ, flags=flags, numpy_loaded=numpy_loaded, numpy_version="2.4.6", **host
    )
    assert variables == {} and outcome.startswith("not pinned") and why in outcome


def test_plan_after_numpy_leaves_the_native_kernels_to_the_workers_too():
    variables, outcome = numerics.plan(
        {}, flags=AVX2, numpy_loaded=True, numpy_version="2.4.6", **LINUX_X86
    )
    assert variables == {"MPGYM_NATIVE_NUMERICS": "parent"}
    assert "NumPy was imported before mp_gym" in outcome


def test_plan_keeps_what_the_environment_already_says():
    variables, outcome = numerics.plan(
        {"OPENBLAS_CORETYPE": "Sandybridge", "MPGYM_NATIVE_NUMERICS": "0"},
        flags=AVX2,
        numpy_loaded=False,
        numpy_version="2.4.6",
        **LINUX_X86,
    )
    assert "OPENBLAS_CORETYPE" not in variables and set(variables) == set(numerics.PINNED) - {
        "OPENBLAS_CORETYPE"
    }
    assert "OPENBLAS_CORETYPE kept" in outcome


@pytest.mark.skipif(not _pinnable(), reason="the pinned kernels need Linux x86-64 with AVX2 + FMA")
def test_import_mp_gym_first_runs_openblas_on_the_pinned_kernels():
    status = _status_in_fresh_process()
    assert status["outcome"] == "pinned"
    assert status["blas_core"] == "Haswell"  # what OpenBLAS itself says it runs
    assert status["environment"]["OPENBLAS_CORETYPE"] == "Haswell"


@pytest.mark.skipif(not _pinnable(), reason="the pinned kernels need Linux x86-64 with AVX2 + FMA")
def test_numpy_first_or_the_opt_out_leave_the_environment_as_it_was():
    first = _status_in_fresh_process("import numpy")
    assert first["outcome"].startswith("not pinned: NumPy was imported before")
    # its workers load what it did: the native kernels, and they are told so
    assert first["environment"] == {**dict.fromkeys(NAMES), "MPGYM_NATIVE_NUMERICS": "parent"}
    native = _status_in_fresh_process(MPGYM_NATIVE_NUMERICS="1")
    assert native["outcome"].startswith("not pinned")
    assert native["environment"] == {**dict.fromkeys(NAMES), "MPGYM_NATIVE_NUMERICS": "1"}
    own = _status_in_fresh_process(OPENBLAS_CORETYPE="Sandybridge")
    assert own["blas_core"] == "Sandybridge" and "kept" in own["outcome"]


def _child_status(queue):
    import numpy  # noqa: F401  (a worker's first import may be NumPy's)

    from mp_gym import numerics as child

    queue.put(child.status())


def test_a_spawned_worker_runs_the_kernels_of_its_parent():
    import numpy  # noqa: F401

    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    worker = ctx.Process(target=_child_status, args=(queue,))
    worker.start()
    child = queue.get(timeout=120)
    worker.join(timeout=60)
    parent = numerics.status()
    assert child["blas_core"] == parent["blas_core"]
    assert child["numpy_simd"] == parent["numpy_simd"]
    assert child["environment"] == parent["environment"]


def test_status_and_provenance_name_the_kernels():
    import numpy  # noqa: F401

    from mp_gym.provenance import provenance

    status = numerics.status()
    assert set(status) == {"outcome", "blas_core", "numpy_simd", "environment"}
    assert status["numpy_simd"] is None or all(isinstance(t, str) for t in status["numpy_simd"])
    assert provenance()["numerics"] == status
