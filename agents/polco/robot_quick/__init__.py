"""The polco-robot-quick submission (see agent.toml)."""
