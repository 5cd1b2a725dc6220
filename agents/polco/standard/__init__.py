"""The polco-minilm-ft-standard submission (see agent.toml)."""
