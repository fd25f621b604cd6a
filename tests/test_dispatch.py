"""The pinned CPU dispatch (docs/methods.md §12): what it sets, and that a short CMA-ES training
gives the same champion under every numpy dispatch level this CPU offers."""

import json
import os
import subprocess
import sys

import pytest

from cpgmlp.training import dispatch

AVX2_FMA = frozenset({"sse4_2", "avx", "avx2", "fma"})
PINNED = (dispatch.NUMPY_FEATURES, dispatch.OPENBLAS_CORE, dispatch.NATIVE)


def test_pin_sets_numpy_and_openblas_on_an_avx2_cpu():
    environ: dict[str, str] = {}
    added = dispatch.pin(environ, flags=AVX2_FMA)
    assert environ == added == {dispatch.NUMPY_FEATURES: "X86_V4 AVX512_ICL AVX512_SPR",
                                dispatch.OPENBLAS_CORE: "Haswell"}


def test_pin_leaves_openblas_alone_without_avx2_and_keeps_explicit_settings():
    environ = {dispatch.NUMPY_FEATURES: "X86_V3"}
    assert dispatch.pin(environ, flags=frozenset({"sse4_2"})) == {}
    assert environ == {dispatch.NUMPY_FEATURES: "X86_V3"}


def test_native_dispatch_turns_the_pin_off():
    environ = {dispatch.NATIVE: "1"}
    assert dispatch.pin(environ, flags=AVX2_FMA) == {}
    assert environ == {dispatch.NATIVE: "1"}


def test_cpu_flags_of_a_missing_file_are_empty(tmp_path):
    assert dispatch.cpu_flags(tmp_path / "cpuinfo") == frozenset()


_TRAIN = """
import json, sys
from pathlib import Path
from cpgmlp.training import dispatch
from cpgmlp.simulation.quirks import quirk_set
from cpgmlp.training.trainers import cma
from cpgmlp.training.trainers.base import RunSpec

spec = RunSpec("kernels", "cma", "cpg-2", 1, 24, quirk_set("paper"), "early")
result = cma.train(spec, Path(sys.argv[1]))
print(json.dumps({"champion": result.champion.tobytes().hex(), "curve": result.curve,
                  "final": result.final_episode.core_pos.tobytes().hex(),
                  "active": dispatch.active()}))
"""


def _train(tmp_path, name: str, **variables: str) -> dict:
    """Two generations of CMA-ES in a fresh interpreter whose environment adds ``variables``."""
    environ = {k: v for k, v in os.environ.items() if k not in PINNED}
    result = subprocess.run([sys.executable, "-c", _TRAIN, str(tmp_path / name)],
                            env={**environ, **variables}, capture_output=True, text=True,
                            check=True, timeout=120)
    return json.loads(result.stdout.splitlines()[-1])


@pytest.fixture(scope="module")
def pinned(tmp_path_factory):
    if not dispatch.cpu_flags() >= AVX2_FMA:
        pytest.skip("the OpenBLAS pin needs a CPU with AVX2 and FMA")
    return _train(tmp_path_factory.mktemp("pinned"), "run")


def test_the_pin_is_in_effect_in_a_fresh_process(pinned):
    assert pinned["active"]["openblas"] == "Haswell"
    assert not pinned["active"]["numpy_exp_f64"].startswith("X86_V4")


def test_numpy_baseline_simd_gives_the_same_champion(pinned, tmp_path):
    baseline = _train(tmp_path, "x86-v2",
                      NPY_DISABLE_CPU_FEATURES="X86_V3 X86_V4 AVX512_ICL AVX512_SPR")
    assert baseline["active"]["numpy_exp_f64"].startswith("baseline")
    assert {k: baseline[k] for k in ("champion", "curve", "final")} == \
        {k: pinned[k] for k in ("champion", "curve", "final")}


def test_another_openblas_kernel_set_gives_another_champion(pinned, tmp_path):
    """The comparison above can see a kernel change: OpenBLAS's Sandybridge kernels round the
    CPG's coupling product differently, and the run ends elsewhere."""
    sandybridge = _train(tmp_path, "sandybridge", OPENBLAS_CORETYPE="Sandybridge")
    assert sandybridge["active"]["openblas"] == "Sandybridge"
    assert sandybridge["curve"] != pinned["curve"]
