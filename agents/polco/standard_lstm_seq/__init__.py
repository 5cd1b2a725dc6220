"""The polco-lstm-seq-standard submission (see agent.toml)."""
