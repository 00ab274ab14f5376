"""Scripted planners over the Dict primitive action, the reference for the learners.

Both act on the unwrapped env's Dict action (``env.unwrapped.step``-compatible dicts) and read only
what a real system has: the task's vision estimate (``info["approach"]``), the depth point cloud
(:mod:`mp_gym.perception`), the abstract events of the last primitive and the grasp detector.

* :class:`GraspPlanner` (GraspRobustness): move to the estimated approach (its tilt recovered from
  the estimated direction, its yaw), grasp, transport 15 cm up.
* :class:`VisionBoxPlanner` (BoxEmpty): the experiments' vision strategy of Sec. 5.2
  (:class:`mp_gym.strategies.Vision`) and their pick and place loop, one primitive per step.

A planner is ``reset(env, info)`` then ``act(env, obs, info) -> dict`` once per step.
"""

from __future__ import annotations

import numpy as np

from mp_gym.envs.spaces import MAX_TILT_DEG, MAX_YAW_DEG, to_normalised
from mp_gym.vocabulary import Movement, Preshape, Primitive

_P = list(Primitive)
MOVE, TRANSPORT = _P.index(Primitive.MOVE), _P.index(Primitive.TRANSPORT)
GRASP, RELEASE = _P.index(Primitive.GRASP), _P.index(Primitive.RELEASE)
FREE, GUARDED = list(Movement).index(Movement.FREE), list(Movement).index(Movement.GUARDED)
OPEN, CYLINDRICAL = list(Preshape).index(Preshape.OPEN), list(Preshape).index(Preshape.CYLINDRICAL)
HOOK = list(Preshape).index(Preshape.HOOK)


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
    """BoxEmpty with the depth camera: the experiments' vision strategy
    (:class:`mp_gym.strategies.Vision`) one primitive per step: from the view pose, segment the
    box's cloud and choose a segment (it remembers failed grasps), then the pick and place of
    :func:`mp_gym.strategies.attempt`: above the segment, down guarded, grasp, lift; if held,
    carry to the tray, place, release; else release; back up. A segment against a wall that no
    grasp fits is slid off it instead (:func:`mp_gym.strategies.slide_steps`), then back up."""

    def reset(self, env, info) -> None:
        from mp_gym.strategies import Vision

        self.vision = Vision(np.random.default_rng(0))
        self.queue: list[tuple[dict, str]] = []
        self.approach = None
        self.after_lift = False

    def act(self, env, obs, info) -> dict:
        from mp_gym.strategies import (
            TRANSIT_Z,
            VIEW_POSE,
            Outcome,
            deliver,
            env_action,
            lift,
            lifted_by,
            reach_and_grasp,
            slide_steps,
        )

        u = env.unwrapped
        if self.after_lift:  # ``info`` is the lift's
            self.after_lift = False
            lifted = lifted_by(info)
            self.vision.feedback(self.approach, Outcome(touched=True, lifted=lifted))
            yaw = self.approach.yaw
            self.queue = [(a, "") for a in deliver(yaw)] if lifted else []
            self.queue += [({"primitive": RELEASE}, ""), ({}, "up")]
        if self.queue:
            action, tag = self.queue.pop(0)
            self.after_lift = tag == "lift"
            if tag == "slid":  # ``info`` is the slide's
                touched = info.get("event") == "success"
                self.vision.feedback(self.approach, Outcome(touched=touched, lifted=False))
                action, tag = self.queue.pop(0)
            if tag == "up":  # straight up from where the release (or the slide) left the hand
                x, y = u.robot.arm.tcp_pose()[0][:2]
                action = {
                    "primitive": MOVE,
                    "position": (x, y, TRANSIT_Z),
                    "preshape": HOOK if self.approach.mode == "slide" else CYLINDRICAL,
                    "yaw": self.approach.yaw,
                }
            return env_action(**action)
        view, roll = VIEW_POSE
        look = {"primitive": MOVE, "movement": FREE, "preshape": CYLINDRICAL, "yaw": roll}
        tcp = np.asarray(u.robot.arm.tcp_pose()[0])
        if np.linalg.norm(tcp - np.asarray(view)) > 0.03:
            return env_action(**look, position=view)
        from mp_gym.perception import point_cloud

        self.approach = self.vision.choose(point_cloud(u.robot), u.world.box)
        if self.approach is None:  # the box looks empty; stay (the env ends when it is)
            return env_action(**look, position=np.asarray(view) + [0.0, 0.0, 0.01])
        if self.approach.mode == "slide":  # off a wall, then look again
            first, *rest = slide_steps(self.approach)
            self.queue = [(a, "") for a in rest] + [({}, "slid"), ({}, "up")]
            return env_action(**first)
        x, y, _ = self.approach.position
        first, *rest = reach_and_grasp(self.approach)
        self.queue = [(a, "") for a in rest] + [(lift(x, y, self.approach.yaw), "lift")]
        return env_action(**first)


def planner_for(env_id: str):
    """The scripted planner of an env id."""
    if env_id.startswith("GraspRobustness"):
        return GraspPlanner()
    if env_id.startswith("BoxEmpty"):
        return VisionBoxPlanner()
    raise ValueError(f"no scripted planner for {env_id!r}; valid: GraspRobustness-*, BoxEmpty-*")
