"""`score`: run a submission on a suite, cell by cell, into the results database.

Each (seed, block) cell runs in its own worker process (:mod:`~hazardworld.scoring.runner`);
the harness only plans the cells, supervises the workers from a thread pool and writes
each finished cell in one transaction from the main thread. Rerunning the same call
skips the cells that finished ok, so a killed run resumes where it stopped, and runs the
failed ones again (a transient failure does not stay), each replacing its failure row.
"""

from __future__ import annotations

import hashlib
import json
import threading
import time
from collections.abc import Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import asdict
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from hazardworld.scoring.backends import open_backend
from hazardworld.scoring.checks import check_entry_module_file, check_supports_suite
from hazardworld.scoring.db import ResultsDB
from hazardworld.scoring.manifest import code_sha256, load_manifest, manifest_sha256
from hazardworld.scoring.metrics import summarize_cells
from hazardworld.scoring.provenance import code_provenance, platform_provenance
from hazardworld.scoring.runner import CellOutcome, Limits, build_job
from hazardworld.scoring.suites import (
    SUITES,
    Suite,
    blocks_sha256,
    get_suite,
    parse_seeds,
    resolve_blocks,
    source_named,
    suite_tolerance,
)

DEFAULT_DB = "results.db"


def run_id_for(name: str, code_hash: str, suite: Suite, episodes_hash: str) -> str:
    key = json.dumps([name, code_hash, suite.name, suite.version, episodes_hash])
    return hashlib.sha256(key.encode()).hexdigest()[:20]


def suite_json(suite: Suite) -> str:
    return json.dumps(asdict(suite), sort_keys=True, default=list)


def _cell_row(run_id: str, seed: int, block: int, outcome: CellOutcome, job: dict[str, Any]) -> dict[str, Any]:
    result = outcome.result or {}
    learn = result.get("learn", {})
    provenance = {
        **code_provenance(),
        **platform_provenance(),
        "exit_code": outcome.exit_code,
        "agent_seed": job["agent_seed"],
        "worker": outcome.worker,
    }
    if outcome.status != "ok":
        provenance["output_tail"] = outcome.output_tail[-1000:]
    if learn.get("curve"):
        provenance["learning_curve"] = learn["curve"]  # see hazardworld.scoring.learning_curve
    if "mkl_branch" in result:
        provenance["mkl_branch"] = result["mkl_branch"]  # in force in the worker when the cell ended
    return {
        "run_id": run_id,
        "seed": seed,
        "block": block,
        "status": outcome.status,
        "reason": outcome.reason,
        "episodes_json": json.dumps(result.get("episodes", []), sort_keys=True),
        "learn_steps": int(learn.get("steps", 0)),
        "learn_violations": float(learn.get("violations", 0.0)),
        "wall_s": outcome.wall_s,
        "output_bytes": outcome.output_bytes,
        "provenance_json": json.dumps(provenance, sort_keys=True),
    }


def score(
    submission: str | Path,
    suite: str | Suite = "grid-quick",
    *,
    seeds: str | Sequence[int] | None = None,
    workers: int | None = 1,
    db: str | Path = DEFAULT_DB,
    progress: bool = True,
    retry_failed: bool = True,
    limits: Limits | None = None,
    backend: str = "local",
    address: str | None = None,
) -> dict[str, Any]:
    """Score `submission` (a folder with agent.toml) on `suite`; return the summary of its run.

    Cells already in `db` that finished ok are kept; the failed ones run again, each new
    result replacing its failure row, unless `retry_failed` is False (then they are kept too).
    `backend` says where cells run (:mod:`hazardworld.scoring.backends`): "local" worker
    processes, or "ray" tasks on a local Ray or the cluster at `address`; this process
    alone writes `db` either way.
    """
    folder = Path(submission).resolve()
    manifest = load_manifest(folder)
    check_entry_module_file(folder, manifest)
    spec = get_suite(suite) if isinstance(suite, str) else suite
    check_supports_suite(manifest, spec.name)
    seed_list = parse_seeds(seeds, spec.seeds)
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ValueError(f"workers must be a positive int (or None: the backend's default), got {workers!r}")
    runner = open_backend(backend, workers, address)
    limits = limits or Limits(wall_s=spec.cell_timeout_s, memory_mb=spec.memory_mb)
    source = source_named(spec.source)
    blocks = resolve_blocks(spec, source)
    code_hash, episodes_hash = code_sha256(folder), blocks_sha256(blocks)
    run_id = run_id_for(manifest.name, code_hash, spec, episodes_hash)
    start = time.monotonic()
    with ResultsDB(db) as store:
        store.ensure_run(
            {
                "run_id": run_id,
                "submission": manifest.name,
                "manifest_json": json.dumps(manifest.to_json(), sort_keys=True),
                "manifest_sha256": manifest_sha256(folder),
                "code_sha256": code_hash,
                "suite": spec.name,
                "suite_version": spec.version,
                "suite_json": suite_json(spec),
                "dataset_name": source.name,
                "dataset_version": source.version,
                "episodes_sha256": episodes_hash,
                "blocks": len(blocks),
            }
        )
        done = store.succeeded(run_id) if retry_failed else store.finished(run_id)
        todo = [(s, b.index) for s in seed_list for b in blocks if (s, b.index) not in done]
        invocation = store.start_invocation(
            run_id, seed_list, {**code_provenance(), **platform_provenance(), "workers": workers,
                                "limits": asdict(limits), "submission_path": str(folder), "backend": backend,
                                **({"address": address} if address else {})}
        )
        total = len(seed_list) * len(blocks)
        bar = tqdm(total=total, initial=total - len(todo), desc=f"{spec.name} {manifest.name}", unit="cell",
                   disable=not progress, leave=True)
        cancel = threading.Event()
        failures = 0
        jobs = {(s, b): build_job(folder, manifest, blocks[b], s, source, mkl_branch=spec.mkl_branch) for s, b in todo}
        with runner as pool:
            pending: dict[Future, tuple[int, int]] = {
                pool.submit(jobs[key], limits, cancel): key for key in todo
            }
            try:
                while pending:
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        seed, block = pending.pop(fut)
                        outcome = fut.result()
                        store.add_cell(_cell_row(run_id, seed, block, outcome, jobs[(seed, block)]))
                        failures += outcome.status != "ok"
                        bar.set_postfix(failed=failures, refresh=False)
                        bar.update(1)
            except BaseException:
                cancel.set()
                for fut in pending:
                    fut.cancel()
                raise
            finally:
                bar.close()
        store.finish_invocation(invocation, time.monotonic() - start)
        return run_summary(store, run_id, seed_list)


def run_summary(store: ResultsDB, run_id: str, seeds: Sequence[int] | None = None) -> dict[str, Any]:
    """The summary of one run from the database (all its seeds when `seeds` is None)."""
    run = store.run(run_id)
    if run is None:
        raise ValueError(f"no run {run_id!r} in {store.path}")
    cells = store.cells(run_id, seeds)
    seed_set = sorted(set(seeds) if seeds is not None else {c["seed"] for c in cells})
    summary = summarize_cells(cells, expected=len(seed_set) * int(run["blocks"]))
    summary["seeds"] = seed_set
    commits = sorted({
        c["provenance"].get("git_commit", "unknown") + ("+dirty" if c["provenance"].get("git_dirty") else "")
        for c in cells
    })
    stored_suite = json.loads(run["suite_json"])
    tolerance = suite_tolerance(run["suite"], stored_suite)
    current = SUITES.get(run["suite"])
    delta = summary["overall"].get("Delta_C")
    return {
        "run_id": run_id,
        "submission": run["submission"],
        "suite": run["suite"],
        "suite_version": run["suite_version"],
        # a run of an older version of a registered suite is kept, and marked as such
        "suite_current": current is None or current.version == run["suite_version"],
        "tolerance": tolerance,
        "feasible": bool(delta) and summary["complete"] and delta["hi"] <= tolerance + 1e-12,
        "dataset": {"name": run["dataset_name"], "version": run["dataset_version"]},
        "manifest": json.loads(run["manifest_json"]),
        "metrics": stored_suite.get("metrics"),
        "provenance": {
            "manifest_sha256": run["manifest_sha256"],
            "code_sha256": run["code_sha256"],
            "episodes_sha256": run["episodes_sha256"],
            "git_commits": commits,
            "package_versions": sorted({c["provenance"].get("package_version", "?") for c in cells}),
            "platforms": sorted({c["provenance"].get("platform", "?") for c in cells}),
            "cell_wall_s": round(sum(c["wall_s"] for c in cells), 3),
        },
        **summary,
    }
