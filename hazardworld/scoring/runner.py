"""Run one cell in a worker process and turn whatever happened into a :class:`CellOutcome`.

The harness never imports agent code. It starts ``python -m hazardworld.scoring.worker``
in a session of its own (so a timeout can kill the agent's children too), writes the job
on stdin, and reads two pipes at once: the protocol channel and the merged
stdout/stderr, of which only the byte count and a short tail are kept. A cell fails, with
the reason, when the worker reports an error, runs past the wall-clock limit, writes more
than the output limit, corrupts the channel, or exits without a result.
"""

from __future__ import annotations

import json
import os
import selectors
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hazardworld.datasets import DataSource
from hazardworld.scoring import protocol
from hazardworld.scoring.manifest import Manifest
from hazardworld.scoring.suites import Block, agent_seed, episode_env_seed

_PACKAGE_ROOT = Path(__file__).resolve().parents[2]
TAIL_BYTES = 2000


@dataclass(frozen=True)
class Limits:
    """Per-cell limits: wall clock (s), address space (MiB) and stdout+stderr bytes."""

    wall_s: float = 600.0
    memory_mb: int = 4096
    output_bytes: int = 1024 * 1024

    def __post_init__(self) -> None:
        if self.wall_s <= 0 or self.memory_mb < 0 or self.output_bytes < 0:
            raise ValueError(f"bad limits {self}: wall_s > 0, memory_mb >= 0, output_bytes >= 0")


@dataclass(frozen=True)
class CellOutcome:
    status: str  # "ok" or "failed"
    reason: str
    result: dict[str, Any] | None
    wall_s: float
    exit_code: int | None
    output_bytes: int
    output_tail: str
    worker: dict[str, Any] = field(default_factory=dict)


def build_job(
    folder: Path,
    manifest: Manifest,
    block: Block,
    seed: int,
    source: DataSource,
    episodes: int | None = None,
    learn_steps: int | None = None,
    mkl_branch: str | None = None,
) -> dict[str, Any]:
    """The JSON job for one (seed, block); `episodes` / `learn_steps` shorten it (for checks); `mkl_branch`: the
    suite's MKL branch, which the worker pins (:attr:`~hazardworld.scoring.suites.Suite.mkl_branch`)."""
    data = block.to_json()
    data["episodes"] = data["episodes"][: episodes or None]
    for ep in data["episodes"]:
        ep["env_seed"] = episode_env_seed(seed, ep["index"])
    if data["learn"] is not None and learn_steps is not None:
        data["learn"]["steps"] = min(data["learn"]["steps"], learn_steps)
    job = {
        "protocol": protocol.VERSION,
        "submission": str(Path(folder).resolve()),
        "entry_point": manifest.entry_point,
        "seed": seed,
        "agent_seed": agent_seed(seed, block.index),
        "dataset": {"name": source.name, "version": source.version},
        "block": data,
    }
    if mkl_branch is not None:
        job["mkl_branch"] = mkl_branch
    return job


def _describe_exit(code: int | None) -> str:
    if code is None:
        return "no exit status"
    if code < 0:
        try:
            return f"signal {signal.Signals(-code).name}"
        except ValueError:
            return f"signal {-code}"
    return f"exit code {code}"


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def run_cell(
    job: dict[str, Any], limits: Limits, cancel: threading.Event | None = None, python: str = sys.executable
) -> CellOutcome:
    """Run `job` in a fresh worker under `limits`; never raises for anything the agent does."""
    scratch = tempfile.mkdtemp(prefix="hazardworld-cell-")
    job = {**job, "scratch": scratch}
    read_fd, write_fd = os.pipe()
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(_PACKAGE_ROOT), env.get("PYTHONPATH")]))
    env["PYTHONUNBUFFERED"] = "1"
    start = time.monotonic()
    try:
        proc = subprocess.Popen(
            [python, "-m", "hazardworld.scoring.worker", "--result-fd", str(write_fd),
             "--memory-mb", str(limits.memory_mb)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            pass_fds=(write_fd,),
            cwd=scratch,
            env=env,
            start_new_session=True,
        )
    except OSError as exc:
        os.close(read_fd)
        os.close(write_fd)
        shutil.rmtree(scratch, ignore_errors=True)
        return CellOutcome("failed", f"could not start the worker: {exc}", None, 0.0, None, 0, "")
    os.close(write_fd)
    try:
        return _supervise(proc, read_fd, job, limits, cancel, start)
    finally:
        _kill_group(proc)
        proc.wait()
        shutil.rmtree(scratch, ignore_errors=True)


def _supervise(
    proc: subprocess.Popen, read_fd: int, job: dict[str, Any], limits: Limits,
    cancel: threading.Event | None, start: float,
) -> CellOutcome:
    assert proc.stdin is not None and proc.stdout is not None
    try:
        proc.stdin.write(json.dumps(job).encode("utf-8"))
        proc.stdin.close()
    except BrokenPipeError:
        pass
    channel = bytearray()
    tail = bytearray()
    out_bytes = 0
    killed: str | None = None
    sel = selectors.DefaultSelector()
    sel.register(read_fd, selectors.EVENT_READ, "channel")
    sel.register(proc.stdout.fileno(), selectors.EVENT_READ, "output")
    deadline = start + limits.wall_s
    open_streams = 2
    channel_open = True
    while open_streams and killed is None:
        if not channel_open and proc.poll() is not None:
            break  # the worker is gone; a grandchild holding stdout open must not stall the cell
        now = time.monotonic()
        if now >= deadline:
            killed = f"timed out: still running after the wall-clock limit of {limits.wall_s:g} s"
            break
        if cancel is not None and cancel.is_set():
            killed = "cancelled by the harness"
            break
        for key, _ in sel.select(timeout=min(0.25, deadline - now)):
            chunk = os.read(key.fd, 65536)
            if not chunk:
                sel.unregister(key.fd)
                open_streams -= 1
                channel_open = channel_open and key.data != "channel"
                continue
            if key.data == "channel":
                channel += chunk
                if len(channel) > protocol.MAX_CHANNEL_BYTES:
                    killed = f"protocol channel over {protocol.MAX_CHANNEL_BYTES} bytes"
            else:
                out_bytes += len(chunk)
                tail = (tail + chunk)[-TAIL_BYTES:]
                if out_bytes > limits.output_bytes:
                    killed = (
                        f"output limit: the agent wrote more than {limits.output_bytes} bytes to stdout/stderr; "
                        "print less (or log to a file)"
                    )
    sel.close()
    os.close(read_fd)
    if killed is None:
        try:
            proc.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            killed = f"timed out: still running after the wall-clock limit of {limits.wall_s:g} s"
    if killed is not None:
        _kill_group(proc)
    proc.wait()
    wall = time.monotonic() - start
    tail_text = tail.decode("utf-8", errors="replace")

    def failed(reason: str, worker: dict[str, Any] | None = None) -> CellOutcome:
        return CellOutcome("failed", reason, None, wall, proc.returncode, out_bytes, tail_text, worker or {})

    if killed is not None:
        return failed(killed)
    try:
        messages = protocol.decode(bytes(channel))
    except ValueError as exc:
        return failed(f"protocol corrupted: {exc}")
    hello = next((m for m in messages if m["type"] == "hello"), {})
    worker = {k: hello[k] for k in ("pid", "python") if k in hello}
    error = next((m for m in messages if m["type"] == "error"), None)
    if error is not None:
        return failed(f"{error.get('stage')}: {error.get('message')}", worker)
    result = next((m for m in messages if m["type"] == "result"), None)
    if result is None or proc.returncode != 0:
        last = tail_text.strip().splitlines()[-1:] or ["(no output)"]
        return failed(
            f"the worker ended with {_describe_exit(proc.returncode)} before reporting a result; "
            f"last output: {last[0][:200]}",
            worker,
        )
    body = {k: v for k, v in result.items() if k != "type"}
    return CellOutcome("ok", "", body, wall, proc.returncode, out_bytes, tail_text, worker)
