"""Fault injection: sensors that lie, joints that lock, actuators that weaken or die, grips that
slip, simulations that diverge.

A :class:`FaultInjector` hooks into a robot and its plant (``RobotPlant.on_step``, called after
every control tick) and is what :class:`FaultInjection` (a Gymnasium wrapper), ``run_asm(...,
faults=...)`` and ``mp-gym run --faults LEVEL`` use. Its random draws come from the env's
``faults`` stream (or one spawned from the run's robot stream), so a seed gives the same faults
again; the extra noise a :class:`SensorNoise` fault adds to a reading comes from a ``noise.faults``
stream of its own (:mod:`mp_gym.seeding`), so reading a sensor never shifts the faults' draws.

=====================  ==========================================  ================================
fault                  what it does                                what the ASM sees
=====================  ==========================================  ================================
:class:`SensorNoise`   extra Gaussian noise on the wrist wrench,   spurious contact stops, late or
                       the tactile pads and the finger forces      early grasp events
:class:`SensorDropout` a channel reads zero for ``ticks`` ticks    ``grasp_lost`` (the detector
                       (each tick it drops with ``probability``)   debounces 30 ms), missed stops
:class:`StuckSensor`   a channel repeats one reading for ``ticks`` stale forces: late stops,
                       ticks                                       ``grasp_lost`` / ``timeout``
:class:`LockedJoint`   an arm joint's brake engages (a friction    the motion stalls: a
                       loss far above its actuator's force)        ``hardware_failure`` or
                                                                   ``timeout``
:class:`WeakActuator`  an actuator's gain, damping and force       slow, sagging motion:
                       range scaled down                           ``timeout``, a stall
:class:`DeadActuator`  an actuator switched off (its group in      ``hardware_failure`` (the drive
                       ``model.opt.disableactuator``)              reports it: ``announce``)
:class:`SlippingGrip`  the finger pads' friction scaled down       ``grasp_lost``
:class:`Divergence`    the simulation blows up: a huge velocity,   ``hardware_failure`` naming
                       a NaN position or command, a negative gain  MuJoCo's warning (BADQVEL, ...)
=====================  ==========================================  ================================

Channels are ``wrench`` and one ``tactile`` channel per finger (its pad readings and its finger
force together). The injector changes what the controllers, the grasp detector and the
observations read (``robot.sensors.wrench / tactile_raw / tactile``, ``robot.hand.finger_forces /
in_contact``); the hand's own servo loop keeps its true readings, as real hardware does.

Every fault has a window: it starts ``start`` seconds (simulated) after the episode starts, or
after the hand first holds something (``when="holding"``: two fingers pressing 1 N or more), and
lasts ``duration`` seconds (for good by default). The model is restored when a fault ends, at
every reset and on close, so nothing of a fault survives it. ``announce=True`` also declares a
hardware fault on the plant when the fault starts (a drive that reports its own failure).

Levels, in the spirit of the real-world RL suite's easy / medium / hard (Dulac-Arnold et al.):

==========  ================================================================================
``none``    nothing
``easy``    sensor noise (0.2 N, 0.01 Nm, 0.05 N per pad); 0.2 % dropout (2 ticks) and 0.2 %
            stuck (5 ticks) per channel and tick
``medium``  noise (0.5 N, 0.02 Nm, 0.15 N); 1 % dropout (4 ticks); 1 % stuck (10 ticks); one arm
            actuator at 60 %
``hard``    noise (1 N, 0.05 Nm, 0.3 N); 3 % dropout (6 ticks); 3 % stuck (20 ticks); one arm
            actuator at 30 %; the pads' friction at half
``diverge`` the velocities blow up 1 s into the run (to check that tooling survives a
            ``hardware_failure``)
==========  ================================================================================
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import gymnasium as gym
import mujoco
import numpy as np

from mp_gym.errors import ParameterError, UnknownNameError, choices
from mp_gym.seeding import stream

__all__ = [
    "LEVELS",
    "DeadActuator",
    "Divergence",
    "Fault",
    "FaultInjection",
    "FaultInjector",
    "LockedJoint",
    "SensorDropout",
    "SensorNoise",
    "SlippingGrip",
    "StuckSensor",
    "WeakActuator",
    "resolve_faults",
]

CHANNEL_GROUPS = ("wrench", "tactile")
#: Friction loss (N m) of a locked joint's brake: far above every arm actuator's force range.
BRAKE_TORQUE = 1e4
#: The actuator group a dead actuator is moved to (disabled through ``opt.disableactuator``).
DEAD_GROUP = 30
#: Force (N) on a finger that counts as holding, for ``when="holding"``.
HOLDING_FORCE = 1.0


# -- the faults -----------------------------------------------------------------------------------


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
class SensorDropout(Fault):
    """Each tick each channel drops out with ``probability`` and then reads zero for ``ticks``
    control ticks."""

    probability: float = 0.01
    ticks: int = 4
    channels: tuple[str, ...] = CHANNEL_GROUPS

    def __post_init__(self) -> None:
        super().__post_init__()
        _probability(self, self.probability)
        _channels(self, self.channels)

    def describe(self) -> str:
        return f"SensorDropout({self.probability:g} per tick, {self.ticks} ticks, {self.channels})"


@dataclass(frozen=True, kw_only=True)
class StuckSensor(Fault):
    """Each tick each channel sticks with ``probability``: it repeats its reading of that tick
    for ``ticks`` control ticks."""

    probability: float = 0.01
    ticks: int = 10
    channels: tuple[str, ...] = CHANNEL_GROUPS

    def __post_init__(self) -> None:
        super().__post_init__()
        _probability(self, self.probability)
        _channels(self, self.channels)

    def describe(self) -> str:
        return f"StuckSensor({self.probability:g} per tick, {self.ticks} ticks, {self.channels})"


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


#: The levels of ``--faults LEVEL`` (see the module's table).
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


# -- the injector ---------------------------------------------------------------------------------


@dataclass
class _Channel:
    mode: str | None = None  # None, "drop" or "stuck"
    left: int = 0
    stuck: dict = field(default_factory=dict)  # reading name -> the value it is stuck at


def _index(names: Sequence[str], value: str | int, what: str) -> int:
    if isinstance(value, str):
        if value not in names:
            raise UnknownNameError(choices(value, list(names), what))
        return list(names).index(value)
    index = int(value)
    if not 0 <= index < len(names):
        raise ParameterError(f"{what} index {index} out of range 0..{len(names) - 1}")
    return index


class FaultInjector:
    """Injects ``faults`` into one robot and plant between :meth:`install` and
    :meth:`uninstall` (see the module's docstring for what each fault does).

    Args:
        faults: a level name (``"easy"``, ...), a fault or a sequence of faults.
    """

    def __init__(self, faults=()) -> None:
        self.faults = resolve_faults(faults)
        self.robot = None
        self.plant = None
        self.rng: np.random.Generator | None = None
        self.noise_rng: np.random.Generator | None = None
        self._resolved: list[Fault] = []
        self._active: list[bool] = []
        self._saved: dict[tuple[str, int], object] = {}
        self._channels: dict[str, _Channel] = {}
        self._previous_on_step = None
        self._t0 = 0.0
        self._held_at: float | None = None
        self.log: list[tuple[float, str, str]] = []  # (time, "start" / "end", description)

    # -- life cycle ------------------------------------------------------------------------------

    @property
    def installed(self) -> bool:
        return self.robot is not None

    def install(
        self, robot, plant, rng: np.random.Generator, noise_rng: np.random.Generator | None = None
    ) -> None:
        """Start injecting into ``robot`` / ``plant``: ``rng`` draws every random choice (which
        joint, which tick drops), ``noise_rng`` the extra noise of a reading (default: the
        ``noise.faults`` stream of a seed drawn from ``rng`` once the choices are made)."""
        if self.installed:
            self.uninstall()
        self.robot, self.plant, self.rng = robot, plant, rng
        spec = robot.spec
        self._t0 = plant.time
        self._held_at = None
        self.log = []
        self._channels = {"wrench": _Channel()} | {f.name: _Channel() for f in spec.fingers}
        try:
            self._resolved = [self._resolve(f) for f in self.faults]
        except Exception:  # e.g. an unknown joint name: nothing was changed yet
            self.robot = self.plant = None
            raise
        if noise_rng is None:
            noise_rng = stream(int(rng.integers(2**63)), "noise.faults")
        self.noise_rng = noise_rng
        self._active = [False] * len(self._resolved)
        if any(isinstance(f, SensorNoise | SensorDropout | StuckSensor) for f in self._resolved):
            self._patch_sensors()
        self._previous_on_step = plant.on_step
        plant.on_step = self.on_step
        self._update(0.0)  # faults that start at once act from the first tick

    def uninstall(self) -> None:
        """Stop injecting and restore the model and the sensor interfaces as they were."""
        if not self.installed:
            return
        self._restore_model()
        for owner, names in (
            (self.robot.sensors, ("wrench", "tactile_raw")),
            (self.robot.hand, ("finger_forces", "in_contact")),
        ):
            for name in names:
                owner.__dict__.pop(name, None)
        if self.plant.on_step == self.on_step:
            self.plant.on_step = self._previous_on_step
        self.robot = self.plant = None

    def __getstate__(self):  # a pickled injector is not installed (the robot is rebuilt)
        return {"faults": self.faults}

    def __setstate__(self, state) -> None:
        self.__init__(state["faults"])

    # -- what is active --------------------------------------------------------------------------

    def active(self) -> list[str]:
        """Descriptions of the faults acting now."""
        return [f.describe() for f, on in zip(self._resolved, self._active, strict=True) if on]

    def describe(self) -> list[str]:
        """Descriptions of every fault of this episode (random choices resolved)."""
        return [f.describe() for f in self._resolved]

    def _resolve(self, fault: Fault) -> Fault:
        spec = self.robot.spec
        if isinstance(fault, LockedJoint):
            joint = fault.joint
            if joint is None:
                joint = int(self.rng.integers(len(spec.arm_joints)))
            return replace(fault, joint=spec.arm_joints[_index(spec.arm_joints, joint, "joint")])
        if isinstance(fault, WeakActuator | DeadActuator):
            actuator = fault.actuator
            if actuator is None:
                actuator = int(self.rng.integers(len(spec.arm_actuators)))
            names = self._actuator_names()
            return replace(fault, actuator=names[_index(names, actuator, "actuator")])
        return fault

    def _actuator_names(self) -> tuple[str, ...]:
        spec = self.robot.spec
        extra = tuple(dict.fromkeys(f.actuator for f in spec.fingers))
        return tuple(spec.arm_actuators) + tuple(a for a in extra if a not in spec.arm_actuators)

    # -- the tick --------------------------------------------------------------------------------

    def on_step(self, plant) -> None:
        """The plant's hook: after every control tick, start and end faults, draw dropouts."""
        t = plant.time - self._t0
        if self._held_at is None and self._holding():
            self._held_at = t
        self._update(t)
        self._tick_channels()
        if self._previous_on_step is not None:
            self._previous_on_step(plant)

    def _holding(self) -> bool:
        hand = self.robot.hand
        finger_forces = type(hand).finger_forces  # the true readings
        forces = finger_forces(hand)
        return sum(force >= HOLDING_FORCE for force in forces.values()) >= 2

    def _window(self, fault: Fault, t: float) -> bool:
        origin = 0.0 if fault.when == "reset" else self._held_at
        if origin is None:
            return False
        return fault.start <= t - origin < fault.start + fault.duration

    def _update(self, t: float) -> None:
        for i, fault in enumerate(self._resolved):
            on = self._window(fault, t)
            if on == self._active[i]:
                continue
            self._active[i] = on
            self.log.append((round(t, 6), "start" if on else "end", fault.describe()))
            if on:
                self._begin(fault)
                if fault.announce:
                    self.plant.inject_fault(f"injected fault: {fault.describe()}")
            else:
                self._end(fault)

    # -- model changes ---------------------------------------------------------------------------

    def _save(self, array_name: str, index: int) -> np.ndarray:
        """The model array ``array_name`` (its original row ``index`` saved once for restore)."""
        model = self.robot.model
        array = getattr(model, array_name)
        key = (array_name, index)
        if key not in self._saved:
            self._saved[key] = np.copy(array[index])
        return array

    def _restore(self, array_name: str, index: int) -> None:
        value = self._saved.pop((array_name, index), None)
        if value is not None:
            getattr(self.robot.model, array_name)[index] = value

    def _restore_model(self) -> None:
        for array_name, index in list(self._saved):
            if array_name == "opt.disableactuator":
                self.robot.model.opt.disableactuator = int(self._saved.pop((array_name, index)))
            else:
                self._restore(array_name, index)

    def _actuator_id(self, name: str) -> int:
        return mujoco.mj_name2id(self.robot.model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)

    def _pad_geoms(self) -> list[int]:
        """Geoms that collide on the fingers' bodies and their children (the pads)."""
        model = self.robot.model
        roots = set()
        for finger in self.robot.spec.fingers:
            for joint in finger.joints:
                jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
                roots.add(int(model.jnt_bodyid[jid]))
        bodies = set()
        for body in range(model.nbody):
            b = body
            while b > 0 and b not in roots:
                b = int(model.body_parentid[b])
            if b in roots:
                bodies.add(body)
        return [
            g
            for g in range(model.ngeom)
            if int(model.geom_bodyid[g]) in bodies
            and (model.geom_contype[g] or model.geom_conaffinity[g])
        ]

    def _begin(self, fault: Fault) -> None:
        model, data = self.robot.model, self.robot.data
        if isinstance(fault, LockedJoint):
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, fault.joint)
            dof = int(model.jnt_dofadr[jid])
            self._save("dof_frictionloss", dof)[dof] = BRAKE_TORQUE
        elif isinstance(fault, WeakActuator):
            a = self._actuator_id(fault.actuator)
            self._save("actuator_gainprm", a)[a, :3] *= fault.scale
            self._save("actuator_biasprm", a)[a, 1:3] *= fault.scale
            self._save("actuator_forcerange", a)[a] *= fault.scale
        elif isinstance(fault, DeadActuator):
            a = self._actuator_id(fault.actuator)
            if ("opt.disableactuator", 0) not in self._saved:
                self._saved[("opt.disableactuator", 0)] = int(model.opt.disableactuator)
            self._save("actuator_group", a)[a] = DEAD_GROUP
            model.opt.disableactuator = int(model.opt.disableactuator) | (1 << DEAD_GROUP)
        elif isinstance(fault, SlippingGrip):
            for g in self._pad_geoms():
                self._save("geom_friction", g)[g] *= fault.friction_scale
        elif isinstance(fault, Divergence):
            if fault.kind == "qvel":
                data.qvel[:] = 1e12
            elif fault.kind == "qpos":
                jid = mujoco.mj_name2id(
                    model, mujoco.mjtObj.mjOBJ_JOINT, self.robot.spec.arm_joints[0]
                )
                data.qpos[int(model.jnt_qposadr[jid])] = np.nan
            elif fault.kind == "ctrl":
                data.ctrl[:] = np.nan
            else:
                for name in self.robot.spec.arm_actuators:
                    a = self._actuator_id(name)
                    self._save("actuator_gainprm", a)[a, 0] = -1e9
                    self._save("actuator_biasprm", a)[a, 1] = 1e9
                    self._save("actuator_forcelimited", a)[a] = 0
                    data.ctrl[a] += 0.01

    def _end(self, fault: Fault) -> None:
        model = self.robot.model
        if isinstance(fault, LockedJoint):
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, fault.joint)
            self._restore("dof_frictionloss", int(model.jnt_dofadr[jid]))
        elif isinstance(fault, WeakActuator):
            a = self._actuator_id(fault.actuator)
            for name in ("actuator_gainprm", "actuator_biasprm", "actuator_forcerange"):
                self._restore(name, a)
        elif isinstance(fault, DeadActuator):
            self._restore("actuator_group", self._actuator_id(fault.actuator))
            if not any(k[0] == "actuator_group" for k in self._saved):
                model.opt.disableactuator = int(self._saved.pop(("opt.disableactuator", 0)))
        elif isinstance(fault, SlippingGrip):
            for g in self._pad_geoms():
                self._restore("geom_friction", g)
        elif isinstance(fault, Divergence) and fault.kind == "gain":
            for name in self.robot.spec.arm_actuators:
                a = self._actuator_id(name)
                for array in ("actuator_gainprm", "actuator_biasprm", "actuator_forcelimited"):
                    self._restore(array, a)

    # -- sensors ---------------------------------------------------------------------------------

    def _sensor_faults(self, kind) -> list:
        return [
            f
            for f, on in zip(self._resolved, self._active, strict=True)
            if on and isinstance(f, kind)
        ]

    def _tick_channels(self) -> None:
        drops = self._sensor_faults(SensorDropout)
        sticks = self._sensor_faults(StuckSensor)
        for name, channel in self._channels.items():
            group = "wrench" if name == "wrench" else "tactile"
            if channel.mode is not None:
                channel.left -= 1
                if channel.left > 0:
                    continue
                channel.mode, channel.stuck = None, {}
            for fault, mode in [(f, "drop") for f in drops] + [(f, "stuck") for f in sticks]:
                if group in fault.channels and self.rng.random() < fault.probability:
                    channel.mode, channel.left, channel.stuck = mode, fault.ticks, {}
                    break

    def _patch_sensors(self) -> None:
        sensors, hand = self.robot.sensors, self.robot.hand
        true_wrench, true_raw = sensors.wrench, sensors.tactile_raw
        true_forces = hand.finger_forces
        pads = {f.name: len(f.touch_sensors) for f in self.robot.spec.fingers}

        def noise() -> SensorNoise | None:
            found = self._sensor_faults(SensorNoise)
            if not found:
                return None
            return SensorNoise(
                force_std=math.hypot(*(f.force_std for f in found)),
                torque_std=math.hypot(*(f.torque_std for f in found)),
                tactile_std=math.hypot(*(f.tactile_std for f in found)),
            )

        def corrupt(channel: _Channel, key: str, value):
            if channel.mode == "drop":
                return value * 0.0
            if channel.mode == "stuck":
                return channel.stuck.setdefault(key, value)
            return value

        def wrench(frame: str = "hand") -> np.ndarray:
            value = corrupt(self._channels["wrench"], frame, true_wrench(frame))
            extra = noise()
            if extra is not None and self._channels["wrench"].mode != "drop":
                std = np.repeat([extra.force_std, extra.torque_std], 3)
                value = value + std * self.noise_rng.standard_normal(6)
            return np.array(value, dtype=float)

        def tactile_raw() -> dict[str, np.ndarray]:
            out = {}
            extra = noise()
            for name, value in true_raw().items():
                channel = self._channels[name]
                value = np.array(corrupt(channel, "raw", value), dtype=float)
                if extra is not None and channel.mode != "drop" and extra.tactile_std > 0:
                    value = np.maximum(
                        value + self.noise_rng.normal(0.0, extra.tactile_std, value.size), 0.0
                    )
                out[name] = value
            return out

        def finger_forces() -> dict[str, float]:
            out = {}
            extra = noise()
            for name, value in true_forces().items():
                channel = self._channels[name]
                value = float(corrupt(channel, "force", value))
                if extra is not None and channel.mode != "drop" and extra.tactile_std > 0:
                    std = extra.tactile_std * math.sqrt(pads[name])
                    value = max(value + float(self.noise_rng.normal(0.0, std)), 0.0)
                out[name] = value
            return out

        def in_contact() -> dict[str, bool]:
            return {n: f > hand.contact_threshold for n, f in finger_forces().items()}

        # instance attributes shadow the methods; uninstall() deletes them again
        sensors.wrench, sensors.tactile_raw = wrench, tactile_raw
        hand.finger_forces, hand.in_contact = finger_forces, in_contact


def spawn_rng(rng: np.random.Generator) -> np.random.Generator:
    """A child of ``rng`` that does not consume its stream (so faults do not change what the
    env itself draws), deterministic given ``rng``'s seed and how many children it has had."""
    try:
        return rng.spawn(1)[0]
    except (TypeError, ValueError, AttributeError):  # no seed sequence to spawn from
        return np.random.default_rng(rng.bit_generator.state["state"]["state"] % (2**63))


# -- the Gymnasium wrapper ------------------------------------------------------------------------


class FaultInjection(gym.Wrapper):
    """Injects faults into an mp-gym environment (see :mod:`mp_gym.faults`).

    Faults are drawn anew at every ``reset`` from the env's ``faults`` stream (so
    ``reset(seed=s)`` gives the same faults again) and are removed (the model
    restored) at the next ``reset`` and on ``close``. They surface as the abstract events of the
    step (``info["event"]``: ``hardware_failure``, ``grasp_lost``, ``timeout``) and in corrupted
    readings of the observation. ``info["faults"]`` lists the faults acting after the step
    (after a reset: every fault of the episode), ``info["fault_log"]`` when each started and
    ended.

    Args:
        env: an mp-gym environment (wrapped or not).
        faults: a level (``"none"``, ``"easy"``, ``"medium"``, ``"hard"``, ``"diverge"``), a
            :class:`Fault` or a sequence of faults.
    """

    def __init__(self, env: gym.Env, faults="medium") -> None:
        super().__init__(env)
        self.injector = FaultInjector(faults)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self.injector.uninstall()  # the model as compiled before the env resets
        obs, info = self.env.reset(seed=seed, options=options)
        base = self.env.unwrapped
        self.injector.install(base.robot, base.plant, base.stream("faults"))
        info = dict(info, faults=self.injector.describe(), fault_log=list(self.injector.log))
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        info = dict(info, faults=self.injector.active(), fault_log=list(self.injector.log))
        return obs, reward, terminated, truncated, info

    def close(self):
        self.injector.uninstall()
        return super().close()
