"""The simulated robot's episodes: physics, the episode record, the rewards and quirks, rollouts,
the Gymnasium env and offscreen pictures."""
