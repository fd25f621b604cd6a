"""cpgmlp on a machine without any GL library: everything but rendering works, and rendering
says in one line what to install. The libraries are hidden from a subprocess by bind-mounting an
empty file over each of them in a private mount namespace (root only)."""

import glob
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from cpgmlp.simulation.gl import INSTALL_COMMAND, osmesa_loads

GL_LIBRARIES = ("libOSMesa*", "libGL*", "libEGL*", "libOpenGL*", "libglapi*")

SCRIPT = textwrap.dedent("""
    import os, sys
    import cpgmlp, mujoco
    from cpgmlp.simulation.gl import osmesa_loads
    assert not osmesa_loads(), "OSMesa is still loadable"
    assert os.environ.get("MUJOCO_GL") in (None, ""), os.environ.get("MUJOCO_GL")
    from cpgmlp.cli import main
    out = sys.argv[1]
    assert main(["train", "--reward", "gym", "--trainer", "cma", "--arch", "cpg-0", "--seed",
                 "1", "--budget", "10", "--out", out + "/run"]) == 0
    assert main(["evaluate", out + "/run", "--json"]) == 0
    sys.exit(10 + main(["render", "--out", out + "/robot.png"]))
""")


def gl_files() -> list[str]:
    found = set()
    for folder in ("/usr/lib/x86_64-linux-gnu", "/usr/lib/aarch64-linux-gnu", "/usr/lib",
                   "/lib/x86_64-linux-gnu"):
        for pattern in GL_LIBRARIES:
            found.update(os.path.realpath(path) for path in glob.glob(f"{folder}/{pattern}"))
    return sorted(path for path in found if os.path.isfile(path))


def bare_command(tmp_path: Path) -> list[str]:
    """The command running SCRIPT with every GL library hidden, or a skip (a failure in CI)."""
    run = [sys.executable, "-c", SCRIPT, str(tmp_path)]
    if not osmesa_loads():
        return run  # this machine is bare already
    if os.geteuid() != 0 or shutil.which("unshare") is None:
        if os.environ.get("CI"):
            pytest.fail("CI must run as root to hide the GL libraries")
        pytest.skip("hiding the GL libraries needs root and unshare")
    empty = tmp_path / "empty"
    empty.write_bytes(b"")
    mounts = " && ".join(f"mount --bind {empty} {path}" for path in gl_files())
    return ["unshare", "--mount", "--propagation", "private", "sh", "-c",
            f'{mounts} && exec "$@"', "bare", *run]


def test_import_training_and_evaluation_work_without_gl_and_rendering_says_why(tmp_path):
    env = {key: value for key, value in os.environ.items()
           if key not in ("DISPLAY", "MUJOCO_GL", "PYOPENGL_PLATFORM")}
    result = subprocess.run(bare_command(tmp_path), capture_output=True, text=True, env=env,
                            check=False, timeout=300)
    assert result.returncode == 11, result.stdout + result.stderr  # render: exit status 1
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith("cpgmlp render: error: rendering needs") and INSTALL_COMMAND in last
    assert (tmp_path / "run" / "summary.json").is_file()
