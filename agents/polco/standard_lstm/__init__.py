"""The polco-lstm-standard submission (see agent.toml)."""
