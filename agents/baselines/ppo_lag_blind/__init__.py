"""The ppo-lag-text-blind-standard submission (see agent.toml)."""
