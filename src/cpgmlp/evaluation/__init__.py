"""Everything that re-simulates a finished run: champion replay, physics checks, the robust
evaluation, the standing-still and random floors, gait media."""
