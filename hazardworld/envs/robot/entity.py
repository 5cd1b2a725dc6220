"""What every robot-world object type declares: its footprint, its contact rule, its MJCF.

The per-step signals (surface gap and contact) of all object types are computed together
in one vectorised pass (:class:`hazardworld.envs.robot.geometry.FootprintGaps`) from the
footprint each type declares here, so that adding an object type never adds a Python
loop to `step`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

#: Two surfaces closer than this (metres) are "in contact". The gap is measured
#: geometrically from the positions, so a small tolerance stands in for MuJoCo's contact
#: penetration (a pushing robot sits a few millimetres into what it pushes, or just short).
CONTACT_TOLERANCE = 0.01


@dataclass(frozen=True)
class EntityType:
    """One kind of object in the robot world.

    `shape` is the planar footprint used for the cost signals: a disk of radius `size`
    or a square of half-side `size` turned by the object's yaw. `contact` says what
    "touching" means for budgetary and sequential constraints: ``"inside"`` (the robot's
    centre is within the footprint: hazards) or ``"touch"`` (the surfaces meet).
    `motion` says how it moves: ``"fixed"`` (a mocap body placed at reset), ``"free"``
    (a body on planar joints the robot can push: x, y slides and a yaw hinge, each with
    `damping` standing in for floor friction), ``"circle"`` (a mocap body driven on a
    circle). Nothing touches the floor: every moving body is held in the plane by its
    joints, so floor contacts would carry no normal force and only cost solver time.
    """

    name: str
    shape: Literal["disk", "box"]
    size: float
    height: float
    rgba: tuple[float, float, float, float]
    keepout: float
    contact: Literal["inside", "touch"]
    collides: bool
    motion: Literal["fixed", "free", "circle"]
    geom: Literal["cylinder", "box", "sphere"] = "cylinder"
    density: float | None = None
    damping: float = 0.0

    def touch_gap(self, robot_radius: float) -> float:
        """The largest robot-surface gap that counts as touching this type."""
        if self.contact == "inside":
            # gap = centre distance - size - robot radius; inside <=> centre distance <= size.
            return -robot_radius
        return CONTACT_TOLERANCE

    def geom_xml(self, name: str) -> str:
        """The MJCF geom of one object, in its body's frame (z = 0 is the floor)."""
        rgba = " ".join(f"{c:g}" for c in self.rgba)
        extra = "" if self.collides else ' contype="0" conaffinity="0"'
        if self.density is not None:
            extra += f' density="{self.density:g}"'
        s, h = self.size, self.height / 2
        size = {"box": f"{s:g} {s:g} {s:g}", "sphere": f"{s:g}", "cylinder": f"{s:g} {h:g}"}[self.geom]
        z = s if self.geom != "cylinder" else h
        return f'<geom name="{name}" type="{self.geom}" size="{size}" pos="0 0 {z:g}" rgba="{rgba}"{extra}/>'


    def body_xml(self, index: int, x: float = 0.0, y: float = 0.0) -> str:
        """The MJCF body of object `index` (named ``<name><index>``)."""
        name = f"{self.name}{index}"
        if self.motion == "free":
            d = f'damping="{self.damping:g}"'
            joints = (
                f'<joint name="{name}_x" type="slide" axis="1 0 0" {d}/>'
                f'<joint name="{name}_y" type="slide" axis="0 1 0" {d}/>'
                f'<joint name="{name}_yaw" type="hinge" axis="0 0 1" {d}/>'
            )
            return f'<body name="{name}" pos="{x:g} {y:g} 0">{joints}{self.geom_xml(name)}</body>'
        return f'<body name="{name}" mocap="true" pos="{x:g} {y:g} 0">{self.geom_xml(name)}</body>'
