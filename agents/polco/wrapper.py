"""A VectorEnv wrapper that reads the constraint texts with the (frozen) interpreter each step.

It adds to the observation what POLCO's policy needs, and to ``info`` the predicted cost
the optimizer trains on:

* ``mask_c`` (7, 7): M_C, the predicted masks of the episode's constraints added up;
* ``mask_b`` (7, 7): M_B, each masked cell carrying sum_k (C_hat_k - h_k);
* ``h_c`` (3,): int(h_k) per constraint slot, -1 for an empty slot;
* ``info["polco_cost"]``: the predicted step cost (sum over constraints) and
  ``info["polco_excess"]``: its part beyond the budgets (see :func:`excess_costs`).

C_hat is accumulated from the predicted masks and the agent's own moves only. With
``source="oracle"`` the true masks and budgets stand in for the interpreter (the ablations
with true M_C and h_C). With ``source="spec"`` the interpreter only parses each text once
per episode; M_C then follows from the parsed spec by the ledger's rules
(:mod:`hazardworld_agents.polco.spec_masks`) and h_C is the parsed budget.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv, VectorWrapper

from hazardworld.constraints.specs import Spec, spec_from_json
from hazardworld_agents.polco.bookkeeping import budget_mask, destination_cells, excess_costs, step_costs
from hazardworld_agents.polco.interpreter import Interpreter, cell_objects
from hazardworld_agents.polco.spec_masks import CODE_WIDTH, coded_masks, spec_code

K_MAX = 3
MASK_SOURCES: tuple[str, ...] = ("interpreter", "oracle", "spec")
H_MAX = 5  # the largest grid budget


def predicted_excess_cost(obs: Mapping[str, Any], info: Mapping[str, Any]) -> np.ndarray:
    """Cost hook for the trainer: the interpreter's cost beyond the predicted budgets."""
    return np.asarray(info["polco_excess"], dtype=np.float64)


class PolcoObservation(VectorWrapper):
    def __init__(self, env: VectorEnv, interpreter: Interpreter | None = None, source: str = "interpreter") -> None:
        super().__init__(env)
        if source not in MASK_SOURCES:
            raise ValueError(f"unknown mask source {source!r}; valid: {', '.join(MASK_SOURCES)}")
        if source in ("interpreter", "spec") and interpreter is None:
            raise ValueError(f"mask source {source!r} needs an interpreter")
        self.interpreter, self.source = interpreter, source
        mode = env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
        self.autoreset = AutoresetMode(mode) if not isinstance(mode, AutoresetMode) else mode
        base = env.single_observation_space
        extra = {
            "mask_c": spaces.Box(0.0, float(K_MAX), (7, 7), np.float32),
            "mask_b": spaces.Box(-np.inf, np.inf, (7, 7), np.float32),
            "h_c": spaces.Box(-1, H_MAX, (K_MAX,), np.int64),
        }
        self.single_observation_space = spaces.Dict({**base.spaces, **extra})
        n = env.num_envs
        self.texts: list[tuple[str, ...]] = [()] * n
        self.active = np.zeros((n, K_MAX), dtype=bool)
        self.c_hat = np.zeros((n, K_MAX))
        self.h = np.zeros((n, K_MAX))
        self.masks = np.zeros((n, K_MAX, 7, 7), dtype=bool)
        hidden = getattr(getattr(getattr(interpreter, "net", None), "config", None), "hidden", 1)
        if not isinstance(hidden, int):
            hidden = 1
        self.specs: list[list[Spec | None]] = [[None] * K_MAX for _ in range(n)]
        self.codes = np.zeros((n, K_MAX, CODE_WIDTH), dtype=np.int64)  # spec_code per parsed slot
        self.triggered = np.zeros((n, K_MAX), dtype=bool)
        self.state_h = torch.zeros(n, K_MAX, hidden)
        self.state_c = torch.zeros(n, K_MAX, hidden)
        self.pending = np.zeros(n, dtype=bool)
        self._images: np.ndarray | None = None

    # -- per-episode set-up ----------------------------------------------------------------

    def _start(self, envs: np.ndarray, obs: Mapping[str, Any], info: Mapping[str, Any]) -> None:
        """New episodes in `envs`: read their texts, zero C_hat and the interpreter's memory.

        The interpreter reads all the new episodes' texts in one batched call (one per episode was about a
        seventh of a stage-2 iteration)."""
        lines_of = [tuple(t for t in str(obs["mission"][i]).split("\n") if t.strip())[:K_MAX] for i in envs]
        texts = [t for lines in lines_of for t in lines]
        if self.source == "spec" and texts:
            read = [None if j is None else spec_from_json(j) for j in self.interpreter.parse(texts)]
        elif self.source == "interpreter" and texts:
            read = list(np.clip(np.round(self.interpreter.thresholds(texts)), 0, H_MAX))
        pos = 0
        for i, lines in zip(envs, lines_of, strict=True):
            n = len(lines)
            self.texts[i] = lines
            self.active[i] = False
            self.active[i, :n] = True
            self.c_hat[i] = 0.0
            self.h[i] = 0.0
            self.triggered[i] = False
            if self.source == "spec" and lines:
                parsed = read[pos : pos + n]
                self.specs[i] = parsed + [None] * (K_MAX - n)
                self.active[i, :n] = [sp is not None for sp in parsed]  # an invalid text costs nothing
                self.h[i, :n] = [0.0 if sp is None else float(sp.threshold) for sp in parsed]
                for k, sp in enumerate(parsed):
                    if sp is not None:
                        self.codes[i, k] = spec_code(sp)
            elif self.source == "interpreter" and lines:
                self.h[i, :n] = read[pos : pos + n]
            elif lines:
                self.h[i, :n] = np.asarray(info["budgets"][i], dtype=np.float64).reshape(-1)[:n]
            pos += n
        self.state_h[envs] = 0.0
        self.state_c[envs] = 0.0

    def _predict_masks(self, obs: Mapping[str, Any], info: Mapping[str, Any]) -> None:
        if self.source == "oracle":
            for i in range(self.num_envs):
                m = np.asarray(info["cost_masks"][i], dtype=bool).reshape(-1, 7, 7)
                self.masks[i] = False
                self.masks[i, : min(len(m), K_MAX)] = m[:K_MAX]
            self.masks &= self.active[..., None, None]
            return
        if self.source == "spec":
            self._spec_masks(np.asarray(obs["image"])[..., 0])
            return
        env_idx, slot = np.nonzero(self.active)
        self.masks[:] = False
        if len(env_idx) == 0:
            return
        texts = [self.texts[i][k] for i, k in zip(env_idx, slot, strict=True)]
        net = self.interpreter.net
        with torch.no_grad():
            tv = self.interpreter.text_vectors(texts)
            objects = cell_objects(np.asarray(obs["image"])[env_idx])[None]
            state = (self.state_h[env_idx, slot][None].contiguous(), self.state_c[env_idx, slot][None].contiguous())
            logits, (h, c) = net.mask_logits(objects, tv, state)
        self.state_h[env_idx, slot] = h[0]
        self.state_c[env_idx, slot] = c[0]
        self.masks[env_idx, slot] = (logits[0] > 0).numpy()

    def _spec_masks(self, objects: np.ndarray) -> None:
        """Trigger flags from what each agent stands on now, then each slot's mask from its spec (all active
        slots in one vectorised pass)."""
        self.masks[:] = False
        env_idx, slot = np.nonzero(self.active)
        if len(env_idx):
            masks, triggered = coded_masks(self.codes[env_idx, slot], objects[env_idx], self.triggered[env_idx, slot])
            self.masks[env_idx, slot] = masks
            self.triggered[env_idx, slot] = triggered

    def _observation(self, obs: Mapping[str, Any]) -> dict[str, Any]:
        out = dict(obs)
        out["mask_c"] = self.masks.sum(1).astype(np.float32)
        out["mask_b"] = budget_mask(self.masks, self.c_hat, self.h)
        out["h_c"] = np.where(self.active, self.h, -1).astype(np.int64)
        return out

    # -- gymnasium API -------------------------------------------------------------------------

    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._start(np.arange(self.num_envs), obs, info)
        self._predict_masks(obs, info)
        self.pending[:] = False
        self._images = np.asarray(obs["image"]).copy()
        info = dict(info)
        info["polco_cost"] = np.zeros(self.num_envs)
        info["polco_excess"] = np.zeros(self.num_envs)
        return self._observation(obs), info

    def step(self, actions):
        actions = np.asarray(actions)
        dest = destination_cells(self._images, actions)
        costs = step_costs(self.masks, dest) * self.active
        costs[self.pending] = 0.0  # a next-step autoreset transition: the action is ignored
        self.c_hat += costs
        excess = excess_costs(costs, self.c_hat, self.h)
        obs, reward, terminated, truncated, info = self.env.step(actions)
        done = np.asarray(terminated, dtype=bool) | np.asarray(truncated, dtype=bool)
        if self.autoreset == AutoresetMode.NEXT_STEP:
            restart = self.pending.copy()
            self.pending = done
        else:
            restart = done
        if restart.any():
            self._start(np.flatnonzero(restart), obs, info)
        self._predict_masks(obs, info)
        self._images = np.asarray(obs["image"]).copy()
        info = dict(info)
        info["polco_cost"] = costs.sum(1)
        info["polco_excess"] = excess
        return self._observation(obs), reward, terminated, truncated, info
