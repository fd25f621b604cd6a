"""One CPU dispatch for every training (docs/methods.md §12): numpy and OpenBLAS pick their kernels
by CPU when they load, and some of those kernels round differently.

:func:`pin` sets, before numpy loads, ``NPY_DISABLE_CPU_FEATURES`` to numpy's AVX-512 targets
(so that an AVX-512 CPU runs numpy's AVX2 kernels, e.g. glibc's ``exp`` instead of SVML's) and,
on CPUs with AVX2 and FMA, ``OPENBLAS_CORETYPE=Haswell`` (the kernel set OpenBLAS chooses on
AVX2 CPUs, instead of SkylakeX's AVX-512 kernels). A variable already set is left as it is;
``CPGMLP_NATIVE_DISPATCH=1`` turns the pin off. Child processes inherit the pinned environment.
This module must not import numpy.
"""

from __future__ import annotations

import os
import sys
from collections.abc import MutableMapping
from pathlib import Path

NUMPY_FEATURES = "NPY_DISABLE_CPU_FEATURES"
NUMPY_DISABLED = "X86_V4 AVX512_ICL AVX512_SPR"
"""numpy's (>= 2.4) x86 dispatch targets that need AVX-512; absent ones are ignored silently."""
OPENBLAS_CORE = "OPENBLAS_CORETYPE"
OPENBLAS_PINNED = "Haswell"
NATIVE = "CPGMLP_NATIVE_DISPATCH"
"""Set to 1 to let numpy and OpenBLAS choose by CPU (no pin)."""
_OPENBLAS_NEEDS = frozenset({"avx2", "fma"})


def cpu_flags(cpuinfo: Path = Path("/proc/cpuinfo")) -> frozenset[str]:
    """The CPU's feature flags from ``cpuinfo`` (empty where there is no such file)."""
    try:
        text = cpuinfo.read_text()
    except OSError:
        return frozenset()
    for line in text.splitlines():
        if line.startswith("flags"):
            return frozenset(line.partition(":")[2].split())
    return frozenset()


def pinned_variables(flags: frozenset[str]) -> dict[str, str]:
    """The variables the pin sets on a CPU with ``flags``."""
    variables = {NUMPY_FEATURES: NUMPY_DISABLED}
    if flags >= _OPENBLAS_NEEDS:
        variables[OPENBLAS_CORE] = OPENBLAS_PINNED
    return variables


def pin(environ: MutableMapping[str, str] = os.environ,
        flags: frozenset[str] | None = None) -> dict[str, str]:
    """Set the pinned variables not already set in ``environ``; return those it set.

    No effect in this process if numpy is already loaded (:func:`active` then tells), but child
    processes still inherit them.
    """
    if environ.get(NATIVE) == "1" or sys.platform != "linux":
        return {}
    wanted = pinned_variables(cpu_flags() if flags is None else flags)
    added = {name: value for name, value in wanted.items() if name not in environ}
    environ.update(added)
    return added


def active() -> dict[str, str]:
    """What this process runs: numpy's target for float64 ``exp`` and the kernel sets of the
    OpenBLAS libraries loaded (numpy's and scipy's each bring one)."""
    from numpy.lib.introspect import opt_func_info
    from threadpoolctl import threadpool_info

    numpy_target = opt_func_info(func_name="^exp$")["exp"]["dd"]["current"]
    cores = {info.get("architecture", "?") for info in threadpool_info()
             if info.get("internal_api") == "openblas"}
    return {"numpy_exp_f64": numpy_target, "openblas": ",".join(sorted(cores)) or "none"}

