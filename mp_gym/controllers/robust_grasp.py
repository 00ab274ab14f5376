"""The robust grasp of Sec. 4.1, Tombatossals' reactive grasp, with its fixed tunings named.

Hand frame and wrenches as in :mod:`mp_gym.controllers.grasp`.
"""

from __future__ import annotations

import math

import numpy as np

from mp_gym.controllers.base import DOWN, hand_rotation
from mp_gym.controllers.detector import GraspDetector
from mp_gym.controllers.grasp import GraspBase


class RobustGrasp(GraspBase):
    """Sec. 4.1: the reactive grasp of Tombatossals (arm, wrist F/T, tactile).

    Phases (``phase``; the sequence is kept in ``phase_log``):
      - reorient: the paper's grasp assumes the hand faces the object; an approach estimated with
        a tilt error is turned back to top-down (the arm knows gravity), its roll about the
        vertical kept, while backing off ``retreat`` m along the approach to clear the object.
      - alignment (Eq. 1): move forward until a contact, then tell from the sensors what was
        touched. The hand is held at the grasp's orientation while it moves (top-down, the roll
        kept, ``level_gain``), so its fingertips land on a flat support together, not one side
        first. The fingertip pads' readings (not the grasping pads) of both sides of the
        opposition at once, with no net torque: the support (the table), the object lies between
        the fingers or beside the hand; close. A grasping (inner) pad of one side while the wrist
        feels that contact push back along the approach (at least ``stand_ratio`` of the pad's
        reading, or ``stand_force`` N): the pad's edge stands on the object's top (a pad rubbing
        an object's side meets it across the approach); re-centre as below. Otherwise a grasping
        pad: the object is between the fingers; close. The fingertips of one side only, still
        alone after pressing on for ``probe_time``, the wrist feeling the press push back along
        the approach as for a grasping pad: a fingertip stands on the object's top (without
        that push it rubs a side, a standing bottle's or a wall's: the missed retry, as a
        re-centre towards it would press into that side); *re-centre*: back off and move
        the tool centre point ``recentre_gain`` of the way to that contact's tactile centroid
        (the object's centre lies within its radius of the contact, on either side: halving the
        distance converges where a full step would land the opposite finger on it), then go on;
        after ``max_recentres``, the missed retry rather than closing on the object's top. A
        contact felt by the wrist alone (a knuckle, a finger's back): the paper's Eq. 1,
        v = +-v_x - v_z while |T_y| > T_t (the same law on T_x along y), close once balanced.
      - sliding grasp (Eq. 2): close the fingers while keeping light contact with the support:
        v = -v_z if F_z <= -F_t, 0 if |F_z| < F_t, v_z if F_z >= F_t. Ends when the fingers stop.
        Closing from the support, F_z is read against a light press (``support_preload`` N), so
        the fingertips follow the table as the fingers flex (the contact the paper keeps): the
        landing's press (tens of N) is first eased off to it (at most ``unload_time`` s), then
        the fingers close (pressed
        hard, a fingertip sticks to the table while the others close, and the hand closes
        lopsided over a low object), and the tcp follows the fingertips down by as much as the
        flexing fingers lift them (their forward kinematics, up to ``max_follow`` m, while not
        pressing harder than the band), so they pass under a low object's equator (an 18 mm
        marker) rather than over its top.
      - finger lost: if the grasping pads of only one side touch the object when the fingers
        stop, open, move over the contact (tactile centroid, at most ``max_shift``; half the way
        along the opposition, as the object lies inside that finger, all the way across it) at
        the height where this grasp began, and retry.
      - missed: no grasping pad touches: open and retry at the next offset of ``SEARCH`` (hand
        frame, from the first attempt's centre), searching for an object beside the hand.
      - force adaptation: squeeze harder (the state's grip force, else 1.5 x the default), then
        lift ``heft`` m and check the object is still in the hand (the detector: tactile and
        finger joints). Success if so; else the missed retry while retries and time are left.

    A retry first lets go: the fingers open while the hand withdraws slowly along the approach
    (``release_speed``, at most ``release_time`` s), so a finger caught against the object does
    not drag or tip it over as the hand moves off. Retries descend fast (``fast_speed``) down to
    3 cm above the depth of the previous contact.
    A retry starts only while ``retry_time`` s are left of ``time_budget`` (set the state's
    timeout above it: the Tombatossals factory gives the robust grasp
    :data:`mp_gym.embodiments.tombatossals.ROBUST_GRASP_TIMEOUT`).
    """

    kind = "robust_grasp"

    #: lateral offsets (m, hand x and y) from the first attempt's centre, tried one per miss.
    SEARCH = ((0.0, 0.04), (0.0, -0.04), (0.04, 0.0), (-0.04, 0.0))

    # -- tunings the keyword arguments leave fixed -----------------------------------------------

    #: s: let the closing start before asking whether it ended
    SETTLE_TIME = 0.02
    #: rad/s: the fastest turn that holds the hand level while it translates
    MAX_LEVEL_RATE = 0.5
    #: m/s: servo speed of the reorient and regrasp moves
    REPOSITION_SPEED = 0.1
    #: m/s: servo speed of a re-centre (shorter, next to the object)
    RECENTRE_SPEED = 0.05
    #: m, rad: a servo move has arrived within these position and orientation errors
    ARRIVE_DISTANCE = 0.003
    ARRIVE_ANGLE = 0.01
    #: s: a servo move that has not arrived by then begins the descent anyway
    REPOSITION_TIMEOUT = 3.0
    #: s and m: a servo move whose error (position, plus the orientation's at
    #: ARRIVE_DISTANCE / ARRIVE_ANGLE m per rad) has not shrunk by STALL_PROGRESS in STALL_TIME
    #: is blocked (the hand pressed on an object or a wall, measured at 100-200 N): it begins
    #: the descent from there, as the timeout would, without pressing on for seconds
    STALL_TIME = 0.3
    STALL_PROGRESS = 0.001
    #: m/s: servo speed of the heft
    HEFT_SPEED = 0.04
    #: m: the heft has arrived within this distance of its goal
    HEFT_TOLERANCE = 0.002
    #: s: the heft checks the hold by then even if it has not arrived
    HEFT_TIMEOUT = 1.5
    #: N: a one-sided fingertip press is probed further only while the wrist reads less
    PROBE_MAX_FORCE = 40.0
    #: share of the approach speed at which a one-sided fingertip contact is pressed on
    PROBE_SPEED_RATIO = 0.2
    #: s: Eq. 1's alignment on a wrist-only contact stops correcting after this long
    ALIGNMENT_TIME = 4.0
    #: share of the approach speed at which Eq. 1's alignment keeps moving forward
    ALIGNMENT_ADVANCE_RATIO = 0.5
    #: m: a retry's fast descent slows to the approach speed this far above the last contact
    FAST_MARGIN = 0.03
    #: m/s: Eq. 2's v_z, off the support (and towards it from the light press)
    SLIDE_SPEED = 0.02
    #: m/s per N and m/s: easing the landing's press off the support, the harder the faster
    UNLOAD_GAIN = 0.01
    UNLOAD_MAX_SPEED = 0.05
    #: 1/s and m/s: the tcp following the flexing fingertips down on the support
    FOLLOW_GAIN = 5.0
    FOLLOW_MAX_SPEED = 0.05
    #: finger lost: the share of the contact's offset along the opposition not moved (the object
    #: lies inside the touching finger)
    OPPOSITION_HOLDBACK = 0.5

    def __init__(
        self,
        robot,
        *,
        detector: GraspDetector,
        torque_threshold: float = 0.08,
        force_z_threshold: float = 2.0,
        lateral_speed: float = 0.03,
        max_retries: int = 4,
        max_recentres: int = 5,
        recentre_gain: float = 0.5,
        max_travel: float = 0.30,
        max_shift: float = 0.04,
        retreat: float = 0.02,
        backoff: float = 0.015,
        heft: float = 0.02,
        fast_speed: float = 0.10,
        probe_time: float = 0.06,
        time_budget: float = 24.0,
        retry_time: float = 5.0,
        support_preload: float = 3.0,
        unload_time: float = 0.4,
        max_follow: float = 0.015,
        stand_ratio: float = 0.5,
        stand_force: float = 15.0,
        release_speed: float = 0.02,
        release_time: float = 1.5,
        level_gain: float = 4.0,
        **kwargs,
    ) -> None:
        super().__init__(robot, **kwargs)
        self.detector = detector
        self.support_preload = support_preload
        self.unload_time = unload_time
        self.max_follow = max_follow
        self.stand_ratio = stand_ratio
        self.stand_force = stand_force
        self.release_speed = release_speed
        self.release_time = release_time
        self.level_gain = level_gain
        self.torque_threshold = torque_threshold
        self.force_z_threshold = force_z_threshold
        self.lateral_speed = lateral_speed
        self.max_retries = max_retries
        self.max_recentres = max_recentres
        self.recentre_gain = recentre_gain
        self.max_travel = max_travel
        self.max_shift = max_shift
        self.retreat = retreat
        self.backoff = backoff
        self.heft = heft
        self.fast_speed = fast_speed
        self.probe_ticks = robot.ticks(probe_time)
        self._settle_ticks = robot.ticks(self.SETTLE_TIME)
        self.time_budget = time_budget
        self.retry_time = retry_time
        self.retries = 0
        self.recentres = 0
        self.alignments = 0  # control ticks spent correcting (read by tests and timelines)
        self.phase_log: list[str] = []
        self._v = np.zeros(6)
        self._phase_ticks = 0
        self._ticks = 0
        self._best_error = math.inf  # a servo move's smallest error so far (stall watch)
        self._best_tick = 0  # the phase tick when it was last beaten by STALL_PROGRESS
        self._stall_ticks = robot.ticks(self.STALL_TIME)
        self._misses = 0
        self._probe = 0  # ticks since a one-sided fingertip contact began
        self._goal_pos = np.zeros(3)
        self._goal_rot = np.eye(3)
        self._level_rot = np.eye(3)  # the grasp's orientation: top-down, the estimate's roll
        self._err = np.zeros(3)
        self._centre = np.zeros(3)  # first attempt's tcp at the start of its descent
        self._safe = np.zeros(3)  # where the first descent began (free space above the object)
        self._depth: float | None = None  # travel of the last contact, from the safe height
        self._on_support = False
        self._after = ""  # what the running servo phase leads to
        self._closing = False  # sliding grasp: the fingers were told to close
        self._closing_tick = 0  # the sliding grasp's tick when they were
        self._released = True  # regrasp: the hand has let go (opened) before moving off
        self._tip0 = 0.0  # the pads' advance beyond the tcp when the closing began
        self._depth0 = 0.0  # tcp travel (from the safe height) when the closing began

    # -- sensing ---------------------------------------------------------------------------------

    def _sides(self, pads, which: int, threshold: float) -> list[bool]:
        """Per side of the opposition: does one of its fingers read ``threshold`` N on its
        grasping pads (``which`` 0) or fingertip pads (1)?"""
        return [any(pads[f][which] >= threshold for f in side) for side in self.detector.sides]

    def _centroid(self, fingers) -> np.ndarray | None:
        """Force-weighted tactile centroid (world) of the fingers' contacts, None if none."""
        tactile = self.robot.sensors.tactile()
        points, weights = [], []
        for name in fingers:
            force, c = tactile[name]
            if force >= self.detector.min_force and np.all(np.isfinite(c)):
                points.append(c)
                weights.append(force)
        if not points:
            return None
        return np.average(np.array(points), axis=0, weights=weights)

    def _tip_advance(self) -> float:
        """How far (m) the finger pads reach beyond the tcp along the approach: per side its
        farthest pad, the mean of the sides (the fingers' forward kinematics)."""
        pos, rot = self.robot.arm.tcp_pose()
        centres = self.robot.hand.pad_centres()
        reach = [
            max(float(np.dot(centres[f] - pos, rot[:, 2])) for f in side)
            for side in self.detector.sides
        ]
        return sum(reach) / len(reach)  # np.mean's sum for fewer than 8 values, in plain floats

    def _lateral(self, point: np.ndarray) -> np.ndarray:
        """The part of ``point - tcp`` across the approach axis (world)."""
        pos, rot = self.robot.arm.tcp_pose()
        offset = point - pos
        return offset - np.dot(offset, rot[:, 2]) * rot[:, 2]

    # -- phases ----------------------------------------------------------------------------------

    def _hand_twist(self, vx: float, vy: float, vz: float) -> None:
        """Translate in hand axes, the hand held at the grasp's orientation (top-down, the roll
        kept): a level hand lands all its fingertips on a flat support at once."""
        rot = self.robot.arm.tcp_pose_views()[1]
        err = self._orientation_error(rot, self._level_rot, self._err)
        w = self._v[3:]
        np.dot(rot.T, err, out=w)  # world -> hand axes
        w *= self.level_gain
        norm = math.sqrt(w.dot(w))
        if norm > self.MAX_LEVEL_RATE:
            w *= self.MAX_LEVEL_RATE / norm
        self._v[:3] = (vx, vy, vz)
        self.robot.arm.set_twist(self._v, "hand")

    def _enter(self, phase: str) -> None:
        self.phase = phase
        self._phase_ticks = 0
        self._best_error = math.inf
        self.phase_log.append(phase)

    def _stalled(self, dist: float, ang: float) -> bool:
        """Whether the running servo move has stopped closing in on its goal (``STALL_TIME``)."""
        error = dist + ang * (self.ARRIVE_DISTANCE / self.ARRIVE_ANGLE)
        if error < self._best_error - self.STALL_PROGRESS:
            self._best_error = error
            self._best_tick = self._phase_ticks
        return self._phase_ticks - self._best_tick > self._stall_ticks

    def _elapsed(self) -> float:
        return self._ticks * self.robot.control_period

    def start(self) -> None:
        super().start()
        self.phase_log.append("preshape")

    def tick(self) -> None:
        if self.completed or self.fault:
            return
        self._phase_ticks += 1
        self._ticks += 1
        hand = self.robot.hand
        period = self.robot.control_period
        if self.phase == "preshape":
            if self.hand_ready():
                pos, rot = self.robot.arm.tcp_pose()
                self._goal_rot = hand_rotation(DOWN, None, rot)
                self._level_rot = self._goal_rot.copy()
                self._goal_pos = pos - self.retreat * rot[:, 2]
                self._after = "first"
                self._enter("reorient")
            return
        if self.phase == "regrasp" and not self._released:
            # let go before moving off: the opening fingers withdraw slowly from where they
            # closed, so a finger caught against the object does not drag or tip it
            if hand.is_settled() or self._phase_ticks * period > self.release_time:
                self._released = True
                self._phase_ticks = 0
                self._best_error = math.inf
            else:
                self._hand_twist(0.0, 0.0, -self.release_speed)
                return
        if self.phase in ("reorient", "regrasp", "recentre"):
            speed = self.RECENTRE_SPEED if self.phase == "recentre" else self.REPOSITION_SPEED
            dist, ang = self.servo_to(self._goal_pos, self._goal_rot, speed)
            arrived = dist < self.ARRIVE_DISTANCE and ang < self.ARRIVE_ANGLE
            stalled = self._stalled(dist, ang)
            timed_out = self._phase_ticks * period > self.REPOSITION_TIMEOUT
            if ((arrived or stalled) and hand.is_settled()) or timed_out:
                self._begin_descent()
            return
        if self.phase == "alignment":
            self._alignment()
            return
        if self.phase == "sliding_grasp":
            self._sliding_grasp()
            return
        if self.phase == "force_adaptation":
            if hand.is_settled() and self._phase_ticks > self._settle_ticks:
                pos, rot = self.robot.arm.tcp_pose()
                self._goal_pos = pos - self.heft * rot[:, 2]
                self._goal_rot = rot.copy()
                self._enter("heft")
            return
        if self.phase == "heft":
            dist, _ = self.servo_to(self._goal_pos, self._goal_rot, self.HEFT_SPEED)
            if dist < self.HEFT_TOLERANCE or self._phase_ticks * period > self.HEFT_TIMEOUT:
                self.robot.arm.stop()
                if self._still_held() or not self._retry("missed"):
                    self.finish()

    def _begin_descent(self) -> None:
        self.robot.arm.stop()
        self.force.reset()
        self.block.reset()
        pos, rot = self.robot.arm.tcp_pose()
        self._start[:] = pos
        self._axis[:] = rot[:, 2]
        if self._after == "first":
            self._safe[:] = pos
            self._centre[:] = pos
        self._probe = 0
        self._on_support = False
        self._enter("alignment")

    def _alignment(self) -> None:
        wrench = self.force.read()
        pads = self.detector.pads()
        grip = self._sides(pads, 0, self.contact_force)
        tips = self._sides(pads, 1, self.contact_force)
        travel = self.forward_travel()
        if any(grip) and not all(grip):
            # one side's grasping pad: on the object's side (it stands between the fingers), or
            # the pad's edge standing on the object's top, the wrist then feeling the contact
            # push back along the approach about as hard as the pad reads it
            side = self.detector.sides[grip.index(True)]
            pad = sum(pads[f][0] for f in side)
            push = -float(wrench[2])
            stands = push >= self.force_z_threshold and (
                push >= self.stand_ratio * pad or push >= self.stand_force
            )
            if stands and self.recentres < self.max_recentres and self._recentre(side):
                return
        if any(grip):  # a grasping pad on the object: it stands between the fingers
            self._close()
            return
        if all(tips):  # every fingertip side on one surface at once: the support
            self._on_support = True
            self._close()
            return
        if any(tips):
            self._probe += 1
            pressed = float(np.linalg.norm(wrench[:3]))
            if self._probe <= self.probe_ticks and pressed < self.PROBE_MAX_FORCE:
                self._hand_twist(0.0, 0.0, self.PROBE_SPEED_RATIO * self.approach_speed)
                return
            side = self.detector.sides[tips.index(True)]
            # a fingertip on an object's top bears the press: the wrist feels it push back
            # along the approach; one on a side (a tall object's, a wall's) does not, and a
            # re-centre towards it would press into that side (a bottle tipped over a wall)
            tip = sum(pads[f][1] for f in side)
            push = -float(wrench[2])
            on_top = push >= self.force_z_threshold and (
                push >= self.stand_ratio * tip or push >= self.stand_force
            )
            if on_top and self.recentres < self.max_recentres and self._recentre(side):
                return
            # still standing on the object's top, or beside its side: closing now would push
            # it over
            self.robot.arm.stop()
            if not self._retry("missed"):
                self._close()
            return
        self._probe = 0
        if float(np.linalg.norm(wrench[:3])) >= self.WRIST_CONTACT_FORCE:  # felt by the wrist alone
            t_x, t_y = wrench[3], wrench[4]
            big_y = abs(t_y) > self.torque_threshold
            big_x = abs(t_x) > self.torque_threshold
            aligning = self._phase_ticks * self.robot.control_period < self.ALIGNMENT_TIME
            if (big_x or big_y) and aligning:
                self.alignments += 1
                vx = np.sign(t_y) * self.lateral_speed if big_y else 0.0
                vy = -np.sign(t_x) * self.lateral_speed if big_x else 0.0
                self._hand_twist(vx, vy, -self.ALIGNMENT_ADVANCE_RATIO * self.approach_speed)
                return
            self._close()
            return
        if travel >= self.max_travel:
            self._close()
            return
        fast = self._depth is not None and self._travel_from_safe() < self._depth - self.FAST_MARGIN
        self._hand_twist(0.0, 0.0, self.fast_speed if fast else self.approach_speed)

    def _travel_from_safe(self) -> float:
        pos, _ = self.robot.arm.tcp_pose_views()  # read at once: no copy
        return float(np.dot(pos - self._safe, self._axis))

    def _recentre(self, side) -> bool:
        """Move the tcp over the tactile centroid of ``side``'s contact (an object's top under
        those fingertips), backing off ``backoff`` m first. False if no centroid."""
        point = self._centroid(side)
        if point is None:
            return False
        self.recentres += 1
        self.alignments += 1
        self._depth = self._travel_from_safe()
        pos, rot = self.robot.arm.tcp_pose()
        step = self.recentre_gain * self._lateral(point)
        self._goal_pos = pos + step - self.backoff * rot[:, 2]
        self._goal_rot = self._level_rot.copy()
        self._after = "recentre"
        self._enter("recentre")
        return True

    def _close(self) -> None:
        self.robot.arm.stop()
        self._depth = self._travel_from_safe()
        self._closing = False
        self._enter("sliding_grasp")
        if not self._on_support:
            self._start_closing()

    def _start_closing(self) -> None:
        self._closing = True
        self._closing_tick = self._phase_ticks
        self._depth0 = self._travel_from_safe()
        self._tip0 = self._tip_advance()
        self.robot.hand.close()

    def _sliding_grasp(self) -> None:
        """Eq. 2. On the support, the band is centred on a light press (``support_preload``):
        the landing's press is first eased off to it, then the fingers close while the tcp
        follows them down by as much as flexing lifts their pads (their kinematics), so the
        fingertips stay on the support and pass under a low object's equator."""
        hand = self.robot.hand
        period = self.robot.control_period
        f_z = self.force.read()[2] + (self.support_preload if self._on_support else 0.0)
        thr = self.force_z_threshold
        if f_z <= -thr:
            # pressing harder than the band: back off; from the support the harder the faster,
            # to ease the landing's press (tens of N) off quickly
            if self._on_support:
                v = -min(self.UNLOAD_MAX_SPEED, self.UNLOAD_GAIN * (-f_z - thr))
            else:
                v = -self.SLIDE_SPEED
        elif f_z >= thr:
            v = self.SLIDE_SPEED
        else:
            v = 0.0
        if self._on_support:
            if not self._closing:
                if f_z > -thr or self._phase_ticks * period > self.unload_time:
                    self._start_closing()
            elif f_z > -thr:  # not pressing harder than the band: follow the tips down
                want = self._depth0 + min(self._tip0 - self._tip_advance(), self.max_follow)
                follow = self.FOLLOW_GAIN * (want - self._travel_from_safe())
                v += float(np.clip(follow, -self.FOLLOW_MAX_SPEED, self.FOLLOW_MAX_SPEED))
        if v != 0.0:
            self._hand_twist(0.0, 0.0, v)
        else:
            self.robot.arm.stop()
        if (
            self._closing
            and hand.is_settled()
            and self._phase_ticks - self._closing_tick > self._settle_ticks
        ):
            self.robot.arm.stop()
            self._check_fingers()

    def _check_fingers(self) -> None:
        pads = self.detector.pads()
        grip = self._sides(pads, 0, self.detector.min_force)
        held = all(grip) and self.robot.hand.aperture() > self.detector.min_aperture
        if held:
            self.robot.hand.close(self.adapted_force())
            self._enter("force_adaptation")
            return
        if any(grip):
            side = self.detector.sides[grip.index(True)]
            if self._retry("finger_lost", side):
                return
        elif self._retry("missed"):
            return
        # no retry left: squeeze what there is and let the heft tell
        self.robot.hand.close(self.adapted_force())
        self._enter("force_adaptation")

    def _still_held(self) -> bool:
        """After the heft: the object is in the hand (the detector: both sides in contact,
        the hand not closed on itself)."""
        return self.detector.stable()

    def _retry(self, why: str, side=()) -> bool:
        """Open and try again from the height where the grasp began. Finger lost: over the
        contact of ``side``; missed: at the next ``SEARCH`` offset. False when no retry is left
        (count, or the time for one more)."""
        if self.retries >= self.max_retries:
            return False
        if self._elapsed() > self.time_budget - self.retry_time:
            return False
        pos, rot = self.robot.arm.tcp_pose()
        if why == "finger_lost":
            point = self._centroid(side)
            lateral = self._lateral(point) if point is not None else np.zeros(3)
            # the touching finger's inner pad met the object's near side, so along the
            # opposition the object lies inside that finger: half the way; across it (hand y)
            # the other side's fingers swept by it: all the way over the contact
            lateral -= self.OPPOSITION_HOLDBACK * np.dot(lateral, rot[:, 0]) * rot[:, 0]
            norm = float(np.linalg.norm(lateral))
            if norm > self.max_shift:
                lateral *= self.max_shift / norm
            target = pos + lateral
        else:
            if self._misses >= len(self.SEARCH):
                return False
            dx, dy = self.SEARCH[self._misses]
            self._misses += 1
            target = self._centre + dx * rot[:, 0] + dy * rot[:, 1]
        self.retries += 1
        # back to the safe height along the approach, over the new target
        up = np.dot(target - self._safe, rot[:, 2])
        self._goal_pos = target - up * rot[:, 2]
        self._goal_rot = self._level_rot.copy()
        self.robot.hand.preshape(self.preshape, self.pregrasp_size)
        self.phase_log.append(why)
        self._after = "regrasp"
        self._released = False
        self._enter("regrasp")
        return True
