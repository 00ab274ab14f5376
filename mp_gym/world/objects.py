"""What a world may hold: household object kinds (``envs/assets/objects/<kind>.xml``) and
primitive shapes (boxes, cylinders, spheres, e.g. from an ASM's ``<environment>``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mp_gym.errors import ParameterError, choices
from mp_gym.paths import asset_path
from mp_gym.vocabulary import SHAPE_SIZES, SHAPES

#: Object files that are fixtures of a task, not objects to place.
FIXTURES = ("box", "tray")


def objects_dir() -> Path:
    """Directory holding the object MJCF files."""
    return asset_path("objects")


def available_objects() -> list[str]:
    """Kinds of household objects that :class:`ObjectPlacement` may name, sorted."""
    return sorted(p.stem for p in objects_dir().glob("*.xml") if p.stem not in FIXTURES)


@dataclass(frozen=True)
class ObjectPlacement:
    """One household object to put into the world.

    Attributes:
        kind: file stem in ``envs/assets/objects`` (see :func:`available_objects`).
        pos: world position of the object's body, ``(x, y, z)``; with only ``(x, y)`` the
            object rests on the table top in its file's orientation (its body z from the file).
        quat: world orientation ``(w, x, y, z)``; identity is the object's resting orientation.
        name: instance name; defaults to ``kind``, then ``kind_1``, ``kind_2``, ... for repeats.
            The body, its freejoint (``<name>_free``), its geoms (``<name>_...``) and its site
            ``<name>_centre`` carry it.
    """

    kind: str
    pos: tuple[float, ...] = (0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    name: str | None = None

    def __post_init__(self) -> None:
        if len(self.pos) not in (2, 3):
            raise ParameterError(
                f"ObjectPlacement {self.kind!r}: pos needs 2 or 3 values, got {self.pos}"
            )
        if len(self.quat) != 4:
            raise ParameterError(
                f"ObjectPlacement {self.kind!r}: quat needs 4 values, got {self.quat}"
            )


@dataclass(frozen=True)
class PrimitiveObject:
    """A box, cylinder or sphere, e.g. an object or obstacle of an ASM's ``<environment>``.

    Attributes:
        name: body name (an object also gets ``<name>_free``, ``<name>_geom``, ``<name>_centre``).
        shape: one of :data:`SHAPES`.
        size: MuJoCo geom size (half sizes): box ``(hx, hy, hz)``, cylinder ``(radius,
            half_height)`` along its z axis, sphere ``(radius,)``; metres.
        mass: kilograms (ignored for a static body).
        pos: world position of the body (the shape's centre).
        quat: world orientation ``(w, x, y, z)``.
        static: ``True`` for an obstacle welded to the world, ``False`` for a free object.
        rgba: colour.
    """

    name: str
    shape: str
    size: tuple[float, ...]
    mass: float = 0.1
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    static: bool = False
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.7, 1.0)

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ParameterError(
                f"PrimitiveObject {self.name!r}: " + choices(self.shape, SHAPES, "shape")
            )
        n = SHAPE_SIZES[self.shape]
        if len(self.size) != n or any(s <= 0 for s in self.size):
            raise ParameterError(
                f"PrimitiveObject {self.name!r}: a {self.shape} needs {n} positive size "
                f"value(s), got {self.size}"
            )
        if not self.static and self.mass <= 0:
            raise ParameterError(
                f"PrimitiveObject {self.name!r}: mass must be > 0, got {self.mass}"
            )
        if len(self.pos) != 3 or len(self.quat) != 4:
            raise ParameterError(f"PrimitiveObject {self.name!r}: pos needs 3 and quat 4 values")
