"""Layer 6, sim: trajectories, the plant, stepping, single and batched closed-loop runs, metrics, results."""
