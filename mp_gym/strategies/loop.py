"""The pick and place loop of Fig. 14: a strategy's approaches attempted until it is done.

:func:`empty_box` runs the loop until the strategy is done or the attempt bound is reached, and
counts the attempts per object removed; :func:`attempt` is one approach, grasp and lift, then the
delivery to the tray if held (:func:`carry_and_place`; :func:`slide` for a slide off a wall).
Ground truth is read for the record only (objects remaining per attempt, the box emptied), never
to decide an approach.
"""

from __future__ import annotations

import numpy as np

from mp_gym.envs.spaces import PRIMITIVE_LIST
from mp_gym.strategies.actions import (
    HOOK,
    TRANSIT_Z,
    Approach,
    Arm,
    Outcome,
    deliver,
    lift,
    lifted_by,
    reach_and_grasp,
    slide_steps,
)
from mp_gym.strategies.base import Strategy

#: A grasping-pad contact this far (m) from the known box bottom and walls is an object.
BOX_TOUCH = 0.012


def attempt(arm: Arm, approach: Approach) -> Outcome:
    """Approach, grasp, lift; if held, carry to the tray, place and release; else open."""
    x, y, _ = approach.position
    yaw = approach.yaw
    if approach.mode == "slide":
        return slide(arm, approach)
    box = arm.u.world.box
    floor = box.lower[2]
    contact = None
    if approach.mode == "descend":
        arm.move((x, y, TRANSIT_Z), yaw)
        contact = arm.descend_until_contact((x, y), floor, yaw)
    steps = reach_and_grasp(approach)
    if approach.mode == "above":
        for action in steps[:-1]:
            arm.step(**action)
    info = arm.step(**steps[-1])
    # tactile: held, or a grasping pad met something that is not the known box (the fingers'
    # stop alone does not tell an object from fingers curled onto the bottom or a wall)
    detector = arm.u.factory.detector
    touched = (
        detector.stable()
        or "grasp_stable" in info["events"]
        or any(
            c[2] > floor + BOX_TOUCH and box.contains(c, BOX_TOUCH, xy_only=True)
            for c in detector.grip_contacts()
        )
    )
    info = arm.step(**lift(x, y, yaw))
    lifted = lifted_by(info)
    events = list(info["events"])
    if lifted:
        events += carry_and_place(arm, yaw)
    arm.open_and_retreat()
    arm.move((*arm.tcp()[:2], TRANSIT_Z), yaw)
    return Outcome(touched=bool(touched), lifted=bool(lifted), contact_z=contact, events=events)


def carry_and_place(arm: Arm, yaw: float) -> list[str]:
    """Carry the held object to the tray's next place and set it down until contact (Eq. 4);
    the events on the way. A grasp lost on the way (the detector's abstract ``grasp_lost``)
    ends the carry: there is nothing left to set down, and the place stays free for the next
    object (one that fell back into the box is tried again; one that fell outside is not
    delivered)."""
    events: list[str] = []
    for action in deliver(yaw, arm.next_place()):
        info = arm.step(**action)
        events += info["events"]
        if info["event"] == "grasp_lost":
            return events
    arm.placed += 1
    return events


def slide(arm: Arm, approach: Approach) -> Outcome:
    """Slide an object (:func:`~mp_gym.strategies.actions.slide_steps`), then straight up with
    the hook kept."""
    *reach, push = slide_steps(approach)
    for action in reach:
        arm.step(**action)
    info = arm.step(**push)
    arm.move((*arm.tcp()[:2], TRANSIT_Z), approach.yaw, preshape=HOOK)  # opening would kick it
    return Outcome(touched=info["event"] == "success", lifted=False, events=list(info["events"]))


class LossRecord:
    """The referee's record of where objects were lost: after every step, each object's place
    (``box``, ``tray``, ``lifted``, ``table`` or ``floor``, from the simulator's ground truth) and
    the moves onto the table or the floor, with the primitive during which they happened. For
    the record only: no strategy reads it.

    A move onto the table or the floor is a loss once the object is at rest there (``to`` is
    where it came to rest): one that only passes over a rim on its way into the tray or back
    into the box is none. :meth:`finish` decides the moves still under way when the run ends.

    An object is in the box or the tray when its centre is over the inner space, and no higher
    than the rim plus the object's largest half-extent (a bottle standing in the tray) or else
    at rest and clear of the robot (stacked on another object). Above the rims it is lifted
    (held, or on its way down), below the table top on the floor, else on the table (or a
    rim)."""

    def __init__(self, env) -> None:
        self.u = env.unwrapped
        self.lost: list[dict] = []
        world = self.u.world
        self._reach = {
            name: float(max(np.abs(o.extent_lower).max(), np.abs(o.extent_upper).max()))
            for name, o in world.objects.items()
        }
        model = self.u.model
        self._body_object = {o.body_id: name for name, o in world.objects.items()}
        # the robot's moving links: bodies not welded to the world that are not objects
        self._robot_body = model.body_weldid != 0
        self._robot_body[list(self._body_object)] = False
        self._where = self.places()
        #: moves onto the table or the floor not yet at rest: object -> the loss they would be
        self._moving: dict[str, dict] = {}

    def touching_robot(self) -> set[str]:
        """The objects in contact with one of the robot's moving links (the hand, mostly)."""
        model, data = self.u.model, self.u.data
        out = set()
        for g1, g2 in zip(data.contact.geom1.tolist(), data.contact.geom2.tolist(), strict=True):
            b1, b2 = int(model.geom_bodyid[g1]), int(model.geom_bodyid[g2])
            for obj, other in ((b1, b2), (b2, b1)):
                if obj in self._body_object and self._robot_body[other]:
                    out.add(self._body_object[obj])
        return out

    def places(self) -> dict[str, str]:
        world, data = self.u.world, self.u.data
        touching = self.touching_robot()
        out = {}
        for name in world.objects:
            pos = world.object_pose(data, name)[0]
            reach = self._reach[name]
            stacked = name not in touching and world.at_rest(data, name)
            if pos[2] < -0.05:
                out[name] = "floor"
            elif world.box.contains(pos, xy_only=True) and (
                pos[2] < world.box.upper[2] + reach or stacked
            ):
                out[name] = "box"
            elif world.tray.contains(pos, xy_only=True) and (
                pos[2] < world.tray.upper[2] + reach or stacked
            ):
                out[name] = "tray"
            elif pos[2] > max(world.box.upper[2], world.tray.upper[2]) + reach:
                out[name] = "lifted"
            else:
                out[name] = "table"
        return out

    def __call__(self, action: dict, info: dict) -> None:
        now = self.places()
        for name, place in now.items():
            was = self._where[name]
            if place != was and place in ("table", "floor") and name not in self._moving:
                during = PRIMITIVE_LIST[action["primitive"]].value
                self._moving[name] = {"object": name, "during": during, "from": was}
        self._decide(now, settled=False)
        self._where = now

    def finish(self) -> list[dict]:
        """Decide the moves still under way by where their objects are now (call it once the
        world has settled); the losses of the run."""
        self._decide(self.places(), settled=True)
        return self.lost

    def _decide(self, now: dict[str, str], *, settled: bool) -> None:
        data = self.u.data
        for name in list(self._moving):
            place = now[name]
            if place in ("table", "floor") and (settled or self.u.world.at_rest(data, name)):
                self.lost.append({**self._moving.pop(name), "to": place})
            elif place in ("box", "tray") or (settled and place == "lifted"):
                del self._moving[name]  # over a rim on its way in, or held again


def empty_box(
    env, strategy: Strategy, *, max_attempts: int = 150, max_primitives: int = 6000
) -> dict:
    """Run the pick and place loop until the strategy is done or a bound is reached.

    Returns per run: ``attempts_by_remaining`` (objects in the box when the attempts were made ->
    attempts until that number dropped), ``attempts``, ``emptied``, ``stopped`` (why it ended:
    ``strategy_done``, ``strategy_gave_up`` (:attr:`Strategy.gave_up`), ``attempt_bound`` or
    ``primitive_bound``), ``delivered`` (at rest in the tray, counted once the world has settled:
    ``PrimitiveEnv.settle``, which took ``settle_s`` simulated seconds), ``primitives``, ``lost``
    (objects that came to rest on the table or the floor, when and from where: :class:`LossRecord`)
    and ``ends`` (where each object ended). The record reads the ground truth; the strategy does
    not (but for the random-blind "person").
    """
    u = env.unwrapped
    arm = Arm(env)
    arm.observer = record = LossRecord(env)
    counts: dict[int, int] = {}
    remaining = len(u.in_box())
    current = 0
    attempts = 0
    slides = 0
    stopped = "strategy_done"
    while True:
        if attempts >= max_attempts:
            stopped = "attempt_bound"
            break
        if arm.steps >= max_primitives:
            stopped = "primitive_bound"
            break
        approach = strategy.next_approach(arm)
        if approach is None:
            stopped = "strategy_gave_up" if strategy.gave_up else "strategy_done"
            break
        outcome = attempt(arm, approach)
        strategy.feedback(approach, outcome)
        slides += approach.mode == "slide"
        if approach.always_counts or outcome.touched or outcome.lifted:
            attempts += 1
            current += 1
        now = len(u.in_box())
        if now < remaining:
            counts[remaining] = current  # levels skipped at once (two objects out) get none
            remaining, current = now, 0
    # the referee counts once the world is still: the last release may still be rolling
    settle_s = u.settle()
    lost = record.finish()
    return {
        "attempts_by_remaining": {str(k): v for k, v in sorted(counts.items(), reverse=True)},
        "attempts": attempts,
        "emptied": not u.in_box(),
        "left_in_box": len(u.in_box()),
        "delivered": len(u.resting_in_tray()),
        "stopped": stopped,
        "primitives": arm.steps,
        "slides": slides,
        "lost": lost,
        "ends": record.places(),
        "settle_s": round(settle_s, 3),
    }
