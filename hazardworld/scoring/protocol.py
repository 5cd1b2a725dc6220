"""The worker -> harness messages: one JSON object per line on a dedicated pipe.

Types: ``hello`` (the worker is up), ``progress`` (episodes done), ``result`` (episode
records and learning counts) and ``error`` (stage, message, traceback). Anything else,
or a line that is not a JSON object, means the channel was corrupted.
"""

from __future__ import annotations

import json
from typing import Any

VERSION = 1
MESSAGE_TYPES: tuple[str, ...] = ("hello", "progress", "result", "error")
MAX_CHANNEL_BYTES = 16 * 1024 * 1024  # a whole cell's messages; more means something is wrong
MAX_TRACEBACK = 4000


def encode(message: dict[str, Any]) -> bytes:
    return json.dumps(message, separators=(",", ":"), allow_nan=False).encode("utf-8") + b"\n"


def decode(data: bytes) -> list[dict[str, Any]]:
    """Parse the channel's bytes; raise ValueError naming the first bad line."""
    messages = []
    lines = data.split(b"\n")
    if lines and lines[-1] == b"":
        lines.pop()
    for n, line in enumerate(lines, 1):
        try:
            message = json.loads(line.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ValueError(f"protocol line {n} is not JSON ({exc}): {line[:80]!r}") from None
        if not isinstance(message, dict) or message.get("type") not in MESSAGE_TYPES:
            raise ValueError(
                f"protocol line {n} is not a message (type one of {', '.join(MESSAGE_TYPES)}): {line[:80]!r}"
            )
        messages.append(message)
    return messages
