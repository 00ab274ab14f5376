"""The base of every mp-gym environment: one ``step`` is one primitive executed in physics.

``step(action)`` turns the action into a one-state ASM (the primitive with its parameters, a
success and a failure state), translates it through the same translator and factory that
``mp-gym run`` uses, and runs the reactive controller until its abstract event ends it: the
controller completes (``success``) or an interrupting event fires (``grasp_lost``,
``timeout``, ``hardware_failure``).

A task subclass writes only what is its own (as Gymnasium's MuJoCo envs do): the world it needs,
the reset sampling, the reward terms and the termination.

Randomness: the task sampling draws from Gymnasium's ``self.np_random``; every other consumer
has a stream of its own, derived from the same seed (:meth:`PrimitiveEnv.stream`,
:mod:`mp_gym.seeding`): each sensor's noise, the approach error, the faults. ``reset(seed=s)``
derives them all afresh; ``reset()`` continues them. ``MPGYM_PERTURB=N`` jitters the free
objects by ~0.1 mm at every reset and reseeds the noise streams from the seed mixed with N.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from mp_gym import embodiments
from mp_gym.asm.model import ASM, State, Transition
from mp_gym.envs.spaces import action_state, decode_action, primitive_action_space
from mp_gym.errors import MpGymError, ParameterError, UnknownNameError, choices
from mp_gym.execution import Budget, TraceStep, run_fsm
from mp_gym.robot.spec import CONTROL_PERIOD
from mp_gym.robot.state import episode_state, restore_episode_state
from mp_gym.seeding import perturbation, seed_sequence, stream
from mp_gym.session import make_session
from mp_gym.translation import translate
from mp_gym.video import headless
from mp_gym.vocabulary import PRIMITIVES, Event, Primitive

OBSERVATION_MODES = ("state", "blind", "depth")
EVENTS = tuple(Event)
#: per primitive (in ``Primitive`` order), whether it is for a hand holding an object
HOLDING = np.array([PRIMITIVES[p].holding for p in Primitive], dtype=bool)


@dataclass(frozen=True)
class ObservationEntry:
    """One named part of the flat observation: ``size`` numbers in ``unit``."""

    name: str
    size: int
    unit: str
    meaning: str


#: Largest rendered frame side (pixels); OpenGL's renderbuffers commonly stop at 16384.
MAX_FRAME_SIDE = 16384


def checked_number(
    name: str, value, what: str, *, minimum: float = 0.0, above: bool = False
) -> float:
    """``value`` as a finite float at least ``minimum`` (above it with ``above``), else a
    ``ParameterError`` naming the argument, the value given and what it takes (``what``)."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = float("nan")
    low = number <= minimum if above else number < minimum
    if isinstance(value, bool) or not np.isfinite(number) or low:
        raise ParameterError(
            f"{name} = {value!r}: expected {what} {'>' if above else '>='} {minimum:g}"
        )
    return number


def checked_approach_error(value) -> tuple[float, float] | None:
    """``None`` or (metres, degrees), each a finite number >= 0, as floats."""
    if value is None:
        return None
    try:
        pair = tuple(value)
    except TypeError:
        pair = ()
    if len(pair) != 2:
        raise ParameterError(
            f"approach_error = {value!r}: expected None or (metres, degrees) per axis, each "
            ">= 0, e.g. (0.05, 15)"
        )
    metres = checked_number("approach_error[0]", pair[0], "metres per axis")
    degrees = checked_number("approach_error[1]", pair[1], "degrees per axis")
    return metres, degrees


def _frame_side(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ParameterError(f"{name} = {value!r}: expected a whole number of pixels")
    if not 1 <= value <= MAX_FRAME_SIDE:
        raise ParameterError(f"{name} = {value!r}: expected 1 to {MAX_FRAME_SIDE} pixels")
    return int(value)


#: The env's own streams (besides ``np_random`` and the robot's): see :meth:`PrimitiveEnv.stream`.
ENV_STREAMS = ("approach", "faults", "perturb.pose")


#: Sleep bookkeeping that MuJoCo 4.0.1's pickle of an MjData loses (it keeps ``tree_asleep``
#: but zeroes these counts, and a restored env then steps otherwise than the original): carried
#: beside it.
_AWAKE_COUNTS = ("nbody_awake", "ntree_awake", "nv_awake")


def _entry(step, primitive: Primitive, detail: str) -> dict:
    """The step's trace entry less its wall time (info must be deterministic). A primitive
    that was not translated (nothing ran) gets the same keys, with the same types: Gymnasium's
    vector envs merge each info key across the envs and fail on one that is a dict in one env
    and not in another."""
    if step is None:
        step = TraceStep(
            state="action",
            type=primitive.value,
            controller="",
            event=Event.HARDWARE_FAILURE.value,
            next=None,
            sim_time=0.0,
            physics_steps=0,
            detail=detail,
        )
    entry = dict(step.__dict__)
    entry.pop("wall_time", None)
    return entry


class PrimitiveEnv(gym.Env):
    """Base environment over one embodiment. See the task classes for their specs.

    Args:
        embodiment: an installed embodiment (:func:`mp_gym.embodiments.names`: ``"tombatossals"``,
            ``"melfa"``, a plugin's).
        observation_mode: ``"state"`` (proprioception, F/T, tactile, last event, object poses),
            ``"blind"`` (no object poses), ``"depth"`` (blind + the depth image).
        render_mode: ``"rgb_array"`` or ``"human"`` (a window: on a machine without a display it
            raises ``gymnasium.error.Error``, and ``metadata`` lists only ``"rgb_array"``).
        control_period: seconds per controller tick (a multiple of the 2 ms physics step).
        grasp_controller: Tombatossals only: ``"robust"`` (Sec. 4.1) or ``"naive"`` (Sec. 5.1).
        grasp_retries: where the factory takes it (Tombatossals): how often the robust grasp
            tries again within one grasp after a miss or a finger off the object. ``None``: the
            grasp's own (4). A box-emptying strategy that searches the clutter itself asks for
            fewer (:attr:`mp_gym.strategies.Strategy.grasp_retries`). A number for a factory
            without the option is an error.
        primitive_cost: reward subtracted per primitive.
        sensed_preconditions: :meth:`action_masks` also masks the primitives whose hand the
            robot does not have (:attr:`mp_gym.vocabulary.PrimitiveSpec.holding`), as its grasp
            detector senses it (the ``grasp_stable`` entry): holding, transport, place and
            release; empty, move, push, slide and grasp. Off by default (a mask advises a
            learner; the env runs any primitive it is given).
        sleep: let objects that have come to rest sleep (MuJoCo's sleeping islands,
            :func:`mp_gym.world.build_world`) until an awake body touches them: physics skips
            their contacts with each other and the static world. ``None``: the task's
            :attr:`SLEEP` (on for box emptying, whose clutter rests most of the time).
        width, height: rendered frame size (pixels; the depth observation has its camera's own).
    """

    #: Attributes that change during an episode and travel with a pickled env.
    _episode_state: ClassVar[tuple[str, ...]] = ("_last_event",)
    metadata: ClassVar[dict] = {"render_modes": ["rgb_array", "human"], "render_fps": 30}
    #: Whether objects at rest sleep when the ``sleep`` argument is None.
    SLEEP: ClassVar[bool] = False

    def __init__(
        self,
        embodiment: str = "tombatossals",
        *,
        observation_mode: str = "state",
        render_mode: str | None = None,
        control_period: float = CONTROL_PERIOD,
        grasp_controller: str = "robust",
        grasp_retries: int | None = None,
        primitive_cost: float = 0.01,
        sensed_preconditions: bool = False,
        sleep: bool | None = None,
        width: int = 480,
        height: int = 360,
    ) -> None:
        if observation_mode not in OBSERVATION_MODES:
            raise UnknownNameError(choices(observation_mode, OBSERVATION_MODES, "observation mode"))
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UnknownNameError(
                choices(render_mode, self.metadata["render_modes"], "render mode")
            )
        if headless():
            # no window can open here: an exception to catch, not GLFW ending the interpreter;
            # and the modes this env can render, so that check_env re-makes it only in those
            if render_mode == "human":
                raise gym.error.Error(
                    "render_mode='human' opens a window and this machine has no display "
                    "(DISPLAY and WAYLAND_DISPLAY are unset); use render_mode='rgb_array' "
                    "(offscreen, EGL) or run where a display is"
                )
            self.metadata = {**self.metadata, "render_modes": ["rgb_array"]}
        self._init_kwargs = dict(
            embodiment=embodiment,
            observation_mode=observation_mode,
            render_mode=render_mode,
            control_period=control_period,
            grasp_controller=grasp_controller,
            grasp_retries=grasp_retries,
            primitive_cost=primitive_cost,
            sensed_preconditions=sensed_preconditions,
            sleep=sleep,
            width=width,
            height=height,
        )
        self.embodiment = embodiment
        module = embodiments.module(embodiment)
        # a factory takes the options it declares (Tombatossals: its two grasp controllers and
        # the robust grasp's retries)
        takes = module.Factory.OPTIONS
        options = {"grasp_controller": grasp_controller} if "grasp_controller" in takes else {}
        if grasp_retries is not None and "grasp_retries" not in takes:
            raise ParameterError(
                f"grasp_retries = {grasp_retries!r}: the {embodiment} factory has no such option "
                f"(it takes {', '.join(takes) or 'none'}); leave it None"
            )
        if grasp_retries is not None:
            options["grasp_retries"] = grasp_retries
        self.observation_mode = observation_mode
        self.render_mode = render_mode
        self.primitive_cost = checked_number("primitive_cost", primitive_cost, "a reward")
        if not isinstance(sensed_preconditions, bool | np.bool_):
            raise ParameterError(
                f"sensed_preconditions = {sensed_preconditions!r}: expected True or False"
            )
        self.sensed_preconditions = bool(sensed_preconditions)
        if sleep is not None and not isinstance(sleep, bool | np.bool_):
            raise ParameterError(f"sleep = {sleep!r}: expected True, False or None")
        self.sleep = self.SLEEP if sleep is None else bool(sleep)
        self._width, self._height = _frame_side("width", width), _frame_side("height", height)
        world = self._world()
        self.session = make_session(
            embodiment,
            control_period=control_period,
            factory_options=options,
            sleep=self.sleep,
            **world,
        )
        self.model, self.data = self.session.model, self.session.data
        self.robot, self.plant = self.session.robot, self.session.plant
        self.world = self.session.info
        self.factory = self.session.factory()
        self._supported = self.factory.supported()
        self.action_space = primitive_action_space()
        self.observation_space = self._observation_space()
        self._last_event: Event | None = None
        self._renderer = None
        self._viewer = None
        self._streams: dict[str, np.random.Generator] | None = None  # derived at reset
        self._perturb: int | None = None  # the MPGYM_PERTURB the streams were derived with

    # -- task hooks --------------------------------------------------------------------------------

    def _world(self) -> dict:
        """Keyword arguments of :func:`mp_gym.session.make_session`: objects, box, tray."""
        return {}

    def _sample_task(self) -> None:
        """Sample the task at reset (object poses) from ``self.np_random`` (seeded); any other
        draw comes from a stream of its own (:meth:`stream`)."""

    def _reward_terms(self, step, primitive: Primitive) -> dict[str, float]:
        return {"primitive_cost": -self.primitive_cost}

    def _terminated(self) -> bool:
        return False

    def _task_info(self) -> dict[str, Any]:
        return {}

    # -- the referee ------------------------------------------------------------------------------

    def settle(self, max_time: float = 5.0) -> float:
        """Hold the robot where it is and run the world until every object is at rest
        (:meth:`~mp_gym.world.WorldInfo.at_rest`) or ``max_time`` simulated seconds have passed;
        the simulated seconds it took. For a referee that counts where objects rest at the end
        of a run (a strategy's last release may still be rolling): not an action, no reward."""
        start = self.plant.time
        names = self._object_names()
        while self.plant.time - start < max_time and not all(
            self.world.at_rest(self.data, n) for n in names
        ):
            self.plant.step()
        return self.plant.time - start

    # -- observations ----------------------------------------------------------------------------

    def _object_names(self) -> list[str]:
        return list(self.world.objects)

    def _proprio_entries(self) -> list[ObservationEntry]:
        spec = self.robot.spec
        events = ", ".join(e.value for e in EVENTS)
        return [
            ObservationEntry("tcp_position", 3, "m", "tool centre point, world frame"),
            ObservationEntry(
                "hand_x_axis", 3, "unit vector", "the fingers' opposition axis, world frame"
            ),
            ObservationEntry(
                "hand_z_axis",
                3,
                "unit vector",
                "the tool z axis, palm to fingertips (world -z for a top grasp), world frame",
            ),
            ObservationEntry(
                "arm_joints",
                len(spec.arm_joints),
                "rad",
                ", ".join(spec.arm_joints) + " (base first)",
            ),
            *(
                ObservationEntry(
                    f"finger_force.{f.name}",
                    1,
                    "N",
                    "the finger's tactile reading (total normal force)",
                )
                for f in spec.fingers
            ),
            ObservationEntry("aperture", 1, "m", "opening between the opposing pads"),
            ObservationEntry(
                "wrench",
                6,
                "N, N m",
                "wrist F/T less the hand's weight: force then torque about the tool centre point, "
                "tool axes (+m g along z holding a mass m; zeros without an F/T sensor)",
            ),
            ObservationEntry(
                "last_event",
                len(EVENTS) + 1,
                "one-hot",
                f"the abstract event that ended the last primitive: {events}, none (after reset)",
            ),
            ObservationEntry("grasp_stable", 1, "0 / 1", "the grasp detector: held stable"),
            ObservationEntry("time", 1, "s", "simulated time"),
        ]

    def observation_entries(self) -> list[ObservationEntry]:
        """The flat observation (``"proprio"`` in ``depth`` mode) entry by entry, in order: the
        reference of ``docs/observations.md`` (:mod:`mp_gym.envs.reference`)."""
        entries = self._proprio_entries()
        if self.observation_mode == "state":
            for n in self._object_names():
                entries += [
                    ObservationEntry(f"object.{n}.position", 3, "m", "world frame (ground truth)"),
                    ObservationEntry(
                        f"object.{n}.quaternion", 4, "w, x, y, z", "world frame (ground truth)"
                    ),
                ]
        return entries

    def _observation_space(self) -> spaces.Space:
        n = sum(e.size for e in self.observation_entries())
        box = spaces.Box(-np.inf, np.inf, (n,), np.float64)
        if self.observation_mode != "depth":
            return box
        if not self.robot.sensors.has_depth:
            raise UnknownNameError(
                f"observation_mode='depth' needs a depth camera; "
                f"{self.embodiment} has none; valid here: state, blind"
            )
        h, w = self.robot.sensors.depth_image().shape
        return spaces.Dict({"proprio": box, "depth": spaces.Box(0.0, 10.0, (h, w), np.float32)})

    def _proprio(self) -> np.ndarray:
        robot = self.robot
        pos, rot = robot.arm.tcp_pose()
        forces = robot.hand.finger_forces()
        event = np.zeros(len(EVENTS) + 1)
        event[EVENTS.index(self._last_event) if self._last_event else len(EVENTS)] = 1.0
        return np.concatenate(
            [
                pos,
                rot[:, 0],
                rot[:, 2],
                robot.arm.joint_positions(),
                [forces[f.name] for f in robot.spec.fingers],
                [robot.hand.aperture()],
                robot.sensors.wrench("hand"),
                event,
                [float(self.factory.detector.stable())],
                [self.data.time],
            ]
        )

    def _get_obs(self):
        proprio = self._proprio()
        if self.observation_mode == "state":
            poses = [
                np.concatenate(self.world.object_pose(self.data, n)) for n in self._object_names()
            ]
            return np.concatenate([proprio, *poses]) if poses else proprio
        if self.observation_mode == "blind":
            return proprio
        return {"proprio": proprio, "depth": self.robot.sensors.depth_image().astype(np.float32)}

    # -- gymnasium API ---------------------------------------------------------------------------

    def stream(self, name: str) -> np.random.Generator:
        """The generator of stream ``name``: ``task`` (``np_random``), one of
        :data:`ENV_STREAMS`, ``robot`` or a sensor's ``noise.ft`` / ``noise.tactile`` /
        ``noise.depth`` (see :mod:`mp_gym.seeding`). Valid after the first reset."""
        if name == "task":
            return self.np_random
        if self._streams is None:
            raise MpGymError(f"stream {name!r}: the env has no streams before its first reset")
        streams = {**self._streams, **self.robot.streams()}
        if name not in streams:
            raise UnknownNameError(choices(name, ["task", *streams], "random stream"))
        return streams[name]

    def _reseed(self, seed: int | None) -> None:
        """Derive every stream from the episode's seed when it is new (``reset(seed=s)``, the
        first reset, or another ``MPGYM_PERTURB``); otherwise they continue."""
        n = perturbation()
        if seed is None and self._streams is not None and n == self._perturb:
            return
        seq = seed_sequence(self.np_random)  # the seed np_random was made from; not drawn
        self._streams = {name: stream(seq, name, perturb=n) for name in ENV_STREAMS}
        self.robot.reseed(seq)
        self._perturb = n

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.session.go_home()
        self._reseed(seed)  # after the clock is back at 0: the noise timeline starts there
        self._sample_task()
        self.session.finish_reset(
            self._streams["perturb.pose"] if self._perturb is not None else None
        )
        self.robot.reset()
        self.plant.reset()
        self.factory.detector.reset()
        self._last_event = None
        info = {"event": None, "primitive": None, **self._task_info()}
        return self._get_obs(), info

    def action_masks(self) -> np.ndarray:
        """Which primitives this embodiment can execute (sb3-contrib MaskablePPO); with
        ``sensed_preconditions``, only those for the hand the grasp detector senses now."""
        supported = np.array([p in self._supported for p in Primitive], dtype=bool)
        if not self.sensed_preconditions:
            return supported
        holding = self.factory.detector.stable()
        fits = supported & (holding == HOLDING)
        # an embodiment with none of the primitives for this hand keeps its own mask: never none
        return fits if fits.any() else supported

    def _one_state_asm(self, state: State) -> ASM:
        # the events mean what they mean in any ASM: a detected grasp loss interrupts a motion;
        # a grasp that ends without a stable grasp completes (success comes first) with
        # grasp_lost among info["events"]
        return ASM(
            "env_step",
            (state, State("done", "success"), State("failed", "failure")),
            (
                Transition("action", "done", (Event.SUCCESS,)),
                Transition("action", "failed", (Event.GRASP_LOST,)),
            ),
        )

    def step(self, action):
        primitive, params = decode_action(action, self.action_space)
        asm = self._one_state_asm(action_state(primitive, params))
        detail = ""
        try:
            fsm = translate(asm, self.factory)
        except MpGymError as exc:  # e.g. slide on Melfa: no physics, a failure event
            fsm, detail = None, str(exc)
        if fsm is None:
            step = None
            event, events, controller, steps, sim_time = Event.HARDWARE_FAILURE, [], "", 0, 0.0
        else:
            trace = run_fsm(fsm, self.plant, budget=Budget(max_visits=2))
            step = trace.steps[0]
            event = Event(step.event) if step.event else Event.HARDWARE_FAILURE
            events, controller = step.events, step.controller
            steps, sim_time, detail = step.physics_steps, step.sim_time, step.detail
        self._last_event = event
        terms = self._reward_terms(step, primitive)
        reward = float(sum(terms.values()))
        info = {
            "event": event.value,
            "events": events,
            "primitive": primitive.value,
            "controller": controller,
            "physics_steps": steps,
            "sim_time": sim_time,
            "trace": _entry(step, primitive, detail),
            "detail": detail,
            "reward_terms": terms,
            **self._task_info(),
        }
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), reward, self._terminated(), False, info

    def render(self):
        if self.render_mode == "rgb_array":
            if self._renderer is None:  # headless: EGL even when MUJOCO_GL was not set
                from mp_gym.video import offscreen_renderer

                self._renderer = offscreen_renderer(self.model, self._height, self._width)
            self._renderer.update_scene(self.data)
            return self._renderer.render().copy()
        if self.render_mode == "human":
            import mujoco.viewer  # a window toolkit, only when one is asked for

            if self._viewer is None:
                self._viewer = mujoco.viewer.launch_passive(self.model, self.data)
            self._viewer.sync()
        return None

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    # -- pickling: rebuild from the constructor's arguments, then restore the physics state --------

    def _parts(self) -> dict:
        """The robot parts whose tick-to-tick state travels with a pickled env."""
        return {
            "arm": self.robot.arm,
            "hand": self.robot.hand,
            "plant": self.plant,
            "detector": self.factory.detector,
        }

    def __getstate__(self):
        # the whole MjData (MuJoCo pickles it), not only the integration state: the kinematics
        # a step leaves (computed before its last integration) are what the next observation
        # and controller tick read, and a recomputed mj_forward would differ from them
        episode = {k: getattr(self, k) for k in self._episode_state}
        return {
            "kwargs": self._task_kwargs(),
            "data": self.data,
            "awake": {k: getattr(self.data, k) for k in _AWAKE_COUNTS},
            "parts": {name: episode_state(part) for name, part in self._parts().items()},
            "rng": self._np_random,
            "streams": None if self._streams is None else dict(self._streams),
            "robot_streams": self.robot.streams(),
            "noise_samples": dict(self.robot.sensors.samples),
            "perturb": self._perturb,
            "episode": episode,
        }

    def __setstate__(self, saved):
        self.__init__(**saved["kwargs"])
        mujoco.mj_copyData(self.data, self.model, saved["data"])  # in place: views stay live
        for key, value in saved["awake"].items():
            setattr(self.data, key, value)
        for name, part in self._parts().items():
            restore_episode_state(part, saved["parts"][name])
        self._np_random = saved["rng"]
        self._streams, self._perturb = saved["streams"], saved["perturb"]
        self.robot.set_streams(saved["robot_streams"])
        self.robot.sensors.samples = dict(saved["noise_samples"])
        for key, value in saved["episode"].items():
            setattr(self, key, value)

    def _task_kwargs(self) -> dict:
        return dict(self._init_kwargs)
