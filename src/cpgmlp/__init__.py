"""cpgmlp: CPG and MLP controllers for the spider45 modular robot, trained with CMA-ES and PPO."""

import os

import gymnasium

__version__ = "0.1.0"

# Without a display, MuJoCo renders offscreen on the CPU through OSMesa (Debian's libosmesa6).
# MuJoCo reads MUJOCO_GL once, when it is first imported.
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "osmesa")

gymnasium.register(id="cpgmlp/Spider-v0", entry_point="cpgmlp.env:SpiderEnv")
