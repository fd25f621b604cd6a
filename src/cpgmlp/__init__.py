"""cpgmlp: CPG and MLP controllers for the spider45 modular robot, trained with CMA-ES and PPO."""

import gymnasium

__version__ = "0.1.0"

gymnasium.register(id="cpgmlp/Spider-v0", entry_point="cpgmlp.env:SpiderEnv")
