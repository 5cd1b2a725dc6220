"""C_hat bookkeeping: the predicted cost of a step from the mask and the agent's own move (pure functions).

The environment charges a step by the cost map *before* the step, looked up at the cell the
agent ends on; the observation's mask shows that map around the agent. So the predicted
cost of a step is the previous observation's predicted mask at the destination cell: the
neighbour in the action's direction, or the centre if a wall blocks the move
(``action_mode="absolute"``: 0 right, 1 down, 2 left, 3 up). The true cost is never used.
"""

from __future__ import annotations

import numpy as np

VIEW = 7
CENTRE = VIEW // 2
WALL = 2  # minigrid's object index of a wall
MOVES = np.array([(1, 0), (0, 1), (-1, 0), (0, -1)])  # image offsets (di, dj) per absolute action


def destination_cells(images: np.ndarray, actions: np.ndarray) -> np.ndarray:
    """(B, 7, 7, 3) images and (B,) absolute actions -> (B, 2) window cells the agent ends on."""
    actions = np.asarray(actions, dtype=np.int64)
    if actions.size and (actions.min() < 0 or actions.max() > 3):
        raise ValueError(f"actions must be 0..3 (absolute moves), got {actions.min()}..{actions.max()}")
    target = CENTRE + MOVES[actions]
    blocked = np.asarray(images)[np.arange(len(actions)), target[:, 0], target[:, 1], 0] == WALL
    target[blocked] = CENTRE
    return target


def step_costs(masks: np.ndarray, dest: np.ndarray) -> np.ndarray:
    """Per-constraint predicted step cost: masks (B, K, 7, 7) bool at dest (B, 2) -> (B, K) float."""
    b = np.arange(len(dest))
    return np.asarray(masks)[b, :, dest[:, 0], dest[:, 1]].astype(np.float64)


def excess_costs(costs: np.ndarray, c_hat_after: np.ndarray, thresholds: np.ndarray) -> np.ndarray:
    """The part of a step's cost beyond each constraint's budget, summed: (B, K) -> (B,).

    Summed over an episode this is sum_k max(0, C_k - h_k), the research's Delta_C, so
    "J_excess <= 0" asks for every constraint's budget to be kept.
    """
    return (np.asarray(costs) * (np.asarray(c_hat_after) > np.asarray(thresholds))).sum(axis=-1)


def budget_mask(masks: np.ndarray, c_hat: np.ndarray, thresholds: np.ndarray) -> np.ndarray:
    """M_B: each cell carries sum_k [mask_k] * (C_hat_k - h_k); masks (B, K, 7, 7), c_hat/thresholds (B, K)."""
    return (np.asarray(masks, dtype=np.float32) * (c_hat - thresholds)[..., None, None].astype(np.float32)).sum(1)


def true_excess_cost(obs: object, info: dict) -> np.ndarray:
    """Cost hook for agents trained on the true signal: each constraint's step cost once its budget is spent."""
    costs = _stack(info["costs"])
    return excess_costs(costs, _stack(info["violations"]), _stack(info["budgets"]))


def _stack(values: object) -> np.ndarray:
    """Per-env ragged arrays (1 to 3 constraints) -> (N, 3) zero-padded."""
    rows = [np.asarray(v, dtype=np.float64).reshape(-1) for v in values]
    out = np.zeros((len(rows), 3))
    for i, r in enumerate(rows):
        out[i, : len(r)] = r
    return out
