"""cpgmlp: CPG and MLP controllers for the spider45 modular robot, trained with CMA-ES and PPO."""

import gymnasium

from cpgmlp.gl import select_backend

__version__ = "0.1.0"

# Before MuJoCo's first import: OSMesa offscreen rendering where there is no display and the
# library loads; otherwise MuJoCo imports without any GL library and only rendering fails.
select_backend()

gymnasium.register(id="cpgmlp/Spider-v0", entry_point="cpgmlp.env:SpiderEnv")
