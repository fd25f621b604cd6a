"""Trainers: CMA-ES (pycma) and PPO (stable-baselines3), one run each (SPEC §5)."""
