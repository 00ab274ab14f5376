"""The abstract state machine (ASM) as immutable values (Sec. 3.1 of the paper).

Source line numbers are kept for error messages but never take part in equality, so
``load_asm(write_asm(asm)) == asm`` (:mod:`mp_gym.asm.writer`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from mp_gym.errors import UnknownNameError, choices
from mp_gym.vocabulary import TERMINAL_TYPES, Event, Primitive

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Position:
    """A target of the tool centre point: literal, relative to an environment object, or a
    run-time parameter, each plus an ``offset`` (metres, world frame)."""

    xyz: Vec3 | None = None
    object: str | None = None
    param: str | None = None
    offset: Vec3 = (0.0, 0.0, 0.0)
    line: int = field(default=0, compare=False, repr=False)

    @property
    def reference(self) -> str:
        """``literal``, ``object`` or ``param``."""
        if self.object is not None:
            return "object"
        return "param" if self.param is not None else "literal"


@dataclass(frozen=True)
class EnvItem:
    """An object (free, to be manipulated) or an obstacle (static) the plan believes in.

    ``size`` follows MuJoCo: half-extents for a box, (radius, half-height) for a cylinder,
    (radius,) for a sphere. ``model`` optionally names a library object (``envs/assets/objects``).
    """

    name: str
    role: str  # "object" or "obstacle"
    shape: str
    size: tuple[float, ...]
    position: Vec3
    mass: float | None = None
    approach: Vec3 | None = None
    model: str | None = None
    line: int = field(default=0, compare=False, repr=False)


@dataclass(frozen=True)
class ParameterDecl:
    """A value bound at run time (``--set NAME=x,y,z``)."""

    name: str
    type: str = "position"
    default: Vec3 | None = None
    line: int = field(default=0, compare=False, repr=False)


@dataclass(frozen=True)
class State:
    """One abstract state: a primitive with its parameters, or a terminal state.

    ``params`` maps parameter names (see :data:`mp_gym.vocabulary.PRIMITIVES`) to typed values:
    a tuple of :class:`Position` for a path, a Movement, a Preshape, a unit vector, a float.
    """

    name: str
    type: str
    params: Mapping[str, Any] = field(default_factory=dict)
    line: int = field(default=0, compare=False, repr=False)

    @property
    def terminal(self) -> bool:
        return self.type in TERMINAL_TYPES

    @property
    def primitive(self) -> Primitive | None:
        return None if self.terminal else Primitive(self.type)


@dataclass(frozen=True)
class Transition:
    """Fires at the first control tick at which all of ``events`` hold."""

    origin: str
    destination: str
    events: tuple[Event, ...]
    line: int = field(default=0, compare=False, repr=False)


@dataclass(frozen=True)
class ASM:
    """An abstract state machine. Execution starts at the first state in document order."""

    name: str
    states: tuple[State, ...]
    transitions: tuple[Transition, ...]
    parameters: tuple[ParameterDecl, ...] = ()
    environment: tuple[EnvItem, ...] = ()
    source: str = field(default="<string>", compare=False, repr=False)

    @property
    def initial(self) -> State:
        return self.states[0]

    def state(self, name: str) -> State:
        for state in self.states:
            if state.name == name:
                return state
        raise UnknownNameError(choices(name, [s.name for s in self.states], "state"))

    def transitions_from(self, name: str) -> tuple[Transition, ...]:
        return tuple(t for t in self.transitions if t.origin == name)

    def item(self, name: str) -> EnvItem:
        for item in self.environment:
            if item.name == name:
                return item
        raise UnknownNameError(choices(name, [i.name for i in self.environment], "object"))

    @property
    def objects(self) -> tuple[EnvItem, ...]:
        return tuple(i for i in self.environment if i.role == "object")

    @property
    def obstacles(self) -> tuple[EnvItem, ...]:
        return tuple(i for i in self.environment if i.role == "obstacle")
