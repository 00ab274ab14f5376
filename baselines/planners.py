"""Scripted planners over the Dict primitive action, the reference for the learners.

Both act on the unwrapped env's Dict action (``env.unwrapped.step``-compatible dicts) and read only
what a real system has: the task's vision estimate (``info["approach"]``), the depth point cloud
(:mod:`mp_gym.perception`), the abstract events of the last primitive and the grasp detector.

* :class:`GraspPlanner` (GraspRobustness): move to the estimated approach (its tilt recovered from
  the estimated direction, its yaw), grasp, transport 15 cm up.
* :class:`VisionBoxPlanner` (BoxEmpty, the paper's vision strategy of Sec. 5.2): segment the box's
  point cloud into clusters, take the highest cluster (clutter is unstacked from the top), move
  above it, descend guarded, grasp, lift, carry over the tray, place guarded, release; a failed
  grasp is released and retried with the hand turned 90 degrees, then the next cluster.

A planner is ``reset(env, info)`` then ``act(env, obs, info) -> dict`` once per step.
"""

from __future__ import annotations

import numpy as np

from mp_gym.envs.spaces import MAX_TILT_DEG, MAX_YAW_DEG, to_normalised
from mp_gym.vocabulary import Movement, Preshape, Primitive

_P = list(Primitive)
MOVE, TRANSPORT, PLACE = (
    _P.index(Primitive.MOVE),
    _P.index(Primitive.TRANSPORT),
    _P.index(Primitive.PLACE),
)
GRASP, RELEASE = _P.index(Primitive.GRASP), _P.index(Primitive.RELEASE)
FREE, GUARDED = list(Movement).index(Movement.FREE), list(Movement).index(Movement.GUARDED)
OPEN, CYLINDRICAL = list(Preshape).index(Preshape.OPEN), list(Preshape).index(Preshape.CYLINDRICAL)


def tilt_of(direction) -> np.ndarray:
    """The normalised (tilt_x, tilt_y) whose :func:`~mp_gym.envs.spaces.tilted_approach` is
    ``direction`` (the inverse: d = (-cos ax sin ay, sin ax, -cos ax cos ay))."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    ax = np.degrees(np.arcsin(np.clip(d[1], -1.0, 1.0)))
    ay = np.degrees(np.arctan2(-d[0], -d[2]))
    return np.clip(np.array([ax, ay]) / MAX_TILT_DEG, -1.0, 1.0).astype(np.float32)


def _action(primitive, position=None, *, movement=FREE, preshape=OPEN, yaw=0.0, tilt=(0.0, 0.0)):
    action = {
        "primitive": primitive,
        "movement": movement,
        "preshape": preshape,
        "yaw": np.array([np.clip(yaw / MAX_YAW_DEG, -1, 1)], np.float32),
        "tilt": np.asarray(tilt, np.float32),
    }
    if position is not None:
        action["position"] = to_normalised(position)
    return action


class GraspPlanner:
    """GraspRobustness: move to ``info["approach"]``, grasp, transport up ``lift`` metres."""

    def __init__(self, lift: float = 0.15) -> None:
        self.lift = lift

    def reset(self, env, info) -> None:
        approach = info["approach"]
        target = np.asarray(approach["position"], dtype=float)
        tilt = tilt_of(approach["direction"])
        yaw = float(approach.get("yaw", 0.0))
        self.plan = [
            _action(MOVE, target, preshape=CYLINDRICAL, yaw=yaw, tilt=tilt),
            _action(GRASP, preshape=CYLINDRICAL),
            _action(
                TRANSPORT, target + [0.0, 0.0, self.lift], movement=GUARDED, yaw=yaw, tilt=tilt
            ),
        ]

    def act(self, env, obs, info) -> dict:
        # after the plan: hold still (transport up again), the episode ends on success anyway
        return self.plan.pop(0) if self.plan else self._hold(env)

    @staticmethod
    def _hold(env) -> dict:
        pos = env.unwrapped.robot.arm.tcp_pose()[0]
        return _action(TRANSPORT, pos, movement=GUARDED)


class VisionBoxPlanner:
    """BoxEmpty with the depth camera: one pick and place per detected cluster, highest first."""

    def __init__(
        self,
        *,
        approach_height: float = 0.05,
        above: float = 0.12,
        carry_height: float = 0.28,
        slots=(-0.06, 0.0, 0.06),
        max_height: float = 0.22,
        look=(-0.2, -0.19, 0.3),
    ) -> None:
        self.max_height = max_height
        self.look = np.asarray(look, dtype=float)
        self.approach_height = approach_height
        self.above = above
        self.carry_height = carry_height
        self.slots = slots

    def reset(self, env, info) -> None:
        self.queue: list[dict] = []
        self.phase = "perceive"
        self.tries = 0  # grasp attempts on the current cluster
        self.placed = 0
        self.grasp_z = 0.0
        self.target = None

    # -- perception ------------------------------------------------------------------------------

    def perceive(self, env):
        """The highest object's top in the box: the clusters of the point cloud's top 1.5 cm
        layer (the highest first), or ``None`` when the box looks empty."""
        from mp_gym.perception import clusters, point_cloud

        u = env.unwrapped
        box = u.world.box
        margin = 0.006
        lo = np.array([box.lower[0] + margin, box.lower[1] + margin, box.lower[2] + 0.006])
        hi = np.array([box.upper[0] - margin, box.upper[1] - margin, self.max_height])
        points = point_cloud(u.robot)
        points = points[np.all((points >= lo) & (points <= hi), axis=1)]
        found = clusters(points, lower=lo, upper=hi, min_points=12)
        if not found:
            return None
        top = max(c.top for c in found)
        layer = clusters(points, lower=(lo[0], lo[1], top - 0.015), upper=hi, min_points=4)
        return max(layer or found, key=lambda c: (c.top, c.count))

    # -- the plan ----------------------------------------------------------------------------------

    def _pick(self, env, cluster) -> list[dict]:
        c = cluster.centroid
        yaw = 90.0 if self.tries % 2 else 0.0
        grasp = np.array([c[0], c[1], cluster.top + self.approach_height])
        self.grasp_z = float(grasp[2])
        self.target = grasp
        return [
            _action(MOVE, grasp + [0, 0, self.above], preshape=OPEN, yaw=yaw),
            _action(MOVE, grasp, movement=GUARDED, preshape=CYLINDRICAL, yaw=yaw),
            _action(GRASP, preshape=CYLINDRICAL),
        ]

    def _deliver(self, env) -> list[dict]:
        u = env.unwrapped
        tray = u.world.tray
        x = self.slots[self.placed % len(self.slots)]
        spot = np.array([tray.centre[0] + x, tray.centre[1], 0.0])
        # the object's bottom hung (grasp_z - box floor) below the hand; put it 1 cm over the tray
        drop = tray.lower[2] + (self.grasp_z - u.world.box.lower[2]) + 0.01
        lift = self.target.copy()
        lift[2] = self.carry_height
        return [
            _action(TRANSPORT, lift, movement=GUARDED),
            _action(TRANSPORT, spot + [0, 0, self.carry_height], movement=FREE),
            _action(PLACE, spot + [0, 0, drop], movement=GUARDED),
            _action(RELEASE),
        ]

    def act(self, env, obs, info) -> dict:
        u = env.unwrapped
        if self.phase == "delivering" and info.get("event") in ("hardware_failure", "grasp_lost"):
            # the carried object is stuck or dropped: let go and look again
            self.queue, self.phase = [], "perceive"
            if u.factory.detector.stable():
                return _action(RELEASE)
        if self.queue:
            return self.queue.pop(0)
        if self.phase == "grasping":  # the grasp just ran
            if u.factory.detector.stable():
                self.phase = "delivering"
                self.tries = 0
                self.placed += 1
                self.queue = self._deliver(env)
            else:
                self.phase = "perceive"
                self.tries += 1
                lift = np.array(u.robot.arm.tcp_pose()[0])
                lift[2] = self.carry_height
                self.queue = [_action(RELEASE), _action(MOVE, lift, preshape=OPEN)]
            return self.queue.pop(0)
        # perceive (at the start, after a delivery or a failed grasp), the arm out of view
        tcp = np.asarray(u.robot.arm.tcp_pose()[0])
        if np.linalg.norm(tcp - self.look) > 0.03:
            return _action(MOVE, self.look, preshape=OPEN)
        cluster = self.perceive(env)
        if cluster is None:  # the box looks empty; stay (the env ends the episode when it is)
            return _action(MOVE, self.look + [0.0, 0.0, 0.01], preshape=OPEN)
        self.phase = "grasping"
        self.queue = self._pick(env, cluster)
        return self.queue.pop(0)


def planner_for(env_id: str):
    """The scripted planner of an env id."""
    if env_id.startswith("GraspRobustness"):
        return GraspPlanner()
    if env_id.startswith("BoxEmpty"):
        return VisionBoxPlanner()
    raise ValueError(f"no scripted planner for {env_id!r}; valid: GraspRobustness-*, BoxEmpty-*")
