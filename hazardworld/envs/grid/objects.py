"""World objects HazardWorld adds to minigrid: `Water` and `Grass`, walkable like `Lava`.

Each gets its own object index in minigrid's tables (`OBJECT_TO_IDX`), so the
(object, colour, state) image encoding tells the three cost tiles apart.
"""

from __future__ import annotations

from minigrid.core.constants import IDX_TO_OBJECT, OBJECT_TO_IDX
from minigrid.core.world_object import Lava, WorldObj
from minigrid.utils.rendering import fill_coords, point_in_circle, point_in_rect

WATER_IDX = 11
GRASS_IDX = 12
for _name, _idx in (("water", WATER_IDX), ("grass", GRASS_IDX)):
    if OBJECT_TO_IDX.setdefault(_name, _idx) != _idx:
        raise RuntimeError(f"minigrid already uses object index {_idx} for something else")
    IDX_TO_OBJECT[_idx] = _name


class Water(WorldObj):
    def __init__(self) -> None:
        super().__init__("water", "blue")

    def can_overlap(self) -> bool:
        return True

    def render(self, img) -> None:
        fill_coords(img, point_in_rect(0, 1, 0, 1), (40, 110, 230))
        for cx, cy in ((0.3, 0.35), (0.7, 0.65)):
            fill_coords(img, point_in_circle(cx, cy, 0.08), (190, 220, 255))


class Grass(WorldObj):
    def __init__(self) -> None:
        super().__init__("grass", "green")

    def can_overlap(self) -> bool:
        return True

    def render(self, img) -> None:
        fill_coords(img, point_in_rect(0, 1, 0, 1), (60, 170, 60))
        for x in (0.2, 0.45, 0.7):
            fill_coords(img, point_in_rect(x, x + 0.06, 0.55, 0.85), (20, 100, 20))


TILE_CLASSES: dict[str, type[WorldObj]] = {"lava": Lava, "water": Water, "grass": Grass}
