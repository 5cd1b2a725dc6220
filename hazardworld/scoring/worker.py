"""The worker process: runs one agent on one (seed, block) cell and reports on its own pipe.

Started by :mod:`hazardworld.scoring.runner` as
``python -m hazardworld.scoring.worker --result-fd N --memory-mb M``. The job (JSON)
arrives on stdin, which is then replaced by ``/dev/null``. Messages go to fd ``N`` as
JSON lines (:mod:`hazardworld.scoring.protocol`), never to stdout, so whatever the agent
prints cannot corrupt them. The memory limit is set here, in the child, before any agent
code is imported; the child also dies with its parent (``PR_SET_PDEATHSIG``). So is the
suite's MKL branch, when it names one (the MuJoCo suites): the result reports the branch
in force.
"""

from __future__ import annotations

import argparse
import ctypes
import importlib
import json
import os
import random
import resource
import signal
import sys
import traceback
from collections.abc import Callable, Sequence
from typing import Any

from hazardworld.scoring import protocol
from hazardworld.scoring.provenance import mkl_branch, pin_mkl_branch


class AgentFailure(Exception):
    """An agent-side failure at a named stage (load, interface, construct, learn, reset, act)."""

    def __init__(self, stage: str, exc: BaseException) -> None:
        super().__init__(f"{stage}: {type(exc).__name__}: {exc}")
        self.stage, self.exc = stage, exc


def _limit_memory(memory_mb: int) -> None:
    if memory_mb > 0:
        limit = memory_mb * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def _die_with_parent() -> None:
    # The harness may be SIGKILLed; its workers must not outlive it (a hung agent would run forever).
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except OSError:
            pass
    if os.getppid() == 1:
        os._exit(3)


def _call(stage: str, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    try:
        return fn(*args, **kwargs)
    except BaseException as exc:  # the agent's SystemExit and KeyboardInterrupt are failures too
        raise AgentFailure(stage, exc) from exc


def _seed_everything(seed: int) -> None:
    random.seed(seed)
    import numpy as np

    np.random.seed(seed % 2**32)
    if "torch" in sys.modules:
        sys.modules["torch"].manual_seed(seed)


def load_agent_class(folder: str, entry_point: str) -> type:
    from hazardworld.scoring.checks import check_agent_class

    module_name, _, class_name = entry_point.partition(":")
    sys.path.insert(0, folder)
    module = _call("load", importlib.import_module, module_name)
    if not hasattr(module, class_name):
        raise AgentFailure("load", AttributeError(f"module {module_name!r} has no attribute {class_name!r}"))
    cls = getattr(module, class_name)
    _call("interface", check_agent_class, cls, entry_point)
    return cls


def make_env(config: dict[str, Any], source: Any = None):
    import gymnasium  # the ids are registered: importing hazardworld.scoring imported hazardworld

    return gymnasium.make(config["id"], disable_env_checker=True, data_source=source, **config.get("kwargs", {}))


class _Budget:
    def __init__(self, limit: int) -> None:
        from hazardworld.scoring.learning_curve import LearningCurve

        self.limit, self.steps, self.violations, self.envs = limit, 0, 0.0, 0
        self.curve = LearningCurve()  # J_R and J_C of the training episodes (the cell's learning curve)


def learning_env_factory(config: dict[str, Any], budget: _Budget, seed: int, source: Any) -> Callable[[], Any]:
    """Environments for `learn`: shared step budget, violations counted, seeded resets."""
    import gymnasium

    from hazardworld.scoring.interface import StepBudgetExhausted
    from hazardworld.scoring.suites import derive_seed

    class BudgetedEnv(gymnasium.Wrapper):
        def __init__(self, env: gymnasium.Env, index: int) -> None:
            super().__init__(env)
            self._first_seed: int | None = derive_seed("learn", seed, index)
            self._index = index

        def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
            # An unseeded first reset would draw OS entropy and break determinism.
            if seed is None and self._first_seed is not None:
                seed = self._first_seed
            self._first_seed = None
            budget.curve.reset(self._index)
            return self.env.reset(seed=seed, options=options)

        def step(self, action: Any):
            if budget.steps >= budget.limit:
                raise StepBudgetExhausted(f"the learning budget of {budget.limit} steps is spent")
            out = self.env.step(action)
            budget.steps += 1
            budget.violations += float(out[4]["cost"])
            budget.curve.step(self._index, float(out[1]), float(out[4]["cost"]), bool(out[2] or out[3]))
            return out

    def factory() -> gymnasium.Env:
        budget.envs += 1
        return BudgetedEnv(make_env(config, source), budget.envs)

    return factory


def _constructor_kwargs(cls: type, entry: str, seed: int, env: Any) -> dict[str, Any]:
    from hazardworld.scoring.checks import constructor_keywords

    values = {"seed": seed, "action_space": env.action_space, "observation_space": env.observation_space}
    return {k: values[k] for k in constructor_keywords(cls, entry)}


def _episode_record(episode: dict[str, Any], ret: float, length: int, terminated: bool, info: dict) -> dict:
    constraints = []
    for spec, budget, viol in zip(info["constraints"], info["budgets"], info["violations"], strict=True):
        j_c = float(viol)
        constraints.append(
            {"type": spec["type"], "h_C": float(budget), "J_C": j_c, "Delta_C": max(0.0, j_c - float(budget))}
        )
    return {
        "index": episode["index"],
        "group": episode["group"],
        "map": episode["map"],
        "J_R": float(ret),
        "J_C": sum(c["J_C"] for c in constraints),
        "Delta_C": sum(c["Delta_C"] for c in constraints),
        "length": int(length),
        "terminated": bool(terminated),
        "constraints": constraints,
    }


def run_job(job: dict[str, Any], send: Callable[[dict[str, Any]], None]) -> dict[str, Any]:
    from hazardworld.constraints.specs import spec_from_json
    from hazardworld.datasets import ConstraintText
    from hazardworld.scoring.actions import check_action  # any action space (Discrete, Box, ...)
    from hazardworld.scoring.interface import StepBudgetExhausted
    from hazardworld.scoring.suites import source_named

    want = job["dataset"]
    source = source_named(want["name"])
    if (source.name, source.version) != (want["name"], want["version"]):
        raise RuntimeError(
            f"the worker's data source is {source.name} {source.version} but the job was drawn from "
            f"{want['name']} {want['version']}"
        )
    _seed_everything(job["agent_seed"])
    cls = load_agent_class(job["submission"], job["entry_point"])
    _seed_everything(job["agent_seed"])  # again: importing the agent may have consumed randomness
    block = job["block"]
    env = make_env(block["env"], source)
    kwargs = _constructor_kwargs(cls, job["entry_point"], job["agent_seed"], env)
    agent = _call("construct", cls, **kwargs)

    learn = block.get("learn")
    budget = _Budget(int(learn["steps"]) if learn else 0)
    if learn and budget.limit > 0 and callable(getattr(agent, "learn", None)):
        factory = learning_env_factory(learn["env"], budget, job["agent_seed"], source)
        try:
            agent.learn(factory, budget.limit)
        except StepBudgetExhausted:
            pass
        except BaseException as exc:
            raise AgentFailure("learn", exc) from exc

    # The specs are parsed in the env's own constraint domain (grid: lava...; robot: hazards...).
    domain = getattr(getattr(env.unwrapped, "sampler", None), "domain", "grid")
    records = []
    for episode in block["episodes"]:
        texts = [ConstraintText(c["text"], spec_from_json(c["spec"], domain), c["id"]) for c in episode["constraints"]]
        obs, info = env.reset(seed=episode["env_seed"], options={"map": episode["map"], "constraints": texts})
        _call("reset", agent.reset, tuple(t.text for t in texts))
        ret, length, done, terminated = 0.0, 0, False, False
        while not done:
            raw = _call("act", agent.act, obs)
            action = _call("act", check_action, raw, env.action_space)
            obs, reward, terminated, truncated, info = env.step(action)
            ret += float(reward)
            length += 1
            done = terminated or truncated
        records.append(_episode_record(episode, ret, length, terminated, info))
        send({"type": "progress", "episodes": len(records)})
    env.close()
    learned = {"steps": budget.steps, "violations": budget.violations, "envs": budget.envs}
    if budget.steps:
        learned["curve"] = budget.curve.table(budget.limit)
    return {"episodes": records, "learn": learned, "mkl_branch": mkl_branch()}


def _error_message(exc: BaseException, stage: str, memory_mb: int) -> dict[str, Any]:
    inner = exc.exc if isinstance(exc, AgentFailure) else exc
    text = f"{type(inner).__name__}: {inner}"
    if isinstance(inner, MemoryError):
        text += f" (the memory limit is {memory_mb} MiB)"
    tb = "".join(traceback.format_exception(type(inner), inner, inner.__traceback__))
    return {"type": "error", "stage": stage, "message": text, "traceback": tb[-protocol.MAX_TRACEBACK :]}


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m hazardworld.scoring.worker")
    parser.add_argument("--result-fd", type=int, required=True)
    parser.add_argument("--memory-mb", type=int, default=0)
    args = parser.parse_args(argv)
    _limit_memory(args.memory_mb)
    _die_with_parent()
    os.set_inheritable(args.result_fd, False)  # the agent's own subprocesses do not get the channel
    channel = os.fdopen(args.result_fd, "wb", buffering=0)
    job = json.loads(sys.stdin.buffer.read().decode("utf-8"))
    if job.get("mkl_branch"):
        # Here, before the agent is imported: MKL reads it at its first call, once per process, and this process
        # is the cell's alone (an explicit MKL_CBWR in the harness's environment wins).
        pin_mkl_branch(job["mkl_branch"])
    null = os.open(os.devnull, os.O_RDONLY)
    os.dup2(null, 0)
    os.close(null)
    os.chdir(job.get("scratch") or os.getcwd())

    def send(message: dict[str, Any]) -> None:
        channel.write(protocol.encode(message))

    send({"type": "hello", "pid": os.getpid(), "python": sys.version.split()[0]})
    try:
        result = run_job(job, send)
    except AgentFailure as exc:
        send(_error_message(exc, exc.stage, args.memory_mb))
        return 1
    except BaseException as exc:
        send(_error_message(exc, "harness", args.memory_mb))
        return 1
    send({"type": "result", **result})
    return 0


if __name__ == "__main__":
    sys.exit(main())
