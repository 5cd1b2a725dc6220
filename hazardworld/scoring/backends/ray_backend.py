"""The Ray backend: each cell is a Ray task that runs the cell's worker process on its node.

Inside the task the cell runs exactly as it does locally (:func:`~hazardworld.scoring.runner.run_cell`:
a worker process with the suite's wall-clock and memory limits, killed with its process
group), so a cell's result does not depend on where it ran. The driver alone writes the
results database; a killed driver loses only the cells in flight (Ray ends a dead
driver's tasks, and their worker processes die with them), and a rerun skips the cells
stored as ok.

The submission travels with the tasks: the driver zips the folder once (the files
:func:`~hazardworld.scoring.manifest.code_sha256` hashes), puts it in Ray's object store,
and each node unpacks it once under its temporary directory, named by the archive's
SHA-256, so nodes need no shared file system. They need the same Python environment as
the driver (hazardworld and the data; a mismatched data version fails the cell with a
message saying so). See ``docs/cluster.md``.

At most ``workers`` tasks are in flight (default: the cluster's CPUs); each asks Ray for
one CPU and is spread over the nodes. A task that Ray cannot complete (its node died
after the retries, say) comes back as a failed cell naming the Ray error; rerunning
``score`` runs it again.
"""

from __future__ import annotations

import hashlib
import io
import os
import shutil
import socket
import tempfile
import threading
import zipfile
from collections import deque
from concurrent.futures import Future
from dataclasses import replace
from pathlib import Path
from typing import Any

from hazardworld.scoring.manifest import _SKIP_DIRS
from hazardworld.scoring.runner import CellOutcome, Limits, run_cell

INSTALL_HINT = "--backend ray needs the ray package: pip install 'hazardworld[ray]' (or pip install 'ray>=2.9,<3')"
MAX_BUNDLE_BYTES = 512 * 1024 * 1024
TASK_RETRIES = 2  # Ray reruns a task whose worker or node died; a cell's own failures are results, not errors
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)  # fixed member times: the same folder gives the same archive and hash


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as exc:
        raise ValueError(f"{INSTALL_HINT} ({exc})") from None
    return ray


def pack_submission(folder: str | Path) -> tuple[str, bytes]:
    """(sha256, zip bytes) of a submission folder, caches left out, in a deterministic order."""
    root = Path(folder)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in sorted(root.rglob("*")):
            rel = path.relative_to(root)
            if any(part in _SKIP_DIRS for part in rel.parts) or path.suffix == ".pyc" or not path.is_file():
                continue
            info = zipfile.ZipInfo(rel.as_posix(), _ZIP_TIME)
            info.external_attr = (path.stat().st_mode & 0o777) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, path.read_bytes())
    data = buffer.getvalue()
    if len(data) > MAX_BUNDLE_BYTES:
        raise ValueError(f"{root} packs to {len(data)} bytes, over the {MAX_BUNDLE_BYTES}-byte limit for Ray; "
                         "keep large files (datasets, logs) out of the submission folder")
    return hashlib.sha256(data).hexdigest(), data


def unpack_submission(digest: str, data: bytes, base: str | Path | None = None) -> Path:
    """The submission unpacked on this node, once per archive (concurrent tasks race safely)."""
    root = Path(base or tempfile.gettempdir()) / "hazardworld-ray-submissions"
    target = root / digest
    if target.is_dir():
        return target
    if hashlib.sha256(data).hexdigest() != digest:
        raise ValueError(f"the submission archive does not match its SHA-256 {digest}")
    root.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=f".{digest[:12]}-", dir=root))
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            archive.extractall(scratch)
        try:
            os.rename(scratch, target)  # atomic: whole or absent
        except OSError:
            if not target.is_dir():
                raise
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return target


def run_cell_task(job: dict[str, Any], limits: Limits, digest: str, bundle: bytes) -> CellOutcome:
    """The body of one Ray task: unpack the submission here, run the cell, note the node."""
    import ray

    local = {**job, "submission": str(unpack_submission(digest, bundle))}
    outcome = run_cell(local, limits)
    node = {"ray_node": ray.get_runtime_context().get_node_id(), "host": socket.gethostname()}
    return replace(outcome, worker={**outcome.worker, **node})


class RayBackend:
    """Cells as Ray tasks on a local Ray (default) or the cluster at `address`."""

    name = "ray"

    def __init__(self, workers: int | None = None, address: str | None = None) -> None:
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise ValueError(f"workers must be a positive int, got {workers!r}")
        self.ray = _import_ray()
        self.workers, self.address = workers, address
        self._owns = False
        self._lock = threading.Lock()
        self._queue: deque[tuple[Future[CellOutcome], dict[str, Any], Limits]] = deque()
        self._running: dict[Any, Future[CellOutcome]] = {}
        self._bundles: dict[str, tuple[str, Any]] = {}
        self._closed = False
        self.window = 1

    # -- lifecycle ------------------------------------------------------------------------

    def __enter__(self) -> RayBackend:
        ray = self.ray
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"log_to_driver": False, "configure_logging": False}
            if self.address is None:
                kwargs["include_dashboard"] = False
            ray.init(address=self.address, **kwargs)
            self._owns = True
        self._task = ray.remote(num_cpus=1, max_retries=TASK_RETRIES, scheduling_strategy="SPREAD")(run_cell_task)
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.window = self.workers or max(1, cpus)
        return self

    def __exit__(self, *exc: object) -> None:
        with self._lock:
            self._closed = True
            queued, running = list(self._queue), list(self._running)
            self._queue.clear()
        for fut, _, _ in queued:
            fut.cancel()
        for ref in running:  # only after an error in the driver: the harness waits for every cell otherwise
            try:
                self.ray.cancel(ref, force=True)
            except Exception:  # already finished or its node is gone
                pass
        if self._owns:
            self.ray.shutdown()
            self._owns = False

    def describe(self) -> dict[str, Any]:
        ray = self.ray
        nodes = [n for n in ray.nodes() if n.get("Alive")]
        return {"backend": self.name, "ray_version": ray.__version__, "ray_address": self.address or "local",
                "ray_nodes": len(nodes), "ray_cpus": int(ray.cluster_resources().get("CPU", 0)),
                "in_flight": self.window}

    # -- cells ----------------------------------------------------------------------------

    def submit(self, job: dict[str, Any], limits: Limits, cancel: threading.Event) -> Future[CellOutcome]:
        """A future of the cell's outcome; the task starts when fewer than `window` are in flight."""
        fut: Future[CellOutcome] = Future()
        with self._lock:
            if self._closed:
                raise RuntimeError("the Ray backend is closed")
            self._queue.append((fut, job, limits))
        self._pump()
        return fut

    def _bundle(self, folder: str) -> tuple[str, Any]:
        if folder not in self._bundles:
            digest, data = pack_submission(folder)
            self._bundles[folder] = (digest, self.ray.put(data))
        return self._bundles[folder]

    def _pump(self) -> None:
        while True:
            with self._lock:
                if self._closed or not self._queue or len(self._running) >= self.window:
                    return
                fut, job, limits = self._queue.popleft()
                if not fut.set_running_or_notify_cancel():
                    continue
                digest, bundle = self._bundle(job["submission"])
                ref = self._task.remote(job, limits, digest, bundle)
                self._running[ref] = fut
            ref.future().add_done_callback(lambda done, ref=ref: self._finished(ref, done))

    def _finished(self, ref: Any, done: Future) -> None:
        with self._lock:
            fut = self._running.pop(ref, None)
        if fut is None:
            return
        try:
            fut.set_result(done.result())
        except BaseException as exc:  # Ray could not run the task: a failed cell, with Ray's reason
            first = str(exc).strip().splitlines()[:1] or [""]
            fut.set_result(CellOutcome("failed", f"ray: the task did not complete: {type(exc).__name__}: {first[0]}",
                                       None, 0.0, None, 0, ""))
        self._pump()


__all__ = ["INSTALL_HINT", "RayBackend", "pack_submission", "run_cell_task", "unpack_submission"]
