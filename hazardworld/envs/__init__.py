"""HazardWorld environments and their registry."""

from hazardworld.envs.registry import ENV_TABLE, EnvRow, register_all, registered_ids

__all__ = ["ENV_TABLE", "EnvRow", "register_all", "registered_ids"]
