"""The faults there are, each a frozen dataclass with its window, and the levels of
``--faults LEVEL`` (see :mod:`mp_gym.faults` for what each fault does and what the ASM sees)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from mp_gym.errors import ParameterError, UnknownNameError, choices

#: The sensor channels a dropout or a stuck sensor acts on (``tactile``: one channel per finger).
CHANNEL_GROUPS = ("wrench", "tactile")


@dataclass(frozen=True, kw_only=True)
class Fault:
    """The window every fault has.

    Attributes:
        start: seconds (simulated) after the trigger at which the fault begins.
        duration: seconds it lasts (``inf``: to the end of the episode).
        when: the trigger: ``"reset"`` (the episode's start) or ``"holding"`` (the first tick at
            which two fingers press at least 1 N).
        announce: also declare a hardware fault on the plant when the fault begins.
    """

    start: float = 0.0
    duration: float = math.inf
    when: str = "reset"
    announce: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.start) and self.start >= 0.0):
            raise ParameterError(f"{type(self).__name__}.start must be >= 0 s, got {self.start}")
        if not (self.duration > 0.0):  # inf allowed, NaN not
            raise ParameterError(
                f"{type(self).__name__}.duration must be > 0 s, got {self.duration}"
            )
        if self.when not in ("reset", "holding"):
            raise ParameterError(choices(self.when, ["reset", "holding"], "fault trigger"))

    def describe(self) -> str:
        return type(self).__name__


def _probability(owner, value: float) -> None:
    if not 0.0 <= value <= 1.0:
        raise ParameterError(f"{type(owner).__name__}.probability must be in [0, 1], got {value}")


def _channels(owner, groups: tuple[str, ...]) -> None:
    for group in groups:
        if group not in CHANNEL_GROUPS:
            raise ParameterError(choices(group, CHANNEL_GROUPS, "sensor channel group"))


@dataclass(frozen=True, kw_only=True)
class SensorNoise(Fault):
    """Zero-mean Gaussian noise added to every reading (on top of the robot's own sensor noise).

    Attributes: force_std (N), torque_std (N m), tactile_std (N per pad; a finger force gets
    ``tactile_std * sqrt(pads)``). Readings of pads and finger forces stay non-negative.
    """

    force_std: float = 0.5
    torque_std: float = 0.02
    tactile_std: float = 0.15

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("force_std", "torque_std", "tactile_std"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ParameterError(f"SensorNoise.{name} must be >= 0, got {value}")

    def describe(self) -> str:
        return (
            f"SensorNoise(force {self.force_std:g} N, torque {self.torque_std:g} N m, "
            f"tactile {self.tactile_std:g} N)"
        )


@dataclass(frozen=True, kw_only=True)
class _IntermittentSensorFault(Fault):
    """A sensor fault that starts on each channel with ``probability`` per tick and lasts
    ``ticks`` control ticks."""

    probability: float = 0.01
    ticks: int = 4
    channels: tuple[str, ...] = CHANNEL_GROUPS

    def __post_init__(self) -> None:
        super().__post_init__()
        _probability(self, self.probability)
        _channels(self, self.channels)

    def describe(self) -> str:
        name = type(self).__name__
        return f"{name}({self.probability:g} per tick, {self.ticks} ticks, {self.channels})"


@dataclass(frozen=True, kw_only=True)
class SensorDropout(_IntermittentSensorFault):
    """Each tick each channel drops out with ``probability`` and then reads zero for ``ticks``
    control ticks."""

    ticks: int = 4


@dataclass(frozen=True, kw_only=True)
class StuckSensor(_IntermittentSensorFault):
    """Each tick each channel sticks with ``probability``: it repeats its reading of that tick
    for ``ticks`` control ticks."""

    ticks: int = 10


@dataclass(frozen=True, kw_only=True)
class LockedJoint(Fault):
    """An arm joint's brake engages. ``joint``: a name or an index into the robot's arm joints;
    ``None`` draws one."""

    joint: str | int | None = None

    def describe(self) -> str:
        return f"LockedJoint({self.joint})"


@dataclass(frozen=True, kw_only=True)
class WeakActuator(Fault):
    """An actuator delivers ``scale`` of its gain, damping and force range. ``actuator``: a name
    or an index into the robot's arm actuators; ``None`` draws one."""

    actuator: str | int | None = None
    scale: float = 0.5

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (math.isfinite(self.scale) and 0.0 <= self.scale <= 1.0):
            raise ParameterError(f"WeakActuator.scale must be in [0, 1], got {self.scale}")

    def describe(self) -> str:
        return f"WeakActuator({self.actuator} at {self.scale:.0%})"


@dataclass(frozen=True, kw_only=True)
class DeadActuator(Fault):
    """An actuator is switched off. ``actuator`` as for :class:`WeakActuator`; announced by
    default (the drive reports it), so the primitive ends with ``hardware_failure``."""

    actuator: str | int | None = None
    announce: bool = True

    def describe(self) -> str:
        return f"DeadActuator({self.actuator})"


@dataclass(frozen=True, kw_only=True)
class SlippingGrip(Fault):
    """The finger pads' friction is multiplied by ``friction_scale``: a held object slips out."""

    friction_scale: float = 0.1

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (math.isfinite(self.friction_scale) and 0.0 <= self.friction_scale <= 1.0):
            raise ParameterError(
                f"SlippingGrip.friction_scale must be in [0, 1], got {self.friction_scale}"
            )

    def describe(self) -> str:
        return f"SlippingGrip(friction x{self.friction_scale:g})"


DIVERGENCES = ("qvel", "qpos", "ctrl", "gain")


@dataclass(frozen=True, kw_only=True)
class Divergence(Fault):
    """The simulation diverges when the fault starts.

    ``kind``: ``"qvel"`` (every velocity set to 1e12: MuJoCo warns BADQVEL and resets the
    data), ``"qpos"`` (a joint position set to NaN: BADQPOS), ``"ctrl"`` (every command NaN:
    BADCTRL), ``"gain"`` (the arm's position servos turned into unlimited negative springs:
    BADQACC). Each is detected by the plant as a hardware fault.
    """

    kind: str = "qvel"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.kind not in DIVERGENCES:
            raise ParameterError(choices(self.kind, DIVERGENCES, "divergence"))

    def describe(self) -> str:
        return f"Divergence({self.kind})"


def _easy() -> tuple[Fault, ...]:
    return (
        SensorNoise(force_std=0.2, torque_std=0.01, tactile_std=0.05),
        SensorDropout(probability=0.002, ticks=2),
        StuckSensor(probability=0.002, ticks=5),
    )


#: The levels of ``--faults LEVEL`` (see the table of :mod:`mp_gym.faults`).
LEVELS: dict[str, tuple[Fault, ...]] = {
    "none": (),
    "easy": _easy(),
    "medium": (
        SensorNoise(force_std=0.5, torque_std=0.02, tactile_std=0.15),
        SensorDropout(probability=0.01, ticks=4),
        StuckSensor(probability=0.01, ticks=10),
        WeakActuator(scale=0.6),
    ),
    "hard": (
        SensorNoise(force_std=1.0, torque_std=0.05, tactile_std=0.3),
        SensorDropout(probability=0.03, ticks=6),
        StuckSensor(probability=0.03, ticks=20),
        WeakActuator(scale=0.3),
        SlippingGrip(friction_scale=0.5),
    ),
    "diverge": (Divergence(kind="qvel", start=1.0),),
}


def resolve_faults(faults) -> tuple[Fault, ...]:
    """``faults`` as a tuple of :class:`Fault`: a level name, one fault, or a sequence."""
    if faults is None:
        return ()
    if isinstance(faults, str):
        if faults not in LEVELS:
            raise UnknownNameError(choices(faults, list(LEVELS), "fault level"))
        return LEVELS[faults]
    if isinstance(faults, Fault):
        return (faults,)
    resolved = tuple(faults)
    for fault in resolved:
        if not isinstance(fault, Fault):
            raise ParameterError(f"not a fault: {fault!r}; use the classes of mp_gym.faults")
    return resolved
