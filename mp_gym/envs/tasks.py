"""The three tasks of the paper's Sec. 5 as Gymnasium environments, on either embodiment.

Each is a :class:`~mp_gym.envs.primitive_env.PrimitiveEnv`: the action is one primitive with its
parameters (see :mod:`mp_gym.envs.spaces`), one ``step`` one reactive controller rollout.

Version history: v0, the initial release.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from mp_gym.envs.primitive_env import (
    ObservationEntry,
    PrimitiveEnv,
    checked_approach_error,
    checked_number,
)
from mp_gym.errors import ParameterError, UnknownNameError, choices
from mp_gym.perception import clusters, estimate_top_grasp, point_cloud, top_grasp
from mp_gym.vocabulary import Event, Primitive
from mp_gym.world import ObjectPlacement, place_objects_in_box

#: The 10 household objects (``envs/assets/objects``), in the spirit of the paper's Fig. 10.
HOUSEHOLD = (
    "can",
    "bottle",
    "mug",
    "ball",
    "juice_box",
    "speaker",
    "weight",
    "glass",
    "sponge",
    "marker",
)


def _check_objects(names) -> tuple[str, ...]:
    for name in names:
        if name not in HOUSEHOLD:
            raise UnknownNameError(choices(name, HOUSEHOLD, "object"))
    return tuple(names)


def _box_objects(objects) -> tuple[str, ...]:
    """A box's objects: a non-empty sequence of household names (a bare string would be read
    letter by letter)."""
    if isinstance(objects, str) or not isinstance(objects, list | tuple | np.ndarray):
        raise ParameterError(
            f"objects = {objects!r}: expected a list of object names, e.g. ('can', 'mug')"
        )
    if len(objects) == 0:
        raise ParameterError(f"objects = {objects!r}: a box needs at least one object")
    return _check_objects([str(n) if isinstance(n, str) else n for n in objects])


def _object_seed(value) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise ParameterError(f"object_seed = {value!r}: expected a whole number >= 0")
    return int(value)


class BoxEmptyEnv(PrimitiveEnv):
    """Sec. 5.2: empty an open box of 5 unknown objects into the tray, one pick and place each.

    ==========  ============================================================================
    reward      +1 per object newly resting in the tray and out of the hand; -primitive_cost
                per primitive (``info["reward_terms"]`` holds both; they sum to the reward)
    terminated  no object is left in the box, the hand holds none and all are at rest
    success     ``info["is_success"]``: every object rests in the tray, out of the hand (an
                empty box with an object on the table is not done)
    truncated   by the registration's ``max_episode_steps`` (150)
    ==========  ============================================================================

    Args:
        objects: the objects' names, at least one (default: 5 drawn from the 10 household
            objects with ``object_seed``; a name may repeat: ``can``, ``can_1``, ...); the model
            is compiled once per env, so the set is fixed per env and the poses are sampled at
            every reset.
        object_seed: seed of that draw.
        clearance: distance (m) of the sampled footprints from the box walls.
        See :class:`PrimitiveEnv` for the rest.
    """

    _episode_state = (*PrimitiveEnv._episode_state, "_delivered")
    SLEEP = True  # most of the box rests while the hand works on one object

    def __init__(
        self,
        embodiment: str = "tombatossals",
        *,
        objects=None,
        object_seed: int = 0,
        clearance: float = 0.02,
        **kwargs,
    ) -> None:
        seed = _object_seed(object_seed)
        if objects is None:
            rng = np.random.default_rng(seed)
            objects = tuple(rng.choice(HOUSEHOLD, size=5, replace=False).tolist())
        self.object_kinds = _box_objects(objects)
        self.clearance = checked_number("clearance", clearance, "metres from the walls")
        self._task = {
            "objects": self.object_kinds,
            "object_seed": object_seed,
            "clearance": clearance,
        }
        self._delivered: set[str] = set()
        super().__init__(embodiment, **kwargs)

    def _world(self) -> dict:
        placements = [
            ObjectPlacement(kind, (0.3 + 0.1 * i, 0.3)) for i, kind in enumerate(self.object_kinds)
        ]
        return {"objects": placements, "box": True, "tray": True}

    def _sample_task(self) -> None:
        self._delivered = set()
        place_objects_in_box(
            self.model,
            self.data,
            self.world,
            self._object_names(),
            self.np_random,
            clearance=self.clearance,
        )

    def in_box(self) -> list[str]:
        box = self.world.box
        return [
            n
            for n in self._object_names()
            if box.contains(self.world.object_pose(self.data, n)[0], xy_only=True)
        ]

    def in_tray(self) -> list[str]:
        tray = self.world.tray
        return [
            n
            for n in self._object_names()
            if tray.contains(self.world.object_pose(self.data, n)[0], xy_only=True)
        ]

    def resting_in_tray(self) -> list[str]:
        """The objects at rest in the tray while the hand holds nothing."""
        if self.factory.detector.stable():
            return []
        return [n for n in self.in_tray() if self.world.at_rest(self.data, n)]

    def _reward_terms(self, step, primitive: Primitive) -> dict[str, float]:
        terms = super()._reward_terms(step, primitive)
        new = [n for n in self.resting_in_tray() if n not in self._delivered]
        self._delivered.update(new)
        terms["delivered"] = float(len(new))
        return terms

    def _terminated(self) -> bool:
        # nothing left to do once the box is empty, the hand empty and every object at rest (a
        # can still rocking after its release is judged a step later, not as a failure)
        if self.in_box() or self.factory.detector.stable():
            return False
        return all(self.world.at_rest(self.data, n) for n in self._object_names())

    def _task_info(self) -> dict[str, Any]:
        left = len(self.in_box())
        return {
            "in_box": left,
            "removed": len(self.object_kinds) - left,
            "delivered": len(self._delivered),
            "is_success": len(self.resting_in_tray()) == len(self.object_kinds),
        }

    def _task_kwargs(self) -> dict:
        return {**super()._task_kwargs(), **self._task}


def _approach_entries(estimate: str) -> list[ObservationEntry]:
    """The observation entries of a top-grasp estimate (:func:`_approach_vector`)."""
    return [
        ObservationEntry("approach_position", 3, "m", f"{estimate}: where it starts, world"),
        ObservationEntry("approach_direction", 3, "unit vector", f"{estimate}: its axis"),
        ObservationEntry("approach_yaw", 1, "deg", f"{estimate}: the env's yaw"),
    ]


def _approach_vector(approach: dict) -> np.ndarray:
    """An :func:`~mp_gym.perception.estimate_top_grasp` estimate as observed (zeros before one)."""
    return np.concatenate(
        [
            approach.get("position", np.zeros(3)),
            approach.get("direction", np.zeros(3)),
            [approach.get("yaw", 0.0)],
        ]
    )


def _approach_info(approach: dict) -> dict[str, Any]:
    return {k: np.asarray(v).tolist() for k, v in approach.items()}


class GraspRobustnessEnv(PrimitiveEnv):
    """Sec. 5.1: grasp one household object from a vision estimate, lift it, hold it.

    At reset the object stands at a random pose on the table (position within 6 cm of the
    centre, any yaw); the approach is estimated from the depth point cloud (table removed,
    clusters, centroid of the leftmost cluster, a top grasp ``approach_height`` above its highest
    point, the hand's roll across the cluster's narrow side: see
    :func:`mp_gym.perception.estimate_top_grasp`) and, with ``approach_error=(metres, degrees)``,
    perturbed uniformly per axis (the paper: 5 cm and 15 degrees). The estimate is in
    ``info["approach"]`` and at the end of the observation (position 3, direction 3, yaw 1).

    ==========  ============================================================================
    reward      1 when, after a transport, the object is held stable at least
                ``lift_height`` above the table (read from tactile and finger joints for the
                stability, the height of the hand from the arm's kinematics); -primitive_cost
    terminated  that success, or a grasp_lost
    truncated   registration's ``max_episode_steps`` (8)
    ==========  ============================================================================

    Args:
        object: which household object (default ``can``).
        approach_error: ``None`` or (metres per axis, degrees per axis) of uniform error.
        approach_height: metres of the estimated approach (the tcp) above the object's highest
            point. The paper approaches 20 cm from the highest point with the Barrett hand's
            palm; the tcp here lies 96 mm beyond the palm (palm surface 79 mm, tcp 175 mm from
            the flange), so the same standoff is 0.20 - 0.096 = 0.10 m: the open fingertips
            (39 mm below the tcp) start 61 mm above the object, clear of it even with the
            error's -5 cm, and the naive grasp's 10 cm forward travel ends with the tcp at the
            object's top, as the paper's palm ends 10 cm above it with its longer fingers.
        lift_height: metres above the table that count as lifted.
    """

    _episode_state = (*PrimitiveEnv._episode_state, "approach", "_success", "_lost")

    def __init__(
        self,
        embodiment: str = "tombatossals",
        *,
        object: str = "can",
        approach_error: tuple[float, float] | None = None,
        approach_height: float = 0.10,
        lift_height: float = 0.12,
        **kwargs,
    ) -> None:
        self.object_kind = _check_objects([object])[0]
        self.approach_error = checked_approach_error(approach_error)
        self.approach_height = checked_number("approach_height", approach_height, "metres")
        self.lift_height = checked_number("lift_height", lift_height, "metres", above=True)
        self._task = {
            "object": object,
            "approach_error": self.approach_error,
            "approach_height": approach_height,
            "lift_height": lift_height,
        }
        self.approach: dict[str, Any] = {}
        self._success = False
        self._lost = False
        super().__init__(embodiment, **kwargs)

    def _world(self) -> dict:
        return {"objects": [ObjectPlacement(self.object_kind, (0.0, 0.0))]}

    def _proprio_entries(self) -> list[ObservationEntry]:
        estimate = "the approach estimate of the top grasp (perception, with the approach error)"
        return [*super()._proprio_entries(), *_approach_entries(estimate)]

    def _proprio(self) -> np.ndarray:
        return np.concatenate([super()._proprio(), _approach_vector(self.approach)])

    def _sample_task(self) -> None:
        rng = self.np_random
        name = self._object_names()[0]
        pos, _ = self.world.object_pose(self.data, name)
        xy = rng.uniform(-0.06, 0.06, 2)
        yaw = rng.uniform(-np.pi, np.pi)
        quat_yaw = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
        self.world.set_object_pose(self.data, name, (xy[0], xy[1], pos[2]), quat_yaw)
        mujoco.mj_forward(self.model, self.data)
        self._success = self._lost = False
        self.approach = estimate_top_grasp(
            self.robot, self.approach_height, self.approach_error, self.stream("approach")
        )

    def _reward_terms(self, step, primitive: Primitive) -> dict[str, float]:
        terms = super()._reward_terms(step, primitive)
        stable = self.factory.detector.stable()
        lifted = self.robot.arm.tcp_pose()[0][2] >= self.lift_height
        if step is not None and step.event == Event.GRASP_LOST.value:
            self._lost = True
        success = primitive is Primitive.TRANSPORT and stable and lifted and not self._success
        self._success = self._success or success
        terms["grasp"] = 1.0 if success else 0.0
        return terms

    def _terminated(self) -> bool:
        return self._success or self._lost

    def _task_info(self) -> dict[str, Any]:
        return {
            "approach": _approach_info(self.approach),
            "is_success": self._success,
        }

    def _task_kwargs(self) -> dict:
        return {**super()._task_kwargs(), **self._task}


class PushPickEnv(PrimitiveEnv):
    """Sec. 5.3 (Fig. 18): a blocker stands right beside the target, so the hand cannot close
    around the target; push the blocker away, then pick the target and place it in the tray.

    The paper's robots were "given estimates of the pose of the objects". Here they come from the
    depth cloud, as GraspRobustness's do (:func:`mp_gym.perception.clusters`, the tray left out,
    3 cm cells): 8 mm apart, target and blocker are one cluster, so the estimate is that cluster's
    top grasp (:func:`mp_gym.perception.top_grasp`: above its centroid, the hand across its
    narrow side) and its x-y bounds, the target at its +y end and the blocker at its -y end. It
    is in ``info["approach"]`` and at the end of the observation (position 3, direction 3, yaw 1,
    bounds 4); ``approach_error`` perturbs the approach as GraspRobustness's. ``info["tray"]``
    gives the tray's inner centre and floor height, a fixture the cell knows (for
    ``EstimateRelativeAction(carry_origin="tray")``).

    ==========  ============================================================================
    reward      +0.5 once the blocker is at least ``clear_distance`` from the target;
                +1 once the target rests in the tray out of the hand; -primitive_cost;
                with ``carry_progress`` = k > 0, also k per metre the target's x-y distance
                to the tray shrank in the step (negative where it grew)
    terminated  the target delivered
    truncated   registration's ``max_episode_steps`` (20)
    ==========  ============================================================================

    ``carry_progress`` is potential-based shaping (Ng et al. 1999, the potential -k times that
    distance): over an episode its terms sum to k times the distance the target came closer,
    whatever the path, so it cannot be farmed and leaves the best policies the best. Off by
    default; for learners (``baselines/train.py --env-kwargs``). Not shown to help yet: a
    30-minute pilot from scratch learnt no delivery with it or without (``baselines/README.md``).
    """

    _episode_state = (
        *PrimitiveEnv._episode_state,
        "approach",
        "_cleared",
        "_delivered",
        "_to_tray",
    )

    def __init__(
        self,
        embodiment: str = "tombatossals",
        *,
        target: str = "can",
        blocker: str = "juice_box",
        clear_distance: float = 0.10,
        approach_error: tuple[float, float] | None = None,
        approach_height: float = 0.10,
        carry_progress: float = 0.0,
        **kwargs,
    ) -> None:
        self.target, self.blocker = _check_objects([target, blocker])
        self.clear_distance = checked_number("clear_distance", clear_distance, "metres", above=True)
        try:
            self.carry_progress = float(carry_progress)
        except (TypeError, ValueError):
            self.carry_progress = float("nan")
        if not (np.isfinite(self.carry_progress) and self.carry_progress >= 0.0):
            raise ParameterError(
                f"carry_progress = {carry_progress!r}: expected reward per metre >= 0 (0: off)"
            )
        self._to_tray = 0.0
        self.approach_error = checked_approach_error(approach_error)
        self.approach_height = checked_number("approach_height", approach_height, "metres")
        self._task = {
            "target": target,
            "blocker": blocker,
            "clear_distance": clear_distance,
            "approach_error": self.approach_error,
            "approach_height": approach_height,
            "carry_progress": carry_progress,
        }
        self.approach: dict[str, Any] = {}
        self._cleared = self._delivered = False
        super().__init__(embodiment, **kwargs)

    def _world(self) -> dict:
        return {
            "objects": [
                ObjectPlacement(self.target, (0.05, -0.04), name="target"),
                ObjectPlacement(self.blocker, (0.05, -0.10), name="blocker"),
            ],
            "tray": True,
        }

    def _sample_task(self) -> None:
        rng = self.np_random
        target, _ = self.world.object_pose(self.data, "target")
        blocker, bq = self.world.object_pose(self.data, "blocker")
        x, y = rng.uniform(-0.04, 0.06), rng.uniform(-0.08, -0.02)
        self.world.set_object_pose(self.data, "target", (x, y, target[2]))
        gap = 0.5 * (self._footprint("target") + self._footprint("blocker")) + 0.008
        self.world.set_object_pose(self.data, "blocker", (x, y - gap, blocker[2]), bq)
        self._cleared = self._delivered = False
        mujoco.mj_forward(self.model, self.data)
        # the objects' points: the tray (a fixture the cell knows) and a margin for its wall's
        # outer face left out, and one cluster of both objects (3 cm cells join the two, which
        # 1 cm cells split where the camera sees the gap between them)
        found = clusters(
            point_cloud(self.robot),
            upper=(0.35, self.world.tray.lower[1] - 0.015, 0.25),
            cell=0.03,
        )
        objects = max(found, key=lambda c: c.count) if found else None
        self.approach = top_grasp(
            objects, self.approach_height, self.approach_error, self.stream("approach")
        )

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        out = super().reset(seed=seed, options=options)
        self._to_tray = self._target_to_tray()  # where the reset left it (jitter included)
        return out

    def _target_to_tray(self) -> float:
        """The target's x-y distance (m) to the tray's area (0 over it): the referee's."""
        xy = self.world.object_pose(self.data, "target")[0][:2]
        tray = self.world.tray
        lower, upper = np.asarray(tray.lower[:2]), np.asarray(tray.upper[:2])
        return float(np.linalg.norm(np.maximum(0.0, np.maximum(lower - xy, xy - upper))))

    def _proprio_entries(self) -> list[ObservationEntry]:
        estimate = "the approach estimate of the top grasp of the objects' cluster (perception)"
        return [
            *super()._proprio_entries(),
            *_approach_entries(estimate),
            ObservationEntry(
                "objects_bounds",
                4,
                "m",
                "the objects' cluster (perception): min x, min y, max x, max y, world",
            ),
        ]

    def _proprio(self) -> np.ndarray:
        bounds = self.approach.get("bounds", np.zeros(4))
        return np.concatenate([super()._proprio(), _approach_vector(self.approach), bounds])

    def _footprint(self, name: str) -> float:
        info = self.world.object(name)
        return float(info.extent_upper[1] - info.extent_lower[1])

    def _reward_terms(self, step, primitive: Primitive) -> dict[str, float]:
        terms = super()._reward_terms(step, primitive)
        target = self.world.object_pose(self.data, "target")[0]
        blocker = self.world.object_pose(self.data, "blocker")[0]
        cleared = float(np.linalg.norm((target - blocker)[:2])) >= self.clear_distance
        terms["cleared"] = 0.5 if cleared and not self._cleared else 0.0
        self._cleared = self._cleared or cleared
        delivered = (
            self.world.tray.contains(target, xy_only=True)
            and self.world.at_rest(self.data, "target")
            and not self.factory.detector.stable()
        )
        terms["delivered"] = 1.0 if delivered and not self._delivered else 0.0
        self._delivered = self._delivered or delivered
        if self.carry_progress > 0.0:
            to_tray = self._target_to_tray()
            terms["carry_progress"] = self.carry_progress * (self._to_tray - to_tray)
            self._to_tray = to_tray
        return terms

    def _terminated(self) -> bool:
        return self._delivered

    def _task_info(self) -> dict[str, Any]:
        tray = self.world.tray
        return {
            "approach": _approach_info(self.approach),
            # a fixture the cell knows (not perceived): its inner area's centre and floor height
            "tray": {"position": [*map(float, tray.centre[:2]), float(tray.lower[2])]},
            "cleared": self._cleared,
            "is_success": self._delivered,
        }

    def _task_kwargs(self) -> dict:
        return {**super()._task_kwargs(), **self._task}
