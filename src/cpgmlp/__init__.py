"""cpgmlp: CPG and MLP controllers for the spider45 modular robot, trained with CMA-ES and PPO."""

from cpgmlp.training.dispatch import pin

# Before numpy's first import (gymnasium loads it): the same numpy and OpenBLAS kernels on every
# x86-64 CPU with AVX2, for this process and its children (docs/methods.md §12).
pin()

import gymnasium  # noqa: E402

from cpgmlp.simulation.gl import select_backend  # noqa: E402

__version__ = "0.1.0"

# Before MuJoCo's first import: OSMesa offscreen rendering where there is no display and the
# library loads; otherwise MuJoCo imports without any GL library and only rendering fails.
select_backend()

gymnasium.register(id="cpgmlp/Spider-v0", entry_point="cpgmlp.simulation.env:SpiderEnv")
