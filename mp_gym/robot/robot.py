"""The one MuJoCo implementation of the robot interfaces, configured by a :class:`RobotSpec`.

Controllers are written against :class:`Robot` (its :class:`Arm`, :class:`Hand` and
:class:`Sensors`) only. One :meth:`Robot.step` is one control tick: the arm's and the hand's
targets advance by one control period, then ``mujoco.mj_step`` runs that period's physics steps
(:func:`step_physics`: the sensors computed in the last of them only, the one whose readings a
tick sees).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from mp_gym.errors import ParameterError
from mp_gym.robot.arm import Arm, orientation_error
from mp_gym.robot.hand import Hand
from mp_gym.robot.sensors import NOISE_STREAMS, CapabilityError, SensorNoise, Sensors
from mp_gym.robot.spec import CONTROL_PERIOD, RobotSpec
from mp_gym.seeding import Seed, stream

__all__ = [
    "Arm",
    "CapabilityError",
    "Hand",
    "Robot",
    "SensorNoise",
    "Sensors",
    "missing_name",
    "orientation_error",
    "step_physics",
]


_SENSORS_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


def step_physics(model: mujoco.MjModel, data: mujoco.MjData, n: int) -> None:
    """``n`` physics steps, the sensors computed in the last one only.

    A control tick reads the sensors once, after its last physics step, and MuJoCo's sensors are
    outputs that nothing in the dynamics reads: computing them in the steps before (the touch
    pads, and the post-constraint pass the wrist F/T needs: 4 % of a box-emptying step in contact,
    ``baselines/physics_profile.py --sensors-every-step``) changes no state, so the trajectory is
    bitwise the same and the last step leaves ``sensordata`` as ``mj_step(model, data, n)``
    would. A model whose sensors are already disabled stays so."""
    opt = model.opt
    flags = opt.disableflags
    if n > 1 and not flags & _SENSORS_OFF:
        try:
            opt.disableflags = flags | _SENSORS_OFF
            mujoco.mj_step(model, data, n - 1)
        finally:  # an interrupt or a MuJoCo error leaves the model's flags as they were
            opt.disableflags = flags
        n = 1
    mujoco.mj_step(model, data, n)


class Robot:
    """An arm with a hand and sensors in a MuJoCo model.

    Args:
        model, data: the compiled scene holding the robot.
        spec: the robot's name map.
        control_period: seconds per control tick; rounded to a whole number of physics steps.
        noise: sensor noise levels.
        rng: the seed the robot's random streams derive from (default 0): an int, a
            ``SeedSequence`` or a ``Generator`` (its seed sequence; it is not drawn from).
            Each sensor draws its noise from a stream of its own (:mod:`mp_gym.seeding`).

    Attributes:
        spec, model, data: as given.
        capabilities: what the factories may rely on (from the spec).
        control_period: the tick actually used (a multiple of the model's timestep).
        arm, hand, sensors: the interfaces.
        rng: the robot's own stream (``robot``), for anything random about it that is not a
            sensor's noise (``run_asm`` spawns its fault injector's generator from it).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        spec: RobotSpec,
        *,
        control_period: float = CONTROL_PERIOD,
        noise: SensorNoise = SensorNoise(),  # noqa: B008 (frozen, immutable)
        rng: Seed = 0,
    ) -> None:
        try:
            period = float(control_period)
        except (TypeError, ValueError):
            period = math.nan
        if not math.isfinite(period) or period <= 0.0:
            raise ParameterError(f"control period must be positive (s), got {control_period!r}")
        control_period = period
        self.spec = spec
        self.model = model
        self.data = data
        self.capabilities: frozenset[str] = frozenset(spec.capabilities)
        self._nstep = max(1, round(control_period / model.opt.timestep))
        self.control_period = self._nstep * model.opt.timestep
        self._timestep = float(model.opt.timestep)
        seed = 0 if rng is None else rng
        self.rng = stream(seed, "robot")
        self.arm = Arm(model, data, spec)
        self.hand = Hand(model, data, spec)
        self.sensors = Sensors(model, data, spec, noise=noise, rng=seed, period=self.control_period)

    def reseed(self, seed: Seed) -> None:
        """Derive the robot's stream and every sensor's noise stream afresh from ``seed``."""
        self.rng = stream(seed, "robot")
        self.sensors.reseed(seed)

    def streams(self) -> dict[str, np.random.Generator]:
        """Every generator of the robot by stream name (for pickling: :meth:`set_streams`)."""
        out = {"robot": self.rng}
        out.update({NOISE_STREAMS[k]: g for k, g in self.sensors.streams.items()})
        return out

    def set_streams(self, streams: dict[str, np.random.Generator]) -> None:
        """Put back generators that :meth:`streams` returned."""
        self.rng = streams["robot"]
        self.sensors.streams = {k: streams[name] for k, name in NOISE_STREAMS.items()}

    def ticks(self, seconds: float) -> int:
        """Control ticks (at least 1) that last ``seconds``: durations are declared in seconds
        so that a controller behaves the same at any control period."""
        return max(1, math.ceil(seconds / self.control_period - 1e-6))

    @property
    def physics_steps_per_tick(self) -> int:
        return self._nstep

    def reset(self) -> None:
        """Restore the controllers' state: targets = current joints, nothing commanded.

        Does not touch the physics state (call it after ``mj_resetDataKeyframe``)."""
        self.arm.reset()
        self.hand.reset()
        self.sensors.restart()  # a new noise timeline from this instant

    def step(self, n_physics_steps: int | None = None) -> None:
        """One control tick: apply the arm and hand commands, then step the physics one control
        period (or ``n_physics_steps`` steps)."""
        n = self._nstep if n_physics_steps is None else int(n_physics_steps)
        dt = n * self._timestep
        self.arm.tick(dt)
        self.hand.tick(dt)
        step_physics(self.model, self.data, n)


def missing_name(spec: RobotSpec) -> str | None:
    """What in ``spec`` its compiled scene lacks (or why the scene does not compile), as one
    sentence; None when every joint, actuator, site, sensor, camera and keyframe it names is
    there, of that kind."""
    scene = spec.scene_path()
    try:
        model = mujoco.MjModel.from_xml_path(str(scene))
    except Exception as exc:
        return f"its scene {scene} does not compile: {exc}"
    obj = mujoco.mjtObj
    wanted = [
        *((obj.mjOBJ_JOINT, "joint", j, "arm_joints") for j in spec.arm_joints),
        *((obj.mjOBJ_ACTUATOR, "actuator", a, "arm_actuators") for a in spec.arm_actuators),
        (obj.mjOBJ_SITE, "site", spec.tcp_site, "tcp_site"),
        (obj.mjOBJ_SITE, "site", spec.wrist_site, "wrist_site"),
        (obj.mjOBJ_KEY, "keyframe", spec.home_key, "home_key"),
    ]
    for field in ("force_sensor", "torque_sensor"):
        if getattr(spec, field):
            wanted.append((obj.mjOBJ_SENSOR, "sensor", getattr(spec, field), field))
    if spec.depth_camera:
        wanted.append((obj.mjOBJ_CAMERA, "camera", spec.depth_camera, "depth_camera"))
    for finger in spec.fingers:
        where = f"finger {finger.name!r}"
        wanted.append((obj.mjOBJ_ACTUATOR, "actuator", finger.actuator, where))
        wanted += [(obj.mjOBJ_JOINT, "joint", j, where) for j in finger.joints]
        wanted += [(obj.mjOBJ_SENSOR, "sensor", s, where) for s in finger.touch_sensors]
    for shape in spec.preshapes.values():
        wanted += [(obj.mjOBJ_ACTUATOR, "actuator", a, "preshapes") for a in shape]
    for kind, label, element, field in wanted:
        if mujoco.mj_name2id(model, kind, element) < 0:
            return f"SPEC's {field} names the {label} {element!r}, which {scene.name} lacks"
    return None
