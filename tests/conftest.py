import os

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("RERUN_ANALYTICS", "0")


def _pin_arithmetic() -> None:
    """The same floating-point kernels on every x86-64 machine with AVX2 and FMA, set before
    numpy loads: numpy's SIMD dispatch capped at X86_V3 (its AVX-512 sin, cos and exp round
    differently) and OpenBLAS's Haswell kernels (its SkylakeX dgemm sums in another order).
    The golden runs (tests/test_golden.py) are compared bit for bit under these kernels."""
    try:
        with open("/proc/cpuinfo") as f:
            flags = next((line.split() for line in f if line.startswith("flags")), [])
    except OSError:
        return
    if "avx2" in flags and "fma" in flags:
        os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", "X86_V4 AVX512_ICL AVX512_SPR")
        os.environ.setdefault("OPENBLAS_CORETYPE", "Haswell")


_pin_arithmetic()

import re

import pytest

_CHAPTER = re.compile(r"(ch\d\d)")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Keep a chapter's tests and its ledger on one xdist worker (``--dist loadgroup``), so the
    runs they share are simulated once (``shared.shared_run`` caches per process)."""
    for item in items:
        name = item.path.name
        if name.startswith("test_ch") or name == "test_ledgers.py":
            found = _CHAPTER.search(name if name.startswith("test_ch") else item.name)
            if found:
                item.add_marker(pytest.mark.xdist_group(found.group(1)))
