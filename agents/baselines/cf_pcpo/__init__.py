"""The cf-pcpo-standard submission (see agent.toml)."""
