"""The arm interface over MuJoCo: Cartesian velocity control through the tcp Jacobian.

A commanded twist is turned into joint velocities by damped least squares on
``mujoco.mj_jacSite`` at the tcp site (redundancy resolved towards a rest posture in the null
space), integrated into the targets of the arm's joint position servos every control tick, with
the targets kept inside the joint ranges and a bounded lead over the measured joints (so a blocked
arm pushes with a bounded force instead of winding up). Everything the tick touches is
preallocated here; the tick itself allocates (almost) nothing.
"""

from __future__ import annotations

import math
from typing import ClassVar

import mujoco
import numpy as np

from mp_gym.errors import ParameterError, UnknownNameError, choices
from mp_gym.robot.spec import RobotSpec

# The tick's products and reductions called as ndarray.dot and the ufuncs' reduce: the same C
# functions as np.dot and ndarray.max, bit for bit, without np.dot's Python-level dispatcher
# and max's wrapper in numpy._core._methods (0.2 us a call; a Cartesian tick makes four).
_max = np.maximum.reduce

_OBJ_WHAT = {
    mujoco.mjtObj.mjOBJ_JOINT: "joint",
    mujoco.mjtObj.mjOBJ_ACTUATOR: "actuator",
    mujoco.mjtObj.mjOBJ_SITE: "site",
    mujoco.mjtObj.mjOBJ_SENSOR: "sensor",
    mujoco.mjtObj.mjOBJ_CAMERA: "camera",
    mujoco.mjtObj.mjOBJ_BODY: "body",
    mujoco.mjtObj.mjOBJ_KEY: "keyframe",
}
_OBJ_COUNT = {
    mujoco.mjtObj.mjOBJ_JOINT: "njnt",
    mujoco.mjtObj.mjOBJ_ACTUATOR: "nu",
    mujoco.mjtObj.mjOBJ_SITE: "nsite",
    mujoco.mjtObj.mjOBJ_SENSOR: "nsensor",
    mujoco.mjtObj.mjOBJ_CAMERA: "ncam",
    mujoco.mjtObj.mjOBJ_BODY: "nbody",
    mujoco.mjtObj.mjOBJ_KEY: "nkey",
}


def name_id(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str) -> int:
    """Id of the model element ``name`` of type ``obj``; an error naming the valid ones if none."""
    i = mujoco.mj_name2id(model, obj, name)
    if i < 0:
        n = getattr(model, _OBJ_COUNT[obj])
        valid = [mujoco.mj_id2name(model, obj, k) or f"#{k}" for k in range(n)]
        raise UnknownNameError(choices(name, valid, _OBJ_WHAT[obj]))
    return i


def as_index(ids: np.ndarray) -> slice | np.ndarray:
    """A slice where ``ids`` are contiguous and increasing (cheaper to index), else the array."""
    ids = np.asarray(ids, dtype=np.intp)
    if ids.size and np.array_equal(ids, np.arange(ids[0], ids[0] + ids.size)):
        return slice(int(ids[0]), int(ids[0]) + ids.size)
    return ids


class OrientationError:
    """:func:`orientation_error` with scratch buffers of its own, writing into ``out``: no
    allocation per call (a control tick's)."""

    def __init__(self) -> None:
        self._prod = np.empty((3, 3))
        self._flat = self._prod.reshape(9)
        self._quat = np.empty(4)

    def __call__(self, rot: np.ndarray, rot_target: np.ndarray, out: np.ndarray) -> np.ndarray:
        """``rot``, ``rot_target``: 3x3 world rotations; ``out``: (3,)."""
        if not rot.flags.c_contiguous:
            rot = np.ascontiguousarray(rot)
        if not rot_target.flags.c_contiguous:
            rot_target = np.ascontiguousarray(rot_target)
        mujoco.mju_mulMatMatT(self._prod, rot_target, rot)  # rot_target @ rot.T
        mujoco.mju_mat2Quat(self._quat, self._flat)
        mujoco.mju_quat2Vel(out, self._quat, 1.0)
        return out


def orientation_error(rot: np.ndarray, rot_target: np.ndarray) -> np.ndarray:
    """Rotation vector (3,) in world axes taking ``rot`` to ``rot_target`` (both 3x3 world)."""
    return OrientationError()(
        np.ascontiguousarray(rot, dtype=float),
        np.ascontiguousarray(rot_target, dtype=float),
        np.empty(3),
    )


class Arm:
    """Cartesian and joint control of a robot arm, configured by a :class:`RobotSpec`.

    Args:
        model, data: the MuJoCo model and data the robot lives in.
        spec: names of the arm joints, their servos and the tcp site.
        max_linear_speed: bound on the tcp's linear speed (m/s).
        max_angular_speed: bound on the tcp's angular speed (rad/s).
        max_joint_speed: bound on every joint speed (rad/s); joint velocities are scaled together.
        damping: damped-least-squares damping (m, rad).
        null_gain: pull (1/s) towards the rest posture in the Jacobian's null space.
        max_lead: largest distance (rad) of a servo target from its measured joint.
        limit_margin: servo targets stay this far (rad) inside the joint ranges.
    """

    #: What the servo loop carries between ticks (:mod:`mp_gym.robot.state`)
    EPISODE_STATE: ClassVar[tuple[str, ...]] = ("_target", "_twist", "_mode")

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        spec: RobotSpec,
        *,
        max_linear_speed: float = 0.3,
        max_angular_speed: float = 1.5,
        max_joint_speed: float = 1.5,
        damping: float = 0.01,
        null_gain: float = 1.0,
        max_lead: float = 0.05,
        limit_margin: float = 0.01,
    ) -> None:
        self.model = model
        self.data = data
        jnt = np.array([name_id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in spec.arm_joints])
        act = np.array(
            [name_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in spec.arm_actuators]
        )
        if len(jnt) != len(act):
            raise ParameterError(
                f"{spec.name}: {len(jnt)} arm joints but {len(act)} arm actuators; "
                "they must pair up, base first"
            )
        self.n = len(jnt)
        self._qadr = as_index(model.jnt_qposadr[jnt])
        self._dadr = as_index(model.jnt_dofadr[jnt])
        self._act = as_index(act)
        self._site = name_id(model, mujoco.mjtObj.mjOBJ_SITE, spec.tcp_site)
        self._lo = model.jnt_range[jnt, 0] + limit_margin
        self._hi = model.jnt_range[jnt, 1] - limit_margin
        self.joint_range = model.jnt_range[jnt].copy()
        self._range_lo, self._range_hi = (
            self.joint_range[:, 0].copy(),
            self.joint_range[:, 1].copy(),
        )
        self.max_linear_speed = float(max_linear_speed)
        self.max_angular_speed = float(max_angular_speed)
        self.max_joint_speed = float(max_joint_speed)
        self._lambda2 = float(damping) ** 2
        self._null_gain = float(null_gain)
        self._max_lead = float(max_lead)
        key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, spec.home_key)
        self.rest = (model.key_qpos[key] if key >= 0 else model.qpos0)[self._qadr].copy()

        # preallocated buffers of the tick
        nv = model.nv
        self._jac_full = np.zeros((6, nv))
        self._jacp = self._jac_full[:3]  # C-contiguous views that mj_jacSite fills
        self._jacr = self._jac_full[3:]
        self._jac = self._jac_full[:, self._dadr]  # the arm's columns (a view where contiguous)
        if not isinstance(self._dadr, slice) or not isinstance(self._qadr, slice):
            raise ParameterError(f"{spec.name}: arm joints must have consecutive dofs, base first")
        self._jjt = np.zeros((6, 6))
        self._jjt_w, self._b_w, self._w = np.zeros((6, 6)), np.zeros(6), np.zeros(6)
        self._tiny_eye = np.eye(6) * 1e-12
        self._damp_eye = np.eye(6) * self._lambda2
        self._buf = np.zeros(self.n)
        self._b = np.zeros(6)
        self._x = np.zeros(6)
        self._z = np.zeros(self.n)
        self._qdot = np.zeros(self.n)
        self._twist = np.zeros(6)  # as commanded
        self._twist_w = np.zeros(6)  # in world axes
        self._twist_lin, self._twist_ang = self._twist[:3], self._twist[3:]
        self._tw_lin, self._tw_ang = self._twist_w[:3], self._twist_w[3:]
        self._hand_frame = False
        self._mode = 0  # 0 hold, 1 twist, 2 joint goal
        # views into the data, made once: indexing MjData arrays each tick costs more than the math
        self._q = data.qpos[self._qadr]
        self._ctrl = data.ctrl[self._act] if isinstance(self._act, slice) else None
        self._xpos = data.site_xpos[self._site]
        self._xmat = data.site_xmat[self._site]
        self._xmat33 = self._xmat.reshape(3, 3)
        self._xpos_ro, self._xmat33_ro = self._xpos.view(), self._xmat33.view()
        self._xpos_ro.flags.writeable = False
        self._xmat33_ro.flags.writeable = False
        self._goal = np.zeros(self.n)
        self._target = np.zeros(self.n)
        self._ik_data: mujoco.MjData | None = None
        self._orientation_error = OrientationError()
        self.reset()

    # -- state ------------------------------------------------------------------------------------

    def reset(self) -> None:
        """Hold where the arm is: servo targets = measured joints, no motion commanded."""
        self._target[:] = self.data.qpos[self._qadr]
        self._twist[:] = 0.0
        self._mode = 0
        self._write_ctrl()

    def _write_ctrl(self) -> None:
        if self._ctrl is not None:
            self._ctrl[:] = self._target
        else:
            self.data.ctrl[self._act] = self._target

    def joint_positions(self) -> np.ndarray:
        """Measured arm joint angles (rad), base first."""
        return self.data.qpos[self._qadr].copy()

    def joint_targets(self) -> np.ndarray:
        """Current servo targets (rad), base first."""
        return self._target.copy()

    def joint_efforts(self) -> np.ndarray:
        """Torques (Nm) the arm's servos apply now, base first: the motor currents a real arm
        reports, from which a load on the hand can be estimated without a wrist sensor."""
        return self.data.actuator_force[self._act].copy()

    def tcp_jacobian(self) -> np.ndarray:
        """The tcp's 6 x n Jacobian (linear rows, then angular; world axes) over the arm joints."""
        jacp, jacr = np.zeros((3, self.model.nv)), np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, self.data, jacp, jacr, self._site)
        return np.vstack((jacp[:, self._dadr], jacr[:, self._dadr]))

    def wrench_from_efforts(self, efforts: np.ndarray) -> np.ndarray:
        """The tcp wrench (6,: force, torque; world axes) whose joint torques J^T w best match
        ``efforts`` (n,), by least squares: (J J^T) w = J efforts, solved in place by
        Cholesky (a numerically negligible damping keeps it defined at a singularity)."""
        mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self._site)
        jac = self._jac
        jac.dot(jac.T, out=self._jjt_w)
        self._jjt_w += self._tiny_eye
        mujoco.mju_cholFactor(self._jjt_w, 0.0)
        jac.dot(efforts, out=self._b_w)
        mujoco.mju_cholSolve(self._w, self._jjt_w, self._b_w)
        return self._w

    def joint_limit_margin(self) -> float:
        """Smallest distance (rad) of any arm joint from either end of its range."""
        q = self.data.qpos[self._qadr]
        return float(min(np.min(q - self.joint_range[:, 0]), np.min(self.joint_range[:, 1] - q)))

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Position (3,) and rotation matrix (3, 3) of the tcp in the world frame.

        Read from the last physics step's kinematics (MuJoCo computes them at the start of a step),
        so they lag the joints by one physics step (2 ms).
        """
        return self._xpos.copy(), self._xmat33.copy()

    def tcp_pose_views(self) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`tcp_pose` as live read-only views into the data, without copies: for a
        control tick that reads them at once; they change with the next physics step."""
        return self._xpos_ro, self._xmat33_ro

    def tcp_position(self) -> np.ndarray:
        """Position (3,) of the tcp in the world frame (as in :meth:`tcp_pose`)."""
        return self._xpos.copy()

    @property
    def moving(self) -> bool:
        """Whether a twist or a joint goal is being executed."""
        return self._mode != 0

    # -- commands ---------------------------------------------------------------------------------

    def set_twist(self, v: np.ndarray, frame: str = "world") -> None:
        """Command a tcp twist, held until changed.

        Args:
            v: (6,) linear velocity (m/s) then angular velocity (rad/s); scaled down to the speed
                bounds.
            frame: ``"world"`` (world axes) or ``"hand"`` (tcp axes, following the hand as it
                turns).
        """
        if frame not in ("world", "hand"):
            raise ParameterError(choices(frame, ["world", "hand"], "twist frame"))
        v = np.asarray(v, dtype=float)
        if v.shape != (6,):
            raise ParameterError(f"twist must be 6 finite numbers, got {v!r}")
        # sqrt(x.x) is what np.linalg.norm computes, without its per-call overhead; both norms
        # finite means every entry is, so the full isfinite test runs only when one is not
        lin_v, ang_v = v[:3], v[3:]
        lin = math.sqrt(lin_v.dot(lin_v))
        ang = math.sqrt(ang_v.dot(ang_v))
        if not (math.isfinite(lin) and math.isfinite(ang)) and not np.isfinite(v).all():
            raise ParameterError(f"twist must be 6 finite numbers, got {v!r}")
        self._twist[:] = v
        if lin > self.max_linear_speed:
            self._twist[:3] *= self.max_linear_speed / lin
        if ang > self.max_angular_speed:
            self._twist[3:] *= self.max_angular_speed / ang
        self._hand_frame = frame == "hand"
        self._mode = 1 if (lin > 0.0 or ang > 0.0) else 0

    def stop(self) -> None:
        """Stop moving: zero twist, servo targets held where they are."""
        self._twist[:] = 0.0
        self._mode = 0

    def move_joints(self, q_target: np.ndarray) -> None:
        """Move to joint angles ``q_target`` (rad), the targets ramping at the joint speed bound.

        ``moving`` turns false once the targets have arrived.
        """
        q = np.asarray(q_target, dtype=float)
        if q.shape != (self.n,) or not np.all(np.isfinite(q)):
            raise ParameterError(f"joint target must be {self.n} finite numbers, got {q!r}")
        np.clip(q, self._lo, self._hi, out=self._goal)
        self._twist[:] = 0.0
        self._mode = 2

    # -- control tick -----------------------------------------------------------------------------

    def tick(self, dt: float) -> None:
        """Advance the servo targets by one control period ``dt`` (s) and write them to ``ctrl``."""
        if self._mode == 0:
            return
        d = self.data
        target = self._target
        if self._mode == 2:
            step = self.max_joint_speed * dt
            np.subtract(self._goal, target, out=self._qdot)
            np.clip(self._qdot, -step, step, out=self._qdot)
            target += self._qdot
            if np.all(np.abs(self._goal - target) < 1e-9):
                self._mode = 0
            self._write_ctrl()
            return

        jac = self._jac
        mujoco.mj_jacSite(self.model, d, self._jacp, self._jacr, self._site)
        if self._hand_frame:
            tw = self._twist_w
            mujoco.mju_mulMatVec3(self._tw_lin, self._xmat, self._twist_lin)
            mujoco.mju_mulMatVec3(self._tw_ang, self._xmat, self._twist_ang)
        else:
            tw = self._twist  # world axes already: no copy
        q = self._q
        z = self._z
        # null-space pull to the rest posture: qdot = J+ (v - J z) + z, J+ = J^T (J J^T + l^2 I)^-1
        np.subtract(self.rest, q, out=z)
        if self._null_gain != 1.0:  # z * 1.0 is z: skip the call at the default gain
            z *= self._null_gain
        b = self._b
        jac.dot(z, out=b)
        np.subtract(tw, b, out=b)
        jjt = self._jjt
        jac.dot(jac.T, out=jjt)
        jjt += self._damp_eye
        mujoco.mju_cholFactor(jjt, 0.0)
        mujoco.mju_cholSolve(self._x, jjt, b)
        qdot = self._qdot
        jac.T.dot(self._x, out=qdot)
        qdot += z
        buf = self._buf
        np.abs(qdot, out=buf)
        peak = _max(buf)
        if peak > self.max_joint_speed:
            qdot *= self.max_joint_speed * dt / peak
        else:
            qdot *= dt
        target += qdot
        np.minimum(target, self._hi, out=target)
        np.maximum(target, self._lo, out=target)
        np.add(q, self._max_lead, out=buf)
        np.minimum(target, buf, out=target)
        np.subtract(q, self._max_lead, out=buf)
        np.maximum(target, buf, out=target)
        self._write_ctrl()

    # -- kinematics -------------------------------------------------------------------------------

    def inverse_kinematics(
        self,
        pos: np.ndarray,
        rot: np.ndarray | None = None,
        *,
        q_start: np.ndarray | None = None,
        tol_pos: float = 0.002,
        tol_rot: float = 0.01,
        max_iter: int = 150,
    ) -> np.ndarray | None:
        """Joint angles that put the tcp at ``pos`` with rotation ``rot``, or ``None``.

        Damped least squares on a private copy of the data, from ``q_start`` (default: the
        measured joints), with the joints kept inside their ranges. ``rot=None`` keeps the tcp's
        current rotation.
        """
        m = self.model
        if self._ik_data is None:
            self._ik_data = mujoco.MjData(m)
        ik = self._ik_data
        ik.qpos[:] = self.data.qpos
        q = ik.qpos[self._qadr]  # a view: the arm's joints in the private data
        if q_start is not None:
            q[:] = q_start
        pos = np.asarray(pos, dtype=float)
        site_pos = ik.site_xpos[self._site]
        site_rot = ik.site_xmat[self._site].reshape(3, 3)
        rot_t = self._xmat33.copy() if rot is None else np.ascontiguousarray(rot, dtype=float)
        jac_full = np.zeros((6, m.nv))
        jac = np.zeros((6, self.n))  # C-contiguous, as before: BLAS sees the same layout
        err = np.zeros(6)
        err_lin, err_ang = err[:3], err[3:]
        q_next = np.zeros(self.n)
        for _ in range(max_iter):
            mujoco.mj_kinematics(m, ik)
            mujoco.mj_comPos(m, ik)
            np.subtract(pos, site_pos, out=err_lin)
            self._orientation_error(site_rot, rot_t, err_ang)
            # sqrt(x.x) is np.linalg.norm(x) for a vector (bitwise), without its wrapper
            lin, ang = math.sqrt(err_lin.dot(err_lin)), math.sqrt(err_ang.dot(err_ang))
            if lin < tol_pos and ang < tol_rot:
                return q.copy()
            mujoco.mj_jacSite(m, ik, jac_full[:3], jac_full[3:], self._site)
            jac[:] = jac_full[:, self._dadr]
            # bounded steps keep the linearisation honest far from the goal
            err_lin *= min(1.0, 0.1 / max(lin, 1e-12))
            err_ang *= min(1.0, 0.3 / max(ang, 1e-12))
            dq = jac.T @ np.linalg.solve(jac @ jac.T + self._damp_eye, err)
            np.add(q, dq, out=q_next)
            np.maximum(q_next, self._range_lo, out=q_next)  # np.clip(q + dq, lo, hi)
            np.minimum(q_next, self._range_hi, out=q)
        return None

    def reachable(self, pos: np.ndarray, rot: np.ndarray | None = None) -> bool:
        """Whether the tcp can reach ``pos`` (with rotation ``rot``; ``None`` keeps the current
        one) within the joint ranges: a cheap iterative IK check on a copy of the data."""
        return self.inverse_kinematics(pos, rot, tol_pos=0.005, tol_rot=0.02) is not None
