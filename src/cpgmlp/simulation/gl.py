"""The OpenGL backend MuJoCo renders with, chosen before MuJoCo is imported.

MuJoCo reads ``MUJOCO_GL`` once, on import, and its import fails when that names a library the
machine lacks. Without a display, offscreen rendering on the CPU uses OSMesa (Debian's
``libosmesa6``); it is selected only where that library loads, so that everything but rendering
works on a machine without any GL library, and rendering then says in one line what to install.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
from collections.abc import MutableMapping

OSMESA_PACKAGE = "libosmesa6"
INSTALL_COMMAND = f"apt-get install {OSMESA_PACKAGE}"


class RenderingUnavailable(RuntimeError):
    """MuJoCo cannot render on this machine: no display and no loadable OSMesa library."""


def osmesa_loads() -> bool:
    """Whether the OSMesa library is installed and loads."""
    name = ctypes.util.find_library("OSMesa")
    if name is None:
        return False
    try:
        ctypes.CDLL(name)
    except OSError:
        return False
    return True


def select_backend(environ: MutableMapping[str, str] = os.environ) -> None:
    """Set ``MUJOCO_GL=osmesa`` where there is no display and OSMesa loads; drop an
    ``osmesa`` the library cannot honour, so that importing MuJoCo never fails for want of GL."""
    if environ.get("DISPLAY"):
        return
    backend = environ.get("MUJOCO_GL")
    if backend is None and osmesa_loads():
        environ["MUJOCO_GL"] = "osmesa"
    elif backend == "osmesa" and not osmesa_loads():
        del environ["MUJOCO_GL"]


def require_rendering(environ: MutableMapping[str, str] = os.environ) -> None:
    """Raise :class:`RenderingUnavailable`, in one line naming the package to install, when
    there is neither a display nor a GL backend selected."""
    if not environ.get("DISPLAY") and not environ.get("MUJOCO_GL"):
        raise RenderingUnavailable(
            f"rendering needs a display or Debian's {OSMESA_PACKAGE} (OSMesa, offscreen on the "
            f"CPU), which this machine lacks: run `{INSTALL_COMMAND}` as root"
        )
