"""What a reward gives without any training: a robot that holds its spawn pose (zero actions) and
one driven by random actions, for reading every trained value against them. Simulated by the
workflow's ``baselines`` rule into the report's ``tables/baselines.csv``, which the analysis
reads."""

from __future__ import annotations

import numpy as np
import pandas as pd

from cpgmlp.analysis.labels import RANDOM, RANDOM_EPISODES, STILL
from cpgmlp.simulation.episode import EPISODE_STEPS, NUM_HINGES
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.rewards import REWARDS, episodic_all
from cpgmlp.simulation.rollout import rollout

RANDOM_SEED = 0


def baselines(*servos: str) -> pd.DataFrame:
    """Two rows per servo set of ``servos``, the three episodic metrics on it: zero actions (the
    servos hold the spawn pose), and actions drawn uniformly in [-1, 1] at every control step
    (median over :data:`RANDOM_EPISODES` episodes seeded from :data:`RANDOM_SEED`)."""
    rows = []
    for servo in servos:
        sim = SpiderSim(servo=servo)
        still = episodic_all(rollout(np.zeros((EPISODE_STEPS, NUM_HINGES)), sim))
        rng = np.random.default_rng(RANDOM_SEED)
        random = [episodic_all(rollout(rng.uniform(-1.0, 1.0, (EPISODE_STEPS, NUM_HINGES)), sim))
                  for _ in range(RANDOM_EPISODES)]
        median = {reward: float(np.median([metrics[reward] for metrics in random]))
                  for reward in REWARDS}
        rows += [{"baseline": STILL, "servo": servo, **still},
                 {"baseline": RANDOM, "servo": servo, **median}]
    return pd.DataFrame(rows)
