"""Reference agents for HazardWorld: safe-RL optimizers, POLCO and baselines."""
