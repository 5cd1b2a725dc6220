"""The cf-trpo-robot-quick submission (see agent.toml)."""
