"""What both embodiments' factories share: the table from abstract primitive to controller
builder, the conditions of the abstract events, and the default time budgets.

A factory is built with its robot (the deployment dependency, through the constructor); the
primitive parameters arrive per state. Without a robot it can still translate, which is how
``mp-gym check --embodiment`` and the action masks ask what it supports.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from functools import cached_property
from types import MappingProxyType

from mp_gym.controllers.detector import GraspDetector
from mp_gym.controllers.motion import Obstacle
from mp_gym.errors import TranslationError
from mp_gym.execution import Condition, Controller
from mp_gym.translation import (
    BoundState,
    hardware_failure_condition,
    success_condition,
    timeout_condition,
)
from mp_gym.vocabulary import Event, Preshape, Primitive

#: Default time budgets (s) per primitive when a state gives none.
DEFAULT_TIMEOUTS = {
    Primitive.MOVE: 12.0,
    Primitive.TRANSPORT: 12.0,
    Primitive.PUSH: 12.0,
    Primitive.PLACE: 10.0,
    Primitive.SLIDE: 15.0,
    Primitive.GRASP: 10.0,
    Primitive.RELEASE: 6.0,
}

Builder = Callable[[BoundState], Controller]


class BaseFactory:
    """A factory as a table (the paper's Table 3 / Table 5).

    Subclasses set ``embodiment``, ``sides`` (fingers on each side of the opposition, for the
    grasp detector), ``requires`` (capabilities a primitive needs) and fill the table in
    :meth:`_build_table`.
    """

    embodiment = ""
    sides: tuple[tuple[str, ...], ...] = ()
    #: primitive -> capability the robot must have for it (checked at translation).
    requires: Mapping[Primitive, str] = MappingProxyType({})
    capabilities: frozenset[str] = frozenset()
    #: keyword options the factory takes (``factory_options`` of a session, env kwargs).
    OPTIONS: tuple[str, ...] = ()

    def __init__(self, robot=None) -> None:
        self.robot = robot
        self._detector: GraspDetector | None = None

    # -- the table -------------------------------------------------------------------------------

    @cached_property
    def table(self) -> Mapping[Primitive, tuple[str, Builder]]:
        """Primitive -> (controller name, builder), built once, on first use: after a subclass's
        ``__init__`` has set its options. The builders read ``self.robot`` when called."""
        return MappingProxyType(self._build_table())

    def _build_table(self) -> dict[Primitive, tuple[str, Builder]]:
        raise NotImplementedError

    def supported(self) -> frozenset[Primitive]:
        return frozenset(
            p for p in self.table if self.requires.get(p, "") in self.capabilities | {""}
        )

    def controller(self, state: BoundState) -> tuple[str, Callable[[], Controller]]:
        table = self.table
        if state.primitive not in table:
            raise TranslationError(
                f"state '{state.name}': {self.embodiment} has no controller for "
                f"'{state.primitive}'",
                state=state.name,
                primitive=state.primitive.value,
                missing=f"primitive {state.primitive}",
            )
        needed = self.requires.get(state.primitive)
        if needed and needed not in self.capabilities:
            raise TranslationError(
                f"state '{state.name}': '{state.primitive}' needs the capability '{needed}', "
                f"which {self.embodiment} lacks",
                state=state.name,
                primitive=state.primitive.value,
                missing=needed,
            )
        name, build = table[state.primitive]

        def builder() -> Controller:
            if self.robot is None:
                raise TranslationError(
                    f"{self.embodiment}: the factory was built without a "
                    "robot; it can translate but not execute"
                )
            return build(state)

        return f"{self.embodiment}.{name}", builder

    # -- events ----------------------------------------------------------------------------------

    @property
    def detector(self) -> GraspDetector:
        if self._detector is None:
            self._detector = GraspDetector(self.robot, self.sides)
        return self._detector

    def conditions(self, event: Event, state: BoundState) -> tuple[Condition, ...]:
        if event is Event.SUCCESS:
            return (success_condition,)
        if event is Event.GRASP_STABLE:
            return (lambda context: self.detector.stable(),)
        if event is Event.GRASP_LOST:
            if state.primitive is Primitive.GRASP:
                # in a grasp state: once the grasp has finished without a stable grasp (never
                # while the hand is still closing, and never before it has closed)
                return (lambda context: _finished(context) and not self.detector.stable(),)
            return (lambda context: self.detector.lost(),)
        if event is Event.TIMEOUT:
            return (timeout_condition,)
        return (hardware_failure_condition,)

    def default_timeout(self, state: BoundState) -> float:
        return DEFAULT_TIMEOUTS[state.primitive]


def _finished(context) -> bool:
    controller = context.controller
    return controller is not None and (controller.completed or bool(controller.fault))


def obstacles_of(state: BoundState) -> tuple[Obstacle, ...]:
    """The environment's obstacles as boxes for the transport's repulsive field."""
    boxes = []
    for item in state.environment:
        if item.role != "obstacle":
            continue
        if item.shape == "box":
            half = item.size
        elif item.shape == "cylinder":
            half = (item.size[0], item.size[0], item.size[1])
        else:
            half = (item.size[0],) * 3
        boxes.append(Obstacle(item.position, tuple(half)))
    return tuple(boxes)


# -- builders shared by the tables: abstract parameters -> controller arguments ------------------


def motion_kwargs(state: BoundState) -> dict:
    """Keyword arguments every motion controller takes, from a state's abstract parameters."""
    p = state.params
    approach = p.get("approach")
    if approach is None and state.target_object is not None:
        approach = state.target_object.approach
    return {
        "approach": approach,
        "yaw": p.get("yaw"),
        "max_speed": p.get("max_speed"),
        "force_threshold": p.get("force_threshold"),
    }


def build_transport(robot, state: BoundState, kind: str, push_shape: Preshape | None = None):
    """The transport controller (Eq. 3); a push first takes the embodiment's pushing shape."""
    from mp_gym.controllers.motion import Transport

    p = state.params
    pushing = state.primitive is Primitive.PUSH and push_shape is not None
    return Transport(
        robot,
        p["path"],
        p["movement"],
        obstacles=obstacles_of(state),
        hand_shape=push_shape if pushing else p.get("hand_shape"),
        hand_first=pushing,
        kind=kind,
        **motion_kwargs(state),
    )


def build_place(robot, state: BoundState):
    from mp_gym.controllers.motion import Place

    p = state.params
    return Place(robot, p["path"], p["movement"], **motion_kwargs(state))


def build_release(robot, state: BoundState):
    from mp_gym.controllers.motion import Release

    p = state.params
    kwargs = {k: p[k] for k in ("retreat", "force_threshold") if k in p}
    return Release(robot, **kwargs)


def build_slide(robot, state: BoundState):
    from mp_gym.controllers.motion import Slide

    p = state.params
    kwargs = {k: p[k] for k in ("force_min", "force_max", "max_speed") if k in p}
    return Slide(robot, p["path"][-1], **kwargs)


def grasp_kwargs(state: BoundState, default_preshape: Preshape) -> dict:
    """Keyword arguments every grasp controller takes; the embodiment's own preshape where the
    state names none."""
    p = state.params
    shape = p.get("hand_shape")
    return {
        "preshape": shape if shape is not None else default_preshape,
        "pregrasp_size": p.get("pregrasp_size"),
        "grip_force": p.get("grip_force"),
    }
