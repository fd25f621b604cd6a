"""Training one run: the trainers, the grid, run folders and their claims, checkpoints and
provenance."""
