"""The world builder: one robot scene, household objects, the box, the tray and primitive shapes.

The world is composed with :class:`mujoco.MjSpec` (the robot's ``scene.xml``, then one attached
copy of ``envs/assets/objects/<kind>.xml`` per object, the box and the tray, and bodies built from
:class:`PrimitiveObject` descriptions such as an ASM's ``<environment>``) and compiled once.
:class:`WorldInfo` tells tasks where everything is in the compiled model, so that they can sample
object poses at reset by writing ``qpos``. That is reset, not teleporting: during an episode only
physics moves objects.

Frames and units: world frame at the centre of the table top, z up, metres, kilograms,
quaternions ``(w, x, y, z)``.
"""

from mp_gym.vocabulary import SHAPES
from mp_gym.world.compose import build_world
from mp_gym.world.info import ObjectInfo, Region, WorldInfo
from mp_gym.world.objects import (
    FIXTURES,
    ObjectPlacement,
    PrimitiveObject,
    available_objects,
    objects_dir,
)
from mp_gym.world.sampling import place_objects_in_box

__all__ = [
    "FIXTURES",
    "SHAPES",
    "ObjectInfo",
    "ObjectPlacement",
    "PrimitiveObject",
    "Region",
    "WorldInfo",
    "available_objects",
    "build_world",
    "objects_dir",
    "place_objects_in_box",
]
