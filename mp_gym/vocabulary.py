"""The abstract vocabulary of the paper: primitives, events, motion types, preshapes.

Table 1 of the paper lists the abstract primitives with their required and optional parameters,
Table 2 the abstract events. Each primitive's parameters are declared exactly once, as one
:class:`ParamSpec` tuple in :data:`PRIMITIVES`; the ASM reader's checks, the ASM schema, the
documentation and the Gymnasium action space all derive from that declaration.

Nothing here knows about MuJoCo or any embodiment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from types import MappingProxyType

from mp_gym.errors import ParameterError, choices

#: The smallest contact force (N) a primitive may be asked to stop at or keep. Below it the
#: sensors' noise and the arm's own accelerations read as contact: a place at 0.5 N "succeeded"
#: in free air, 30 cm above the table, on 6 of 6 seeds, and a free descent reads up to 0.72 N
#: on Tombatossals' wrist (10 seeds); Melfa's proprioceptive estimate stays within 0.5 N. The
#: floor is about twice the largest of these, and the same for every embodiment, so that a plan
#: means one thing everywhere.
CONTACT_FORCE_FLOOR = 1.5


class Primitive(StrEnum):
    """The seven abstract manipulation primitives (Table 1; slide from Tables 3, 5 and Sec. 4.5)."""

    MOVE = "move"
    TRANSPORT = "transport"
    PLACE = "place"
    PUSH = "push"
    SLIDE = "slide"
    GRASP = "grasp"
    RELEASE = "release"


class Event(StrEnum):
    """The five abstract events (Table 2)."""

    SUCCESS = "success"
    GRASP_STABLE = "grasp_stable"
    GRASP_LOST = "grasp_lost"
    TIMEOUT = "timeout"
    HARDWARE_FAILURE = "hardware_failure"


class Movement(StrEnum):
    """Motion types (Sec. 3): any path, Cartesian straight line, rotations held."""

    FREE = "free"
    GUARDED = "guarded"
    CONSTRAINED = "constrained"


class Preshape(StrEnum):
    """Hand shapes; an embodiment maps each to its closest grasp (optional parameters are hints)."""

    OPEN = "open"
    PARALLEL = "parallel"
    CYLINDRICAL = "cylindrical"
    SPHERICAL = "spherical"
    HOOK = "hook"


#: Other names for preshapes, as the paper writes them (Fig. 2: ``pinch_grasp_preshape``).
PRESHAPE_ALIASES = MappingProxyType(
    {
        "pinch": Preshape.PARALLEL,
        "pinch_grasp": Preshape.PARALLEL,
        "pinch_grasp_preshape": Preshape.PARALLEL,
        "power": Preshape.CYLINDRICAL,
    }
)

#: Primitive shapes an ASM's ``<environment>`` and a world may hold -> how many ``size`` values
#: each takes (box: half x, y, z; cylinder: radius, half height; sphere: radius).
SHAPE_SIZES = MappingProxyType({"box": 3, "cylinder": 2, "sphere": 1})
SHAPES = tuple(SHAPE_SIZES)

#: Terminal state types of an ASM, reported to the level above (Sec. 3.1).
TERMINAL_TYPES = ("success", "failure")
#: Every valid value of a state's ``type``.
STATE_TYPES = tuple(p.value for p in Primitive) + TERMINAL_TYPES


def parse_preshape(name: str) -> Preshape:
    """The preshape called ``name`` (aliases accepted)."""
    if name in PRESHAPE_ALIASES:
        return PRESHAPE_ALIASES[name]
    try:
        return Preshape(name)
    except ValueError:
        valid = [p.value for p in Preshape] + list(PRESHAPE_ALIASES)
        raise ParameterError(choices(name, valid, "preshape")) from None


def parse_movement(name: str) -> Movement:
    """The motion type called ``name``."""
    try:
        return Movement(name)
    except ValueError:
        raise ParameterError(choices(name, [m.value for m in Movement], "movement")) from None


class Kind(StrEnum):
    """How a parameter is written and what it holds."""

    PATH = "path"  # one or more waypoints (positions of the tool centre point)
    POSITION = "position"  # one position
    MOVEMENT = "movement"  # a Movement
    PRESHAPE = "preshape"  # a Preshape
    VECTOR = "vector"  # a unit 3-vector (approach direction)
    SCALAR = "scalar"  # a finite float within [low, high]


@dataclass(frozen=True)
class ParamSpec:
    """One parameter of a primitive, as the ASM element ``<name>`` and the action space see it.

    Attributes:
        name: element name inside ``<state>`` and key in the parameter mapping.
        kind: how it is written and what it holds.
        required: Table 1's required parameters must be given; optional ones are hints.
        unit: SI unit of a scalar (``m``, ``N``, ``s``, ``deg``).
        low / high: closed range of a scalar.
        doc: one line for the docs and the action-space table.
        low_reason: why ``low`` is where it is, said when a value falls below it.
    """

    name: str
    kind: Kind
    required: bool = False
    unit: str = ""
    low: float = -math.inf
    high: float = math.inf
    doc: str = ""
    low_reason: str = ""


_FLOOR_REASON = (
    "the contact-force floor: below it the sensors' noise and the arm's own accelerations "
    "read as contact"
)


def _timeout() -> ParamSpec:
    return ParamSpec(
        "timeout",
        Kind.SCALAR,
        unit="s",
        low=0.01,
        high=600.0,
        doc="time budget of the state; the timeout event fires when it is spent",
    )


def _motion(doc: str) -> tuple[ParamSpec, ...]:
    return (
        ParamSpec("path", Kind.PATH, required=True, doc=doc),
        ParamSpec(
            "movement",
            Kind.MOVEMENT,
            required=True,
            doc="free (any path), guarded (Cartesian line), constrained (rotations held)",
        ),
        ParamSpec(
            "approach", Kind.VECTOR, doc="unit vector the hand points along (default -z: top-down)"
        ),
        ParamSpec(
            "yaw",
            Kind.SCALAR,
            unit="deg",
            low=-180.0,
            high=180.0,
            doc="rotation of the hand about its approach axis",
        ),
        ParamSpec(
            "max_speed",
            Kind.SCALAR,
            unit="m/s",
            low=0.005,
            high=1.0,
            doc="Cartesian speed limit of the tool centre point",
        ),
        ParamSpec(
            "force_threshold",
            Kind.SCALAR,
            unit="N",
            low=CONTACT_FORCE_FLOOR,
            high=500.0,
            doc="stop when the wrist force exceeds it (Eq. 3 / Eq. 4)",
            low_reason=_FLOOR_REASON,
        ),
        _timeout(),
    )


@dataclass(frozen=True)
class PrimitiveSpec:
    """A primitive and its parameters (the one declaration)."""

    primitive: Primitive
    doc: str
    params: tuple[ParamSpec, ...]
    #: the hand the primitive is for (Table 1's "without / with object"): True, holding an
    #: object; False, empty
    holding: bool

    def param(self, name: str) -> ParamSpec:
        """The parameter called ``name``; a :class:`ParameterError` lists the valid ones."""
        for spec in self.params:
            if spec.name == name:
                return spec
        valid = [p.name for p in self.params]
        owners = [p.value for p, s in PRIMITIVES.items() if any(q.name == name for q in s.params)]
        if owners:
            raise ParameterError(
                f"'{name}' is a parameter of {_and(owners)}; {self.primitive} takes "
                + ", ".join(valid)
            )
        raise ParameterError(choices(name, valid, f"parameter of '{self.primitive}'"))

    @property
    def required(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params if p.required)


def _and(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def check_state_params(primitive: Primitive, params) -> None:
    """What no single parameter's range can say: a slide's force band must not be inverted."""
    low, high = params.get("force_min"), params.get("force_max")
    if primitive is Primitive.SLIDE and low is not None and high is not None and low > high:
        raise ParameterError(
            f"force_min {low:g} N is above force_max {high:g} N: the band the slide keeps the "
            "normal force in needs force_min <= force_max"
        )


_MOVE_HAND = ParamSpec(
    "hand_shape", Kind.PRESHAPE, doc="hand shape held during the motion (Fig. 2)"
)

#: Table 1 of the paper, completed from Sec. 4 (see shared/paper/NOTES.md).
PRIMITIVES: MappingProxyType[Primitive, PrimitiveSpec] = MappingProxyType(
    {
        Primitive.MOVE: PrimitiveSpec(
            Primitive.MOVE,
            "move the hand without an object",
            (*_motion("target waypoint(s) of the tool centre point"), _MOVE_HAND),
            holding=False,
        ),
        Primitive.TRANSPORT: PrimitiveSpec(
            Primitive.TRANSPORT,
            "move the hand with a grasped object; obstacles of the environment are avoided",
            _motion("target waypoint(s) of the held object's grasp"),
            holding=True,
        ),
        Primitive.PLACE: PrimitiveSpec(
            Primitive.PLACE,
            "put the held object down until contact (Eq. 4)",
            _motion(
                "where to put the object down: its height is where the support is expected (the "
                "descent starts above it and slows to its constant speed 4 cm above that height)"
            ),
            holding=True,
        ),
        Primitive.PUSH: PrimitiveSpec(
            Primitive.PUSH,
            "push an object along the path with the closed hand",
            _motion("waypoint(s) of the pushing hand"),
            holding=False,
        ),
        Primitive.SLIDE: PrimitiveSpec(
            Primitive.SLIDE,
            "press an object from the top and slide it on its support (Eq. 6)",
            (
                ParamSpec("path", Kind.PATH, required=True, doc="target position of the slide"),
                ParamSpec(
                    "force_min",
                    Kind.SCALAR,
                    unit="N",
                    low=CONTACT_FORCE_FLOOR,
                    high=200.0,
                    doc="lower bound of the normal force F_min",
                    low_reason=_FLOOR_REASON,
                ),
                ParamSpec(
                    "force_max",
                    Kind.SCALAR,
                    unit="N",
                    low=CONTACT_FORCE_FLOOR,
                    high=300.0,
                    doc="upper bound of the normal force F_max (at least force_min)",
                    low_reason=_FLOOR_REASON,
                ),
                ParamSpec(
                    "max_speed",
                    Kind.SCALAR,
                    unit="m/s",
                    low=0.005,
                    high=1.0,
                    doc="Cartesian speed limit while sliding",
                ),
                _timeout(),
            ),
            holding=False,
        ),
        Primitive.GRASP: PrimitiveSpec(
            Primitive.GRASP,
            "grasp the object the hand faces (Sec. 4.1)",
            (
                ParamSpec("hand_shape", Kind.PRESHAPE, doc="preshape / grasp type"),
                ParamSpec(
                    "pregrasp_size",
                    Kind.SCALAR,
                    unit="m",
                    low=0.0,
                    high=0.25,
                    doc="expected object width for the pregrasp opening",
                ),
                ParamSpec(
                    "grip_force",
                    Kind.SCALAR,
                    unit="N",
                    low=0.5,
                    high=200.0,
                    doc="grip force after force adaptation",
                ),
                _timeout(),
            ),
            holding=False,
        ),
        Primitive.RELEASE: PrimitiveSpec(
            Primitive.RELEASE,
            "open the hand slowly and back off (Eq. 5)",
            (
                ParamSpec(
                    "retreat",
                    Kind.SCALAR,
                    unit="m",
                    low=0.0,
                    high=0.3,
                    doc="hand position after release: distance backed off along -approach",
                ),
                ParamSpec(
                    "force_threshold",
                    Kind.SCALAR,
                    unit="N",
                    low=CONTACT_FORCE_FLOOR,
                    high=500.0,
                    doc="back off while the opening fingers push harder than this",
                    low_reason=_FLOOR_REASON,
                ),
                _timeout(),
            ),
            holding=True,
        ),
    }
)

#: Primitives that move the arm along a path.
MOTION_PRIMITIVES = frozenset(
    p for p, spec in PRIMITIVES.items() if any(s.kind is Kind.PATH for s in spec.params)
)


def primitive_spec(name: str) -> PrimitiveSpec:
    """The declaration of the primitive called ``name``."""
    try:
        return PRIMITIVES[Primitive(name)]
    except ValueError:
        raise ParameterError(choices(name, [p.value for p in Primitive], "primitive")) from None


def check_scalar(spec: ParamSpec, value: float) -> float:
    """``value`` as a float inside the declared range, else a :class:`ParameterError`."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{spec.name}: expected a number in {spec.unit or 'units'}, got {value!r}"
        ) from None
    if math.isfinite(number) and number < spec.low and spec.low_reason:
        raise ParameterError(
            f"{spec.name}: {value!r} {spec.unit} is below {spec.low:g} {spec.unit}, "
            f"{spec.low_reason}"
        )
    if not math.isfinite(number) or not spec.low <= number <= spec.high:
        raise ParameterError(
            f"{spec.name}: {value!r} is outside [{spec.low:g}, {spec.high:g}] {spec.unit}".rstrip()
        )
    return number


def check_vector(spec: ParamSpec, value) -> tuple[float, float, float]:
    """``value`` as a unit 3-vector (normalised), else a :class:`ParameterError`."""
    try:
        xyz = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise ParameterError(f"{spec.name}: expected 3 numbers, got {value!r}") from None
    norm = math.sqrt(sum(v * v for v in xyz)) if len(xyz) == 3 else 0.0
    if len(xyz) != 3 or not all(math.isfinite(v) for v in xyz) or norm < 1e-6:
        raise ParameterError(
            f"{spec.name}: expected a non-zero direction of 3 finite numbers, got {value!r}"
        )
    return (xyz[0] / norm, xyz[1] / norm, xyz[2] / norm)


def event_names() -> tuple[str, ...]:
    return tuple(e.value for e in Event)
