"""The hand interface over MuJoCo: preshapes, closing with stop-on-contact, grip force, opening.

Every hand actuator is a position servo. Its target ramps towards a goal at a bounded speed each
control tick. Closing (measured facts in DESIGN.md):

- ``three_finger``: a finger's target advances at the closing speed until the finger's touch
  reading on its grasp pads (``FingerSpec.grasp_sensors``, default all its touch sensors; a pad
  over the fingertip's end that rests on the table does not stop it) passes the contact
  threshold; then the target freezes at the contact angle plus a
  squeeze that gives the requested grip force (force x lever arm / servo stiffness). The target
  never leads the measured angle by more than ``max_lead``, so a finger blocked where it has no
  touch sensor (proximal link) stalls with a bounded force and counts as settled.
- ``parallel_jaw``: with no force given the target goes past the closed stop, so the grip force
  saturates at the actuator's ``forcerange``; with a force given, jaws stop on contact and squeeze
  like a finger.

The closing direction of an actuator is towards the end of its ``ctrlrange`` farther from its
``open`` preshape value. An actuator shared by several fingers (coupled jaws) freezes once all of
them touch.
"""

from __future__ import annotations

import math
from typing import ClassVar

import mujoco
import numpy as np

from mp_gym.errors import ParameterError, choices
from mp_gym.robot.arm import as_index, name_id
from mp_gym.robot.sensors import ReadFilters
from mp_gym.robot.spec import RobotSpec
from mp_gym.vocabulary import PRESHAPE_ALIASES, Preshape, parse_preshape

_sum, _min = np.add.reduce, np.minimum.reduce  # ndarray.sum / .min unwrapped (as in arm.py)


def _view(array: np.ndarray, index) -> np.ndarray | None:
    """``array[index]`` as a view made once, where ``index`` is a slice (a fancy index copies)."""
    return array[index] if isinstance(index, slice) else None


class Hand:
    """A robot hand configured by a :class:`RobotSpec`.

    Args:
        model, data: the MuJoCo model and data.
        spec: fingers (actuators, joints, touch sensors), preshapes, hand kind.
        closing_speed: speed of the closing targets (actuator units/s: rad/s or m/s).
        open_speed: speed of the targets when opening or preshaping.
        contact_threshold: touch reading (N) that counts as contact.
        grip_force: default grip force (N) per finger after contact.
        max_lead: largest lead of a closing target over its measured joint (actuator units).
        settle_velocity: actuator speed below which a finger counts as still.
        settle_time: seconds the fingers must stay still before the hand is settled.
    """

    #: What the hand's servo loop carries between ticks (:mod:`mp_gym.robot.state`)
    EPISODE_STATE: ClassVar[tuple[str, ...]] = (
        "_t",
        "_g",
        "_r",
        "_sq",
        "_frozen",
        "_closing",
        "_saturate",
        "_ramping",
        "_still",
        "openings",
    )

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        spec: RobotSpec,
        *,
        closing_speed: float = 1.0,
        open_speed: float = 2.0,
        contact_threshold: float = 0.5,
        grip_force: float = 10.0,
        max_lead: float = 0.3,
        settle_velocity: float = 0.05,
        settle_time: float = 0.05,
    ) -> None:
        if spec.hand_kind not in ("three_finger", "parallel_jaw"):
            raise ParameterError(
                choices(spec.hand_kind, ["three_finger", "parallel_jaw"], "hand kind")
            )
        if not spec.fingers:
            raise ParameterError(f"{spec.name}: a hand needs at least one finger")
        self.model = model
        self.data = data
        self.spec = spec
        self.kind = spec.hand_kind
        self.closing_speed = float(closing_speed)
        self.open_speed = float(open_speed)
        self.contact_threshold = float(contact_threshold)
        self.grip_force = float(grip_force)
        self._max_lead = float(max_lead)
        self._settle_velocity = float(settle_velocity)
        # compared with a sum of control periods: the margin absorbs its rounding
        self._settle_time = float(settle_time) - 1e-9
        act = mujoco.mjtObj.mjOBJ_ACTUATOR

        # hand actuators: finger actuators first (in finger order, shared ones once), then the
        # others named by preshapes (a spread)
        names: list[str] = []
        for f in spec.fingers:
            if f.actuator not in names:
                names.append(f.actuator)
        self._nfa = len(names)  # finger actuators are names[:nfa]
        for shape in spec.preshapes.values():
            for a in shape:
                if a not in names:
                    names.append(a)
        self.actuator_names = tuple(names)
        self._act = np.array([name_id(model, act, n) for n in names], dtype=np.intp)
        self._fact = self._act[: self._nfa]
        lo = model.actuator_ctrlrange[self._act, 0].copy()
        hi = model.actuator_ctrlrange[self._act, 1].copy()
        limited = model.actuator_ctrllimited[self._act].astype(bool)
        jnt = model.actuator_trnid[self._act, 0]
        lo[~limited] = model.jnt_range[jnt[~limited], 0]
        hi[~limited] = model.jnt_range[jnt[~limited], 1]
        self._lo, self._hi = lo, hi

        open_shape = spec.preshapes.get(Preshape.OPEN, {})
        self._open = np.array([open_shape.get(n, lo[i]) for i, n in enumerate(names)], dtype=float)
        far_hi = np.abs(hi - self._open) >= np.abs(self._open - lo)
        self._closed = np.where(far_hi, hi, lo)
        self._dir = np.where(far_hi, 1.0, -1.0)[: self._nfa]
        self._kp = model.actuator_gainprm[self._fact, 0].copy()

        # touch sensors: finger f owns sensordata[_touch_adr[f_start:f_end]]
        sensor = mujoco.mjtObj.mjOBJ_SENSOR
        adr, owner = [], []
        for k, f in enumerate(spec.fingers):
            if not f.touch_sensors:
                raise ParameterError(f"{spec.name}: finger '{f.name}' has no touch sensors")
            for s in f.touch_sensors:
                sid = name_id(model, sensor, s)
                adr.append(model.sensor_adr[sid])
                owner.append(k)
        self._touch_adr = np.array(adr, dtype=np.intp)
        nf = len(spec.fingers)
        self._touch_sum = np.zeros((nf, len(adr)))  # finger x sensor, 1 where it owns it
        self._touch_sum[owner, np.arange(len(adr))] = 1.0
        # the sensors that stop a closing finger: its grasp pads (spec), else all of its own
        self._grip_sum = np.zeros_like(self._touch_sum)
        column = 0
        for k, f in enumerate(spec.fingers):
            unknown = set(f.grasp_sensors) - set(f.touch_sensors)
            if unknown:
                raise ParameterError(
                    f"{spec.name}: finger '{f.name}' grasp sensors {sorted(unknown)} are not "
                    "among its touch sensors"
                )
            for s in f.touch_sensors:
                grips = not f.grasp_sensors or s in f.grasp_sensors
                self._grip_sum[k, column] = 1.0 if grips else 0.0
                column += 1
        # finger actuator k needs all its fingers in contact: count of fingers per actuator
        self._act_fingers = np.zeros((self._nfa, nf))
        for k, f in enumerate(spec.fingers):
            self._act_fingers[names.index(f.actuator), k] = 1.0
        self._act_nfingers = self._act_fingers.sum(axis=1)
        self._touch_sites = [
            np.array(
                [model.sensor_objid[name_id(model, sensor, s)] for s in f.touch_sensors],
                dtype=np.intp,
            )
            for f in spec.fingers
        ]
        self._finger_qadr = [
            np.array(
                [model.jnt_qposadr[name_id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in f.joints],
                dtype=np.intp,
            )
            for f in spec.fingers
        ]
        self._lever = self._levers()
        self._aperture_tables: dict[tuple[float, ...], tuple[np.ndarray, np.ndarray]] = {}

        # per-tick state: plain Python lists (a handful of actuators: cheaper than numpy calls)
        self._acts = as_index(self._act)
        self._facts = as_index(self._fact)
        self._touch_idx = as_index(self._touch_adr)
        self._force = np.zeros(nf)
        # views into the data, made once where the indices are contiguous (None: index each time)
        self._ctrl_v = _view(data.ctrl, self._acts)
        self._vel_v = _view(data.actuator_velocity, self._acts)
        self._len_v = _view(data.actuator_length, self._facts)
        self._touch_v = _view(data.sensordata, self._touch_idx)
        self._finger_names = [f.name for f in spec.fingers]
        # the aperture's pad sites as index arrays: the thumb's, the others' (finger x site)
        sizes = {len(t) for t in self._touch_sites}
        self._thumb_sites = self._touch_sites[-1]
        self._other_sites = np.array(self._touch_sites[:-1]) if nf > 1 and len(sizes) == 1 else None
        # and as views of this data's site positions where each finger's sites are contiguous:
        # the aperture of every control tick then indexes nothing
        self._aperture_views = None
        if self._other_sites is not None:
            views = [_view(data.site_xpos, as_index(t)) for t in self._touch_sites]
            if all(v is not None for v in views):
                n = len(self._thumb_sites)
                self._aperture_views = (views[-1], views[:-1], np.empty((n, 3)), np.empty((n, 3)))
        self._fingers_of_act = [
            [k for k, f in enumerate(spec.fingers) if f.actuator == n] for n in names[: self._nfa]
        ]
        self._lo_l, self._hi_l = lo.tolist(), hi.tolist()
        self._dir_l = self._dir.tolist()
        n = len(names)
        self._t = [0.0] * n  # targets
        self._g = [0.0] * n  # goals
        self._r = [self.open_speed] * n  # ramp rates
        self._frozen = [False] * self._nfa
        self._sq = [0.0] * self._nfa  # squeeze past the contact position
        self._closing = False
        self._saturate = False
        self._ramping = False
        self._still = 0.0
        #: how many times the hand was commanded open, preshaped or reset: a grasp read as stable
        #: belongs to the closing since the last of these (the grasp detector's ``grasp_lost``)
        self.openings = 0
        #: filters of the ``finger_forces`` reading, called ``fn(forces)`` (:class:`ReadFilters`)
        self.read_filters = ReadFilters(("finger_forces",))
        # each finger's pad sites as slices where contiguous and in order (the same rows in the
        # same order, unindexed), for pad_centres
        self._pad_rows = [(as_index(sites), len(sites)) for sites in self._touch_sites]
        self.reset()

    # -- set-up helpers ---------------------------------------------------------------------------

    def _levers(self) -> np.ndarray:
        """Lever arm (m) from each finger actuator's joint to its pads, open hand; 1 for slides."""
        m = self.model
        d = mujoco.MjData(m)
        self._set_scratch(d, self._open)
        lever = np.ones(self._nfa)
        for k in range(self._nfa):
            j = m.actuator_trnid[self._fact[k], 0]
            if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
                continue
            arms = []
            for f, sites in enumerate(self._touch_sites):
                if self._act_fingers[k, f]:
                    pad = d.site_xpos[sites].mean(axis=0)
                    r = pad - d.xanchor[j]
                    arms.append(np.linalg.norm(r - np.dot(r, d.xaxis[j]) * d.xaxis[j]))
            lever[k] = float(np.mean(arms))
        return lever

    def _set_scratch(self, d: mujoco.MjData, values: np.ndarray) -> None:
        """Kinematics of a scratch ``d`` with the hand actuators' joints at ``values`` and the
        joints coupled to them by joint equalities following."""
        m = self.model
        d.qpos[:] = self.data.qpos
        for a, v in zip(self._act, values, strict=True):
            d.qpos[m.jnt_qposadr[m.actuator_trnid[a, 0]]] = v
        for e in range(m.neq):
            if m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT and m.eq_obj2id[e] >= 0:
                c = m.eq_data[e, :5]
                q2 = d.qpos[m.jnt_qposadr[m.eq_obj2id[e]]]
                d.qpos[m.jnt_qposadr[m.eq_obj1id[e]]] = c[0] + q2 * (
                    c[1] + q2 * (c[2] + q2 * (c[3] + q2 * c[4]))
                )
        mujoco.mj_kinematics(m, d)

    def _aperture_of(self, d: mujoco.MjData) -> float:
        """Narrowest opening (m) between opposing pad sites: site i of the last finger (the
        thumb) against site i of the others (their mean), the closest pair; pad centres where
        the fingers' site counts differ."""
        if d is self.data and self._aperture_views is not None:
            # the same sums in the same order as below, into buffers (no index, no allocation)
            thumb, others, mean, diff = self._aperture_views
            if len(others) == 1:
                np.subtract(thumb, others[0], out=diff)
            else:
                np.add(others[0], others[1], out=mean)
                for other in others[2:]:
                    mean += other
                mean /= len(others)
                np.subtract(thumb, mean, out=diff)
            np.multiply(diff, diff, out=diff)
            return math.sqrt(_min(_sum(diff, 1)))  # diff.sum(axis=1).min(), unwrapped
        xpos = d.site_xpos
        sites = self._touch_sites
        if len(sites) == 1:
            return 0.0
        others = self._other_sites
        if others is not None:
            # as np.mean over the fingers and np.linalg.norm per site pair compute it (the
            # same sums in the same order); min of sqrt = sqrt of min, sqrt being monotone
            if len(others) == 1:
                mean = xpos[others[0]]  # the mean of one finger is itself
            else:
                mean = xpos[others].sum(axis=0)
                mean /= len(others)
            diff = xpos[self._thumb_sites] - mean
            diff *= diff
            return float(np.sqrt(diff.sum(axis=1).min()))
        if len({s.size for s in sites}) > 1:
            c = [xpos[s].mean(axis=0) for s in sites]
            return float(np.linalg.norm(c[-1] - np.mean(c[:-1], axis=0)))
        others = np.mean([xpos[s] for s in sites[:-1]], axis=0)
        return float(np.min(np.linalg.norm(xpos[sites[-1]] - others, axis=1)))

    def _aperture_table(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Aperture (increasing) and closing fraction, for the fingers going from open to closed
        together with the other actuators at ``values``."""
        key = tuple(np.round(values[self._nfa :], 4))
        if key not in self._aperture_tables:
            d = mujoco.MjData(self.model)
            fractions = np.linspace(0.0, 1.0, 61)
            ap = np.empty_like(fractions)
            v = values.copy()
            for i, s in enumerate(fractions):
                v[: self._nfa] = self._open[: self._nfa] + s * (
                    self._closed[: self._nfa] - self._open[: self._nfa]
                )
                self._set_scratch(d, v)
                ap[i] = self._aperture_of(d)
            # keep the monotone (opening) part: fingers crossing each other make it turn
            stop = int(np.argmin(ap)) + 1
            ap, fractions = ap[:stop][::-1], fractions[:stop][::-1]
            self._aperture_tables[key] = (ap, fractions)
        return self._aperture_tables[key]

    # -- state ------------------------------------------------------------------------------------

    def reset(self) -> None:
        """Hold where the hand is: targets = measured actuator positions, nothing closing."""
        self._t[:] = self.data.actuator_length[self._acts].tolist()
        self._g[:] = self._t
        self._r[:] = [self.open_speed] * len(self._t)
        self._frozen[:] = [False] * self._nfa
        self._closing = False
        self._saturate = False
        self._ramping = False
        self._still = 0.0
        self.openings += 1
        self.data.ctrl[self._acts] = self._t

    @property
    def preshapes(self) -> tuple[Preshape, ...]:
        """The preshapes this hand knows."""
        return tuple(self.spec.preshapes)

    def preshape(self, preshape: Preshape | str, size: float | None = None) -> None:
        """Shape the hand for a grasp: ``open``, ``parallel``, ``cylindrical``, ``spherical``,
        ``hook``.

        Args:
            preshape: the preshape; a name (a test's, a script's) is read by the vocabulary
                (:func:`mp_gym.vocabulary.parse_preshape`, aliases included). One the hand lacks
                raises, listing the valid names.
            size: pregrasp opening (m) between the opposing pads, clipped to what the hand can do;
                ``None`` keeps the preshape's own finger positions.
        """
        shape = self._targets(preshape)
        goal = np.array(self._t)
        for i, n in enumerate(self.actuator_names):
            if n in shape:
                goal[i] = shape[n]
        if size is not None:
            if not np.isfinite(size) or size < 0.0:
                raise ParameterError(f"preshape size must be a non-negative length (m), got {size}")
            ap, frac = self._aperture_table(goal)
            s = float(np.interp(size, ap, frac))
            goal[: self._nfa] = self._open[: self._nfa] + s * (
                self._closed[: self._nfa] - self._open[: self._nfa]
            )
        self._start_ramp(goal, self.open_speed)

    def _targets(self, preshape: Preshape | str) -> dict[str, float]:
        """The actuator targets of ``preshape`` (actuator name -> value)."""
        shapes = self.spec.preshapes
        try:
            return shapes[preshape if isinstance(preshape, Preshape) else parse_preshape(preshape)]
        except (KeyError, ParameterError):
            valid = [*shapes, *(a for a, p in PRESHAPE_ALIASES.items() if p in shapes)]
            raise ParameterError(
                choices(str(preshape), valid, f"preshape of {self.spec.name}")
            ) from None

    def _start_ramp(self, goal: np.ndarray, rate: float) -> None:
        self._g[:] = np.clip(goal, self._lo, self._hi).tolist()
        self._r[:] = [rate] * len(self._g)
        self._closing = False
        self.openings += 1
        self._frozen[:] = [False] * self._nfa
        self._saturate = False
        self._ramping = True
        self._still = 0.0

    def close(self, force: float | None = None) -> None:
        """Close the fingers until each stops on contact, then grip with ``force`` (N per finger).

        Called again while holding, it re-squeezes every finger in contact to the new force (grip
        force adaptation). ``force=None``: the default grip force (three-finger hand) or the
        saturated ``forcerange`` grip (parallel jaw).
        """
        if force is not None and (not np.isfinite(force) or force <= 0.0):
            raise ParameterError(f"grip force must be positive (N), got {force}")
        f = self.grip_force if force is None else float(force)
        self._sq[:] = (self._dir * f * self._lever / self._kp).tolist()
        self._saturate = self.kind == "parallel_jaw" and force is None
        if not self._closing or self._saturate:
            self._frozen[:] = [False] * self._nfa
        self._closing = True
        self._ramping = True
        self._still = 0.0
        length = self.data.actuator_length[self._facts].tolist()
        for k in range(self._nfa):
            self._r[k] = self.closing_speed
            if self._frozen[k]:  # re-squeeze from where the finger is now
                t = min(max(length[k] + self._sq[k], self._lo_l[k]), self._hi_l[k])
                self._t[k] = self._g[k] = t
            else:
                self._g[k] = float(self._closed[k])
        self.data.ctrl[self._acts] = self._t

    def open(self, speed: float | None = None) -> None:
        """Open the fingers fully at ``speed`` (actuator units/s; default ``open_speed``)."""
        if speed is not None and (not np.isfinite(speed) or speed <= 0.0):
            raise ParameterError(f"opening speed must be positive, got {speed}")
        goal = np.array(self._t)
        goal[: self._nfa] = self._open[: self._nfa]
        self._start_ramp(goal, self.open_speed if speed is None else float(speed))

    # -- control tick -----------------------------------------------------------------------------

    def _lengths(self) -> list[float]:
        v = self._len_v
        return (v if v is not None else self.data.actuator_length[self._facts]).tolist()

    def _touch(self) -> np.ndarray:
        v = self._touch_v
        return v if v is not None else self.data.sensordata[self._touch_adr]

    def _write_ctrl(self) -> None:
        if self._ctrl_v is not None:
            self._ctrl_v[:] = self._t
        else:
            self.data.ctrl[self._acts] = self._t

    def tick(self, dt: float) -> None:
        """Advance the actuator targets by one control period ``dt`` (s); write them to ``ctrl``."""
        d = self.data
        if self._ramping:
            t, g, r = self._t, self._g, self._r
            moved = False
            closing = self._closing
            if closing:
                length = self._lengths()
                if not self._saturate:
                    self._grip_sum.dot(self._touch(), out=self._force)
                    force = self._force.tolist()
                    thr = self.contact_threshold
                    for k, fingers in enumerate(self._fingers_of_act):
                        if not self._frozen[k] and all(force[f] > thr for f in fingers):
                            tk = min(max(length[k] + self._sq[k], self._lo_l[k]), self._hi_l[k])
                            t[k] = g[k] = tk
                            self._frozen[k] = True
                            moved = True
            for i in range(len(t)):
                ti, gi = t[i], g[i]
                if ti != gi:
                    s = r[i] * dt
                    ti = gi if abs(gi - ti) <= s else (ti + s if gi > ti else ti - s)
                    if closing and i < self._nfa and not self._saturate:
                        # a closing finger never leads its joint by more than max_lead
                        lead = self._max_lead
                        if self._dir_l[i] > 0.0:
                            ti = min(ti, length[i] + lead)
                        else:
                            ti = max(ti, length[i] - lead)
                    t[i] = ti
                    moved = True
            if moved:
                self._write_ctrl()
            elif not closing:
                self._ramping = False
        tol = self._settle_velocity
        v = self._vel_v if self._vel_v is not None else d.actuator_velocity[self._acts]
        # all within (-tol, tol), as max < tol and min > -tol (NaN fails both ways); a loop,
        # not all() over a generator: this runs every tick
        for x in v.tolist():
            if not -tol < x < tol:
                self._still = 0.0
                return
        self._still += dt

    # -- readings ---------------------------------------------------------------------------------

    def opening(self) -> bool:
        """Whether the fingers are on their way to an open or preshape goal (not closing)."""
        return self._ramping and not self._closing

    def is_settled(self) -> bool:
        """Whether the fingers have stopped moving: closed on an object, at a limit or at target.

        A closing finger counts once it is frozen on contact, stalled at its lead bound or at the
        closed end; an opening or preshaping one once its target has arrived.
        """
        if self._still < self._settle_time:
            return False
        t, g = self._t, self._g
        if self._closing:
            length = self._lengths()
            for k in range(self._nfa):
                stalled = abs(t[k] - length[k]) >= 0.9 * self._max_lead
                if not (t[k] == g[k] or self._frozen[k] or stalled or self._saturate):
                    return False
            return all(t[i] == g[i] for i in range(self._nfa, len(t)))
        return t == g

    @property
    def closing(self) -> bool:
        """Whether the last command was :meth:`close`."""
        return self._closing

    def finger_angles(self) -> dict[str, np.ndarray]:
        """Joint angles (rad, or m for slides) of each finger, proximal first."""
        q = self.data.qpos
        return {
            f.name: q[a].copy() for f, a in zip(self.spec.fingers, self._finger_qadr, strict=True)
        }

    def finger_forces(self, *, filtered: bool = True) -> dict[str, float]:
        """Total touch reading (N) per finger, noise-free. ``filtered=False``: the reading
        before :attr:`read_filters`, what the hand's own servo loop sees."""
        force = self._touch_sum @ self._touch()
        out = dict(zip(self._finger_names, force.tolist(), strict=True))
        if filtered and self.read_filters:
            out = self.read_filters.apply("finger_forces", out)
        return out

    def in_contact(self) -> dict[str, bool]:
        """Whether each finger's touch reading (:meth:`finger_forces`) passes the contact
        threshold."""
        thr = self.contact_threshold
        return {name: f > thr for name, f in self.finger_forces().items()}

    def aperture(self) -> float:
        """Current opening (m) between the opposing pads (the last finger against the mean of the
        others, narrowest pair of corresponding touch sites), from the current kinematics."""
        return self._aperture_of(self.data)

    def pad_centres(self) -> dict[str, np.ndarray]:
        """World position (m) of each finger's pad: the mean of its touch sites."""
        xpos = self.data.site_xpos
        # np.mean's own sum and division without its Python wrapper (robust grasps ask every tick)
        return {
            name: np.add.reduce(xpos[rows], axis=0) / n
            for name, (rows, n) in zip(self._finger_names, self._pad_rows, strict=True)
        }

    def aperture_range(self, preshape: Preshape | str = Preshape.OPEN) -> tuple[float, float]:
        """Smallest and largest pregrasp opening (m) reachable with ``preshape``."""
        shape = self._targets(preshape)
        values = self._open.copy()
        for i, n in enumerate(self.actuator_names):
            if n in shape:
                values[i] = shape[n]
        ap, _ = self._aperture_table(values)
        return float(ap[0]), float(ap[-1])
