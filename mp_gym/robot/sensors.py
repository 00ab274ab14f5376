"""The sensor interface over MuJoCo: wrist wrench, fingertip tactile arrays, head depth camera.

Readings come from MuJoCo sensors (``force`` / ``torque`` at the wrist site, ``touch`` per pad
site) and, for depth, from ``mujoco.mj_multiRay`` cast from the camera (no OpenGL). Noise from a
:class:`SensorNoise` is added from one seeded stream per sensor (``noise.ft``, ``noise.tactile``,
``noise.depth``: :mod:`mp_gym.seeding`), so reading one sensor never shifts another's noise.

:class:`ReadFilters` is the declared hook through which readings are changed where they are
produced (sensor faults, :mod:`mp_gym.faults`): the wrench and tactile readings here, the finger
forces of :class:`~mp_gym.robot.hand.Hand`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import mujoco
import numpy as np

from mp_gym.errors import MpGymError, ParameterError, choices
from mp_gym.robot.arm import name_id
from mp_gym.robot.spec import RobotSpec
from mp_gym.seeding import Seed, stream

#: Control instants per block of F/T and tactile noise drawn at once (:meth:`Sensors.restart`).
NOISE_BLOCK = 256
#: The sensors' noise streams: key in :attr:`Sensors.streams` -> stream name.
NOISE_STREAMS = {"ft": "noise.ft", "tactile": "noise.tactile", "depth": "noise.depth"}


class CapabilityError(MpGymError):
    """A reading or command that this robot's hardware does not have (no F/T, no camera)."""


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of zero-mean Gaussian sensor noise.

    Attributes:
        force_std: wrist force (N), per axis.
        torque_std: wrist torque (Nm), per axis.
        tactile_std: each touch sensor (N); readings stay non-negative.
        depth_std: depth camera (m), per valid pixel.
    """

    force_std: float = 0.05
    torque_std: float = 0.002
    tactile_std: float = 0.02
    depth_std: float = 0.001

    def __post_init__(self) -> None:
        for name in ("force_std", "torque_std", "tactile_std", "depth_std"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0.0:
                raise ParameterError(f"SensorNoise.{name} must be a non-negative number, got {v}")


class ReadFilters:
    """The read filters of one robot part, by channel (a reading the part produces).

    A filter of a channel is called ``fn(reading, *context)`` with the reading as the part
    produced it (its own noise included; the context is the channel's, e.g. the wrench's frame)
    and returns the reading handed out instead. Several filters of a channel run in the order
    they were added, each on the last one's result. With none installed nothing is called and a
    reading is exactly the produced one.

    Args:
        channels: the channels the part filters.
    """

    __slots__ = ("_by_channel", "_count")

    def __init__(self, channels: Iterable[str]) -> None:
        self._by_channel: dict[str, list[Callable]] = {channel: [] for channel in channels}
        self._count = 0  # filters installed over all channels: the readings' cheap test

    def _of(self, channel: str) -> list[Callable]:
        if channel not in self._by_channel:
            raise ParameterError(choices(channel, list(self._by_channel), "read channel"))
        return self._by_channel[channel]

    def add(self, channel: str, fn: Callable) -> None:
        """Filter ``channel``'s readings through ``fn`` (after the filters already there)."""
        self._of(channel).append(fn)
        self._count += 1

    def remove(self, channel: str, fn: Callable) -> None:
        """Take ``fn`` off ``channel`` (a ``ValueError`` if it is not there)."""
        self._of(channel).remove(fn)
        self._count -= 1

    def installed(self, channel: str) -> tuple[Callable, ...]:
        """``channel``'s filters, in the order they run."""
        return tuple(self._of(channel))

    def __bool__(self) -> bool:
        return self._count > 0

    def apply(self, channel: str, reading, *context):
        """``reading`` through ``channel``'s filters."""
        for fn in self._by_channel[channel]:
            reading = fn(reading, *context)
        return reading


#: geom groups a depth ray sees: 0, 1 and 3 (collision); not 2 (visual-only decoration), 4, 5
DEPTH_GEOM_GROUPS = np.array([1, 1, 0, 1, 0, 0], dtype=np.uint8)


class Sensors:
    """A robot's sensors, configured by a :class:`RobotSpec`.

    Args:
        model, data: the MuJoCo model and data.
        spec: the F/T sensor and site names, fingers' touch sensors, depth camera.
        noise: noise levels.
        rng: the seed the noise streams derive from (an int, a ``SeedSequence``, or a
            ``Generator``, whose seed sequence is used and which is never drawn from).
        depth_range: (near, far) range (m) of the depth camera; outside it a pixel reads 0.
        period: seconds between two noise samples (one reading per control tick).

    Attributes:
        read_filters: filters of the ``wrench`` (called ``fn(wrench, frame)``) and the
            ``tactile_raw`` readings (``fn(readings)``; :meth:`tactile` sums the filtered ones).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        spec: RobotSpec,
        *,
        noise: SensorNoise,
        rng: Seed = 0,
        depth_range: tuple[float, float] = (0.4, 4.5),
        period: float | None = None,
    ) -> None:
        self.model = model
        self.data = data
        #: seconds between two noise samples (the control period; default the physics step)
        self.period = float(period) if period else float(model.opt.timestep)
        self.spec = spec
        self.noise = noise
        #: The noise generators (see :data:`NOISE_STREAMS`); they travel with a pickled env.
        self.streams: dict[str, np.random.Generator] = {}
        self.reseed(rng)
        self.read_filters = ReadFilters(("wrench", "tactile_raw"))
        sensor = mujoco.mjtObj.mjOBJ_SENSOR
        self._tcp = name_id(model, mujoco.mjtObj.mjOBJ_SITE, spec.tcp_site)
        self._has_ft = spec.force_sensor is not None and spec.torque_sensor is not None
        if self._has_ft:
            fid = name_id(model, sensor, spec.force_sensor)
            tid = name_id(model, sensor, spec.torque_sensor)
            self._fadr = int(model.sensor_adr[fid])
            self._tadr = int(model.sensor_adr[tid])
            self._ft_site = int(model.sensor_objid[fid])
            self._ft_body = int(model.site_bodyid[self._ft_site])
            payload = float(model.body_subtreemass[self._ft_body])
            weight = payload * np.array(model.opt.gravity)
            self._weight_xyz = tuple(weight.tolist())
            self._neg_weight_xyz = tuple((-weight).tolist())
            self._ft_std = np.repeat([noise.force_std, noise.torque_std], 3)
            self._ft_noisy = bool(np.any(self._ft_std > 0.0))
            # views into the data and constants, made once (indexing MjData per call is costly)
            self._f_read = data.sensordata[self._fadr : self._fadr + 3]
            self._t_read = data.sensordata[self._tadr : self._tadr + 3]
            self._ft_xmat = data.site_xmat[self._ft_site]
            self._ft_xpos = data.site_xpos[self._ft_site]
            self._ft_com = data.subtree_com[self._ft_body]
            self._tcp_xpos = data.site_xpos[self._tcp]
            self._tcp_xmat = data.site_xmat[self._tcp]
        self._touch_adr = []
        self._touch_site = []
        for f in spec.fingers:
            ids = [name_id(model, sensor, s) for s in f.touch_sensors]
            self._touch_adr.append(np.array([model.sensor_adr[i] for i in ids], dtype=np.intp))
            self._touch_site.append(np.array([model.sensor_objid[i] for i in ids], dtype=np.intp))
        self._n_touch = sum(len(adr) for adr in self._touch_adr)
        self._cam = -1
        if spec.depth_camera is not None:
            self._cam = name_id(model, mujoco.mjtObj.mjOBJ_CAMERA, spec.depth_camera)
            w, h = (int(x) for x in model.cam_resolution[self._cam])
            fovy = np.deg2rad(model.cam_fovy[self._cam])
            f = 0.5 * h / np.tan(0.5 * fovy)
            u = (np.arange(w) + 0.5 - 0.5 * w) / f
            v = -(np.arange(h) + 0.5 - 0.5 * h) / f
            uu, vv = np.meshgrid(u, v)
            # ray directions in the camera frame (looks along -z, x right, y up), unit length;
            # _zcos turns a ray length into depth along the optical axis
            dirs = np.stack([uu, vv, -np.ones_like(uu)], axis=-1).reshape(-1, 3)
            norm = np.linalg.norm(dirs, axis=1)
            self._dirs_cam = dirs / norm[:, None]
            self._zcos = 1.0 / norm
            self._shape = (h, w)
            self._geomid = np.zeros(h * w, dtype=np.int32)
            self._dist = np.zeros(h * w)
            self._cam_body = int(model.cam_bodyid[self._cam])
        self.depth_range = (float(depth_range[0]), float(depth_range[1]))

    def reseed(self, seed: Seed) -> None:
        """Derive every noise stream afresh from ``seed`` (:func:`mp_gym.seeding.stream`)."""
        self.streams = {key: stream(seed, name) for key, name in NOISE_STREAMS.items()}
        self.restart()

    def restart(self) -> None:
        """Begin a new noise timeline at the present instant (a reset: the clock went back).

        Noise is a function of the control instant, not of how often a sensor is read: the F/T
        and tactile samples of instant k come from blocks of :data:`NOISE_BLOCK` instants drawn
        in order from their streams, the depth image's from a counter-based generator keyed by
        the instant. Reading a sensor twice in an instant, or at instants the run itself does
        not read, changes nothing a run reads. :attr:`samples` is that timeline's state (it
        travels with a pickled env).
        """
        depth_key = int(self.streams["depth"].integers(2**63)) if "depth" in self.streams else 0
        self.samples = {"origin": self._instant(), "depth_key": depth_key}

    def _instant(self) -> int:
        return int(self.data.time / self.period + 0.5)

    def _noise(self, key: str, std: float, size: int) -> np.ndarray:
        """Sensor ``key``'s noise at this instant: ``size`` values of deviation ``std``."""
        k = self._instant() - self.samples["origin"]
        if key == "depth":
            counter = [k & (2**64 - 1), 0, 0, 0]
            philox = np.random.Philox(key=self.samples["depth_key"], counter=counter)
            return np.random.Generator(philox).normal(0.0, std, size)
        index, row = divmod(k, NOISE_BLOCK)
        block = self.samples.get(key)
        if block is not None and block[0] == index:
            return block[1][row]
        if k < 0 or (block is not None and block[0] > index):
            # the clock went back without a restart (a state set by hand): a new timeline
            self.restart()
            return self._noise(key, std, size)
        # every block up to this instant's, in order: what is drawn never depends on the reads
        first = 0 if block is None else block[0] + 1
        for i in range(first, index + 1):
            block = (i, self.streams[key].normal(0.0, std, (NOISE_BLOCK, size)))
        self.samples[key] = block
        return block[1][row]

    # -- wrist F/T --------------------------------------------------------------------------------

    @property
    def has_wrench(self) -> bool:
        return self._has_ft

    def wrench(self, frame: str = "hand", *, filtered: bool = True) -> np.ndarray:
        """External wrench (6,) on the hand: force (N) then torque (Nm) about the tcp.

        The F/T reading with the hand's own (static) weight removed, as a gravity-compensated JR3
        reports it: holding a mass m pointing down reads ``+m g`` along the tcp z axis; pushing
        the fingertips onto a surface reads negative z. ``frame``: ``"hand"`` (tcp axes) or
        ``"world"`` (world axes, still about the tcp). Zeros if the robot has no F/T sensor.
        ``filtered=False``: the reading before :attr:`read_filters`.
        """
        out = self._measured_wrench(frame)
        if filtered and self.read_filters:
            out = self.read_filters.apply("wrench", out, frame)
        return out

    def _measured_wrench(self, frame: str) -> np.ndarray:
        if frame not in ("hand", "world"):
            raise ParameterError(choices(frame, ["hand", "world"], "wrench frame"))
        if not self._has_ft:
            return np.zeros(6)
        # On plain floats: the 3-vector products of mju_mulMatVec3, mju_cross and
        # mju_mulMatTVec3, the same terms summed in the same order (bitwise their results),
        # without a NumPy or binding call per product (the robust grasp reads this every tick)
        r = self._ft_xmat.tolist()
        fx, fy, fz = self._f_read.tolist()
        tx, ty, tz = self._t_read.tolist()
        px, py, pz = self._ft_xpos.tolist()
        cx, cy, cz = self._ft_com.tolist()
        wx, wy, wz = self._weight_xyz
        nx, ny, nz = self._neg_weight_xyz
        # the sensor reads the parent's wrench on the hand (site frame, about the site)
        gx = nx - (r[0] * fx + r[1] * fy + r[2] * fz)  # the force on the hand, its weight off
        gy = ny - (r[3] * fx + r[4] * fy + r[5] * fz)
        gz = nz - (r[6] * fx + r[7] * fy + r[8] * fz)
        ax, ay, az = cx - px, cy - py, cz - pz  # the weight's lever about the sensor
        ux = -((r[0] * tx + r[1] * ty + r[2] * tz) + (ay * wz - az * wy))
        uy = -((r[3] * tx + r[4] * ty + r[5] * tz) + (az * wx - ax * wz))
        uz = -((r[6] * tx + r[7] * ty + r[8] * tz) + (ax * wy - ay * wx))
        qx, qy, qz = self._tcp_xpos.tolist()
        ax, ay, az = px - qx, py - qy, pz - qz  # the torque referred to the tcp
        ux += ay * gz - az * gy
        uy += az * gx - ax * gz
        uz += ax * gy - ay * gx
        if frame == "hand":
            h = self._tcp_xmat.tolist()
            out = np.array(
                (
                    h[0] * gx + h[3] * gy + h[6] * gz,
                    h[1] * gx + h[4] * gy + h[7] * gz,
                    h[2] * gx + h[5] * gy + h[8] * gz,
                    h[0] * ux + h[3] * uy + h[6] * uz,
                    h[1] * ux + h[4] * uy + h[7] * uz,
                    h[2] * ux + h[5] * uy + h[8] * uz,
                )
            )
        else:
            out = np.array((gx, gy, gz, ux, uy, uz))
        if self._ft_noisy:
            out += self._ft_std * self._noise("ft", 1.0, 6)
        return out

    # -- tactile ----------------------------------------------------------------------------------

    def tactile_raw(self, *, filtered: bool = True) -> dict[str, np.ndarray]:
        """Each finger's touch readings (N), one per pad site in the spec's order, with noise.
        ``filtered=False``: the readings before :attr:`read_filters`."""
        sd = self.data.sensordata
        out = {}
        std = self.noise.tactile_std
        noise = self._noise("tactile", std, self._n_touch) if std > 0.0 else None
        start = 0
        for f, adr in zip(self.spec.fingers, self._touch_adr, strict=True):
            r = sd[adr].copy()
            if noise is not None:
                r += noise[start : start + r.size]
                np.maximum(r, 0.0, out=r)
            start += r.size
            out[f.name] = r
        if filtered and self.read_filters:
            out = self.read_filters.apply("tactile_raw", out)
        return out

    def tactile(self) -> dict[str, tuple[float, np.ndarray]]:
        """Finger -> (total normal force (N), force-weighted centroid of its pad sites in the world
        frame, NaN where the finger feels less than 0.1 N)."""
        raw = self.tactile_raw()
        xpos = self.data.site_xpos
        out = {}
        for f, sites in zip(self.spec.fingers, self._touch_site, strict=True):
            r = raw[f.name]
            total = float(r.sum())
            if total > 0.1:
                centroid = (r[:, None] * xpos[sites]).sum(axis=0) / total
            else:
                centroid = np.full(3, np.nan)
            out[f.name] = (total, centroid)
        return out

    # -- depth camera -----------------------------------------------------------------------------

    @property
    def has_depth(self) -> bool:
        return self._cam >= 0

    def _cast(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ray lengths (m, -1 for no hit), camera position and world ray directions."""
        if self._cam < 0:
            raise CapabilityError(f"{self.spec.name} has no depth camera")
        d = self.data
        pos = d.cam_xpos[self._cam].copy()
        dirs = self._dirs_cam @ d.cam_xmat[self._cam].reshape(3, 3).T
        mujoco.mj_multiRay(
            self.model,
            d,
            pos,
            dirs.ravel(),
            DEPTH_GEOM_GROUPS,
            True,
            self._cam_body,
            self._geomid,
            self._dist,
            None,
            self._dist.size,
            self.depth_range[1] / self._zcos.min(),
        )
        return self._dist, pos, dirs

    def _depth(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        dist, pos, dirs = self._cast()
        depth = dist * self._zcos
        near, far = self.depth_range
        valid = (dist >= 0.0) & (depth >= near) & (depth <= far)
        if self.noise.depth_std > 0.0:
            depth += self._noise("depth", self.noise.depth_std, depth.size)
        depth[~valid] = 0.0
        return depth, pos, dirs

    def depth_image(self) -> np.ndarray:
        """Depth image (H, W) in metres along the optical axis, with noise; 0 where nothing is
        within the camera's range (as a Kinect reports it)."""
        return self._depth()[0].reshape(self._shape)

    def point_cloud(self) -> np.ndarray:
        """World-frame points (N, 3) of the valid pixels of a fresh depth image."""
        depth, pos, dirs = self._depth()
        valid = depth > 0.0
        return pos + dirs[valid] * (depth[valid] / self._zcos[valid])[:, None]

    def camera_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Position (3,) and rotation (3, 3) of the depth camera in the world (looks along -z)."""
        if self._cam < 0:
            raise CapabilityError(f"{self.spec.name} has no depth camera")
        return (
            self.data.cam_xpos[self._cam].copy(),
            self.data.cam_xmat[self._cam].reshape(3, 3).copy(),
        )
