"""The fault injector: puts the faults of :mod:`mp_gym.faults.kinds` into one robot and plant.

It acts only through hooks the robot parts declare: read filters on the readings
(``robot.sensors.read_filters``: ``wrench`` and ``tactile_raw``; ``robot.hand.read_filters``:
``finger_forces``, which ``in_contact`` follows) for the sensor faults, and a step hook on the
plant (``plant.step_hooks``), called after every control tick, that starts and ends faults and
draws dropouts. Physical faults write rows of the ``MjModel``, saved first and restored when the
fault ends, at every uninstall and so at every reset and close. Nothing of a robot part's class
or instance is replaced.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from mp_gym.errors import ParameterError, UnknownNameError, choices
from mp_gym.faults.kinds import (
    DeadActuator,
    Divergence,
    Fault,
    LockedJoint,
    SensorDropout,
    SensorNoise,
    SlippingGrip,
    StuckSensor,
    WeakActuator,
    resolve_faults,
)
from mp_gym.seeding import stream

#: Friction loss (N m) of a locked joint's brake: far above every arm actuator's force range.
BRAKE_TORQUE = 1e4
#: Viscous damping (N m s / rad) of a locked joint's brake. MuJoCo's friction loss is a soft
#: constraint that lets a share of the load through as creep (without noslip 0.3 rad in one
#: move against Melfa's servo); this damping, integrated implicitly, holds the creep under 1 mrad.
BRAKE_DAMPING = 1e6
#: The actuator group a dead actuator is moved to (disabled through ``opt.disableactuator``).
DEAD_GROUP = 30
#: Force (N) on a finger that counts as holding, for ``when="holding"``.
HOLDING_FORCE = 1.0


@dataclass
class _Channel:
    mode: str | None = None  # None, "drop" or "stuck"
    left: int = 0
    stuck: dict = field(default_factory=dict)  # reading name -> the value it is stuck at


def _corrupt(channel: _Channel, key: str, value):
    """``value`` as ``channel`` reads it now: zero while dropped, the first value read under
    ``key`` while stuck."""
    if channel.mode == "drop":
        return value * 0.0
    if channel.mode == "stuck":
        return channel.stuck.setdefault(key, value)
    return value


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
    :meth:`uninstall` (see :mod:`mp_gym.faults` for what each fault does).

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
        self._pads: dict[str, int] = {}  # finger -> its pad count
        self._read_filters: list[tuple] = []  # (a part's read filters, channel, filter) added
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
        self._pads = {f.name: len(f.touch_sensors) for f in spec.fingers}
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
            self._read_filters = [
                (robot.sensors.read_filters, "wrench", self._filter_wrench),
                (robot.sensors.read_filters, "tactile_raw", self._filter_tactile_raw),
                (robot.hand.read_filters, "finger_forces", self._filter_finger_forces),
            ]
            for filters, channel, fn in self._read_filters:
                filters.add(channel, fn)
        plant.step_hooks.append(self.on_step)
        self._update(0.0)  # faults that start at once act from the first tick

    def uninstall(self) -> None:
        """Stop injecting: restore the model, take the read filters and the step hook off."""
        if not self.installed:
            return
        self._restore_model()
        for filters, channel, fn in self._read_filters:
            filters.remove(channel, fn)
        self._read_filters = []
        self.plant.step_hooks.remove(self.on_step)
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
        """The plant's step hook: after every control tick, start and end faults, draw
        dropouts."""
        t = plant.time - self._t0
        if self._held_at is None and self._holding():
            self._held_at = t
        self._update(t)
        self._tick_channels()

    def _holding(self) -> bool:
        forces = self.robot.hand.finger_forces(filtered=False)  # the true readings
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
            self._save("dof_damping", dof)[dof] = BRAKE_DAMPING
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
            self._restore("dof_damping", int(model.jnt_dofadr[jid]))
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

    def _noise(self) -> SensorNoise | None:
        """The extra noise of the sensor noise faults acting now, added in quadrature."""
        found = self._sensor_faults(SensorNoise)
        if not found:
            return None
        return SensorNoise(
            force_std=math.hypot(*(f.force_std for f in found)),
            torque_std=math.hypot(*(f.torque_std for f in found)),
            tactile_std=math.hypot(*(f.tactile_std for f in found)),
        )

    # read filters (ReadFilters of mp_gym.robot.sensors): each gets the reading as the part
    # produced it, its own noise included

    def _filter_wrench(self, value: np.ndarray, frame: str) -> np.ndarray:
        value = _corrupt(self._channels["wrench"], frame, value)
        extra = self._noise()
        if extra is not None and self._channels["wrench"].mode != "drop":
            std = np.repeat([extra.force_std, extra.torque_std], 3)
            value = value + std * self.noise_rng.standard_normal(6)
        return np.array(value, dtype=float)

    def _filter_tactile_raw(self, readings: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        out = {}
        extra = self._noise()
        for name, value in readings.items():
            channel = self._channels[name]
            value = np.array(_corrupt(channel, "raw", value), dtype=float)
            if extra is not None and channel.mode != "drop" and extra.tactile_std > 0:
                value = np.maximum(
                    value + self.noise_rng.normal(0.0, extra.tactile_std, value.size), 0.0
                )
            out[name] = value
        return out

    def _filter_finger_forces(self, forces: dict[str, float]) -> dict[str, float]:
        out = {}
        extra = self._noise()
        for name, value in forces.items():
            channel = self._channels[name]
            value = float(_corrupt(channel, "force", value))
            if extra is not None and channel.mode != "drop" and extra.tactile_std > 0:
                std = extra.tactile_std * math.sqrt(self._pads[name])
                value = max(value + float(self.noise_rng.normal(0.0, std)), 0.0)
            out[name] = value
        return out


def spawn_rng(rng: np.random.Generator) -> np.random.Generator:
    """A child of ``rng`` that does not consume its stream (so faults do not change what the
    env itself draws), deterministic given ``rng``'s seed and how many children it has had."""
    try:
        return rng.spawn(1)[0]
    except (TypeError, ValueError, AttributeError):  # no seed sequence to spawn from
        return np.random.default_rng(rng.bit_generator.state["state"]["state"] % (2**63))
