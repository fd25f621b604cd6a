"""Test set-up shared by every module."""

import os

# As cpgmlp does on import: offscreen rendering without a display, set before MuJoCo is imported.
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "osmesa")
