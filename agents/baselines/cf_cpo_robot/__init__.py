"""The cf-cpo-robot-quick submission (see agent.toml)."""
