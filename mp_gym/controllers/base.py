"""What every reactive controller shares: a start, a tick per control period, an end.

Controllers see MuJoCo only through the robot interfaces (:mod:`mp_gym.robot`). A controller
reports ``completed`` when it reached its goal and ``fault`` (a sentence) when it cannot go on;
the factory's conditions turn those into the abstract events ``success`` and ``hardware_failure``.
"""

from __future__ import annotations

import math

import numpy as np

from mp_gym.robot.arm import OrientationError

#: Hand frame: z is the approach direction (out of the palm), x the fingers' opposition axis.
DOWN = np.array([0.0, 0.0, -1.0])


def _cross(a, b) -> np.ndarray:
    """``np.cross`` of two 3-vectors: the same products and differences, so bitwise the same
    result, without its array plumbing (10 us a call, several per motion start)."""
    a0, a1, a2 = (float(v) for v in a)
    b0, b1, b2 = (float(v) for v in b)
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def hand_rotation(approach, yaw_deg: float | None, current: np.ndarray) -> np.ndarray:
    """Rotation (world, 3x3) of a hand pointing along ``approach`` (hand z).

    ``yaw_deg`` turns the hand about its approach axis from the world-x reference; ``None``
    keeps the current hand x axis (projected), so a motion without a yaw does not spin the hand.
    """
    z = np.asarray(approach if approach is not None else DOWN, dtype=float)
    z = z / np.linalg.norm(z)
    if yaw_deg is None:
        ref = current[:, 0]
    else:
        ref = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = ref - np.dot(ref, z) * z
    if np.linalg.norm(x) < 1e-6:  # current x along the approach: any perpendicular will do
        x = _cross(z, [0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    if yaw_deg is not None:
        angle = math.radians(yaw_deg)
        x = math.cos(angle) * x + math.sin(angle) * _cross(z, x)
    rot = np.empty((3, 3))
    rot[:, 0], rot[:, 1], rot[:, 2] = x, _cross(z, x), z
    return rot


class Controller:
    """Base of the reactive controllers: ``name`` is what traces report (``<robot>.<controller>``).

    Subclasses implement :meth:`start` and :meth:`tick`; :meth:`end` holds the arm.
    ``phase`` names the sub-controller now acting (recorded in timelines).
    """

    kind = "controller"

    def __init__(self, robot) -> None:
        self.robot = robot
        self.name = f"{robot.spec.name}.{self.kind}" if robot is not None else self.kind
        self.completed = False
        self.fault: str | None = None
        self.phase = ""
        self._twist = np.zeros(6)
        self._lin, self._ang = self._twist[:3], self._twist[3:]  # views, made once
        self._orientation_error = OrientationError()

    def start(self) -> None:
        """Begin from the robot's present state."""

    def tick(self) -> None:
        """Set the commands for the next control period."""

    def end(self) -> None:
        self.robot.arm.stop()

    # -- helpers ---------------------------------------------------------------------------------

    def finish(self) -> None:
        self.completed = True
        self.robot.arm.stop()

    def give_up(self, reason: str) -> None:
        self.fault = reason
        self.robot.arm.stop()

    def servo_to(
        self,
        pos_target: np.ndarray,
        rot_target: np.ndarray | None,
        max_speed: float,
        *,
        gain: float = 5.0,
        rot_gain: float = 4.0,
        max_rot_speed: float = 1.5,
        extra: np.ndarray | None = None,
    ) -> tuple[float, float]:
        """Command a twist towards the pose target (Eq. 3: v = x_target - x, bounded).

        A proportional law on the position error moves the tool centre point on a straight line;
        ``extra`` (world linear velocity) is added, e.g. an obstacle's repulsion.
        Returns the position error (m) and the orientation error (rad).
        """
        pos, rot = self.robot.arm.tcp_pose_views()
        twist, lin, angular = self._twist, self._lin, self._ang
        # math.sqrt(x.dot(x)) is np.linalg.norm(x) for a vector, without its per-call overhead
        np.subtract(pos_target, pos, out=lin)
        dist = math.sqrt(lin.dot(lin))
        lin *= gain
        if extra is not None:
            lin += extra
        speed = math.sqrt(lin.dot(lin))
        if speed > max_speed:
            lin *= max_speed / speed
        ang = 0.0
        if rot_target is not None:
            self._orientation_error(rot, rot_target, angular)
            ang = math.sqrt(angular.dot(angular))
            angular *= rot_gain
            if ang * rot_gain > max_rot_speed:
                angular *= max_rot_speed / (ang * rot_gain)
        else:
            angular[:] = 0.0
        self.robot.arm.set_twist(twist, "world")
        return dist, ang

    def move_along(self, direction_world: np.ndarray, speed: float) -> None:
        """Command a pure translation along a world direction (orientation held)."""
        lin = self._lin
        lin[:] = direction_world
        lin *= speed
        self._ang[:] = 0.0
        self.robot.arm.set_twist(self._twist, "world")


class ForceWatch:
    """The wrist force relative to its value at the start (the hand's and a held object's weight
    are tared away, as the wrist reads them even with gravity compensation)."""

    def __init__(self, robot) -> None:
        self.robot = robot
        self.available = "wrist_ft" in robot.capabilities
        self.tare = np.zeros(6)
        self.value = np.zeros(6)

    def reset(self) -> None:
        if self.available:
            self.tare[:] = self.robot.sensors.wrench("hand")

    def read(self) -> np.ndarray:
        """The tared wrench (6,) in the hand frame: force N, torque Nm."""
        if self.available:
            np.subtract(self.robot.sensors.wrench("hand"), self.tare, out=self.value)
        return self.value

    def force(self) -> float:
        if not self.available:
            return 0.0
        f = self.read()[:3]
        return math.sqrt(f.dot(f))

    def pressing_harder(self) -> bool:
        """Whether the contact force now exceeds the one at the tare: a change that only eases a
        press the motion began with (leaving a support the hand was pushed onto) is not."""
        f, t = self.value[:3], self.tare[:3]
        return bool(f.dot(f) + 2.0 * f.dot(t) > 0.0)  # |f + t| > |t|: f = reading - tare


class ArmEffortWatch:
    """The external force on the hand estimated from the arm's own servos (proprioception).

    The arm is position-servoed: a load on the hand shows in the servo efforts (the motor
    currents), tau = J^T F. The change since :meth:`reset` (the hand's and a held object's weight
    tared away) is solved for the wrench by least squares on the tcp Jacobian. Measured on Melfa
    in free descent at 4 cm/s holding the can: the estimate along the descent stays within
    0.5 N; on touching the table it passes 4 N within two control ticks.
    """

    def __init__(self, robot) -> None:
        self.robot = robot
        self._tare = robot.arm.joint_efforts()
        self._delta = np.zeros_like(self._tare)
        self._force = np.zeros(3)

    def reset(self) -> None:
        self._tare[:] = self.robot.arm.joint_efforts()

    def force(self) -> np.ndarray:
        """External force (3,) on the hand, world axes (N)."""
        arm = self.robot.arm
        np.subtract(arm.joint_efforts(), self._tare, out=self._delta)
        np.negative(arm.wrench_from_efforts(self._delta)[:3], out=self._force)
        return self._force  # the servos push against the load: the negated solution


class BlockWatch:
    """Proprioceptive contact: the tool centre point stops although a motion is commanded.

    Embodiments without a wrist F/T sensor (Melfa) detect contact this way, from the arm's joint
    encoders through the forward kinematics.
    """

    def __init__(self, robot, *, duration: float = 0.06, ratio: float = 0.25) -> None:
        self.robot = robot
        self.ticks = robot.ticks(duration)
        self.ratio = ratio
        self._last = np.zeros(3)
        self._moved = np.zeros(3)
        self._count = 0

    def reset(self) -> None:
        self._last[:] = self.robot.arm.tcp_position()
        self._count = 0

    def blocked(self, commanded_speed: float) -> bool:
        """True once the tcp has moved less than ``ratio`` of the commanded distance for
        ``duration`` seconds of control periods in a row."""
        pos, _ = self.robot.arm.tcp_pose_views()  # read at once: no copy
        delta = np.subtract(pos, self._last, out=self._moved)
        moved = math.sqrt(delta.dot(delta))
        self._last[:] = pos
        expected = commanded_speed * self.robot.control_period
        self._count = self._count + 1 if moved < self.ratio * expected else 0
        return self._count >= self.ticks
