"""Scripted planners over the Dict primitive action, the reference for the learners.

They act on the unwrapped env's Dict action (``env.unwrapped.step``-compatible dicts) and read only
what a real system has: the task's vision estimate (``info["approach"]``), the depth camera's grasp
proposal (:class:`mp_gym.wrappers.VisionProposal`, the same one the learners observe), the
abstract events of the last primitive and the grasp detector.

* :class:`GraspPlanner` (GraspRobustness): move to the estimated approach (its tilt recovered from
  the estimated direction, its yaw), grasp, transport 15 cm up.
* :class:`VisionBoxPlanner` (BoxEmpty, on an env wrapped in ``VisionProposal``): the experiments'
  vision strategy of Sec. 5.2 (:class:`mp_gym.strategies.Vision`) and their pick and place loop,
  one primitive per step.
* :class:`PushPickPlanner` (PushPick): Fig. 18's push away, then pick and place, from the task's
  perception of the objects' cluster (``info["approach"]``).

A planner is ``reset(env, info)`` then ``act(env, obs, info) -> dict`` once per step.
"""

from __future__ import annotations

import mp_gym.numerics  # noqa: F401  (first: pins the CPU-chosen kernels before NumPy loads)

import numpy as np

from mp_gym.envs.spaces import MAX_YAW_DEG, tilt_to_normalised, to_normalised
from mp_gym.vocabulary import Movement, Preshape, Primitive

_P = list(Primitive)
MOVE, TRANSPORT = _P.index(Primitive.MOVE), _P.index(Primitive.TRANSPORT)
PUSH = _P.index(Primitive.PUSH)
GRASP, RELEASE = _P.index(Primitive.GRASP), _P.index(Primitive.RELEASE)
FREE, GUARDED = list(Movement).index(Movement.FREE), list(Movement).index(Movement.GUARDED)
OPEN, CYLINDRICAL = list(Preshape).index(Preshape.OPEN), list(Preshape).index(Preshape.CYLINDRICAL)
PARALLEL = list(Preshape).index(Preshape.PARALLEL)
HOOK = list(Preshape).index(Preshape.HOOK)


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
        tilt = tilt_to_normalised(approach["direction"])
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
    """BoxEmpty with the depth camera: the experiments' vision strategy one primitive per step.

    The perception and its memory of failed grasps are the env's
    :class:`mp_gym.wrappers.VisionProposal` (the learners see the same proposal in their
    observation); this planner sequences the pick and place of :func:`mp_gym.strategies.attempt`
    around it: to the view pose, above the proposal, down guarded, grasp, lift; if held, carry to
    the tray, place, release; else release; back up. Unlike the experiments' loop, a grasp that
    did not end stable is not lifted (such a lift never held: the fingers did not close stable),
    which saves a primitive per miss. A proposal to slide an object off a wall is executed with
    :func:`mp_gym.strategies.slide_steps`, then back up and look again."""

    def reset(self, env, info) -> None:
        # (action, what to decide after its step: "grasp", "lift" or None); the action "up" is
        # made when its turn comes (from where the hand is then)
        self.queue: list[tuple[dict | str, str | None]] = []
        self.decide: str | None = None
        self.approach = None
        self.placed = 0  # objects carried to the tray: each goes to the next place

    def act(self, env, obs, info) -> dict:
        from mp_gym.strategies import (
            TRANSIT_Z,
            VIEW_POSE,
            deliver,
            env_action,
            grasped_by,
            lift,
            lifted_by,
            reach_and_grasp,
            slide_steps,
            tray_places,
        )

        u = env.unwrapped
        a = self.approach
        release = [({"primitive": RELEASE}, None), ("up", None)]
        if self.decide == "grasp":  # ``info`` is the grasp's
            held = grasped_by(env, info)
            self.queue = [(lift(*a.position[:2], a.yaw), "lift")] if held else release
        elif self.decide == "lift":  # ``info`` is the lift's
            carry = []
            if lifted_by(info):
                places = tray_places(u.world.tray)
                carry = [(d, None) for d in deliver(a.yaw, places[self.placed % len(places)])]
                self.placed += 1
            self.queue = carry + release
        self.decide = None
        if self.queue:
            action, self.decide = self.queue.pop(0)
            if action == "up":  # straight up from where the release (or the slide) left it
                x, y = u.robot.arm.tcp_pose()[0][:2]
                preshape = HOOK if a.mode == "slide" else CYLINDRICAL
                action = {"primitive": MOVE, "position": (x, y, TRANSIT_Z), "preshape": preshape}
                action["yaw"] = a.yaw
            return env_action(**action)
        view, roll = VIEW_POSE
        look = {"primitive": MOVE, "movement": FREE, "preshape": CYLINDRICAL, "yaw": roll}
        if not env.get_wrapper_attr("looked"):
            return env_action(**look, position=view)
        self.approach = a = env.get_wrapper_attr("proposal")
        if a is None:  # the box looks empty; look again (the env ends when it is)
            return env_action(**look, position=np.asarray(view) + [0.0, 0.0, 0.01])
        if a.mode == "slide":  # off a wall, then back up and look again
            first, *rest = slide_steps(a)
            self.queue = [(s, None) for s in rest] + [("up", None)]
            return env_action(**first)
        first, *rest = reach_and_grasp(a)
        self.queue = [(s, None) for s in rest]
        self.queue[-1] = (self.queue[-1][0], "grasp")
        return env_action(**first)


class PushPickPlanner:
    """PushPick: Fig. 18's two ASMs, push away then pick and place, as one primitive per step,
    from the task's perception (``info["approach"]``: the objects' cluster, its x-y bounds).

    The blocker stands at the cluster's -y end, the target at its +y end (the task's layout);
    their centres lie half their models' depth (``world.object(name)``, the objects' shapes, not
    their poses) in from those ends. The closed hand comes down beside the blocker at -x, pushes
    it ``push`` metres along +x and goes up; then the target is grasped from above, lifted,
    carried over the tray, put down until contact and released."""

    def __init__(self, push: float = 0.22, push_z: float = 0.07) -> None:
        self.push, self.push_z = push, push_z

    def reset(self, env, info) -> None:
        from mp_gym.strategies import TRANSIT_Z, deliver, env_action, tray_places

        u = env.unwrapped
        xmin, ymin, xmax, ymax = info["approach"]["bounds"]
        top = float(info["approach"]["position"][2])  # the cluster's top + the approach height

        def depth(name):
            model = u.world.object(name)
            return float(model.extent_upper[1] - model.extent_lower[1])

        x = 0.5 * (xmin + xmax)
        blocker_y = ymin + 0.5 * depth("blocker")
        target_y = ymax - 0.5 * depth("target")
        start = x - 0.5 * self.push
        place = tray_places(u.world.tray)[0]
        self.plan = [
            _action(MOVE, [start, blocker_y, TRANSIT_Z], preshape=PARALLEL),
            _action(MOVE, [start, blocker_y, self.push_z], movement=GUARDED, preshape=PARALLEL),
            _action(PUSH, [start + self.push, blocker_y, self.push_z], movement=GUARDED),
            _action(MOVE, [start + self.push, blocker_y, TRANSIT_Z], movement=GUARDED),
            _action(MOVE, [x, target_y, top], preshape=CYLINDRICAL),
            _action(GRASP, preshape=CYLINDRICAL),
            _action(TRANSPORT, [x, target_y, TRANSIT_Z], movement=GUARDED),
            *(env_action(**a) for a in deliver(0.0, place)),
            _action(RELEASE),
        ]

    def act(self, env, obs, info) -> dict:
        # after the plan: hold still where the hand is (the episode ends on delivery)
        return self.plan.pop(0) if self.plan else GraspPlanner._hold(env)


def planner_for(env_id: str):
    """The scripted planner of an env id."""
    if env_id.startswith("GraspRobustness"):
        return GraspPlanner()
    if env_id.startswith("BoxEmpty"):
        return VisionBoxPlanner()
    if env_id.startswith("PushPick"):
        return PushPickPlanner()
    raise ValueError(
        f"no scripted planner for {env_id!r}; valid: GraspRobustness-*, BoxEmpty-*, PushPick-*"
    )
