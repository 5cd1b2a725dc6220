"""The cf-ppo-lag-standard submission (see agent.toml)."""
