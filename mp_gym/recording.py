"""Sensor timelines of an execution (``mp-gym run --record OUT.npz``, ``mp-gym plot``).

A :class:`Recorder` is an ``on_tick`` callback of :func:`mp_gym.execution.run_fsm`: at every
control tick it stores the wrist wrench (noise-free, and as the active controller read it, tared),
the tactile reading of each finger, the finger joint angles, the tool centre point's pose, the
active abstract state and the phase of its controller (``alignment``, ``sliding_grasp``, ...).
Nothing is recorded, and nothing costs, unless a recorder is passed.

Reading never perturbs the run: no sensor noise is drawn from the robot's generator, so a recorded
run takes the same path as an unrecorded one with the same seed.

:func:`plot_recording` draws the paper-style figure (Fig. 4-9): sensor traces over time with the
primitive (state) and controller phase boundaries marked.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mp_gym.errors import MpGymError

#: Colours of the primitive types (shared with :mod:`mp_gym.draw`).
TYPE_COLOURS = {
    "move": "#9ecae1",
    "transport": "#a1d99b",
    "place": "#fdd49e",
    "push": "#fcbba1",
    "slide": "#dadaeb",
    "grasp": "#fdae6b",
    "release": "#c7e9c0",
    "success": "#74c476",
    "failure": "#fb6a4a",
}


@dataclass
class Recording:
    """A recorded timeline: ``n`` control ticks, arrays indexed by tick.

    Attributes:
        t: simulated time (s) at the end of each tick, from the start of the run.
        wrench: the external wrench on the hand (force N, torque Nm; hand frame, about the tcp),
            noise-free; zeros when the robot has no wrist F/T sensor.
        wrench_tared: the same less the active controller's tare (the reading it took when its
            state, or its latest attempt, began): what Eq. 1 and 2 threshold, without the noise;
            NaN where the controller reads no wrench.
        finger_forces: (n, fingers) total tactile reading per finger (N).
        finger_angles: (n, joints) finger joint angles (rad, or m for slides); ``angle_labels``.
        tcp_pos: (n, 3) tool centre point position (m, world); tcp_rot: (n, 3, 3) its rotation.
        state: (n,) index into ``state_names`` (``state_types`` parallel).
        phase: (n,) index into ``phase_names`` (``""`` where the controller names none).
        meta: asm, embodiment, control period, per-state controller thresholds.
    """

    t: np.ndarray
    wrench: np.ndarray
    wrench_tared: np.ndarray
    finger_forces: np.ndarray
    finger_angles: np.ndarray
    tcp_pos: np.ndarray
    tcp_rot: np.ndarray
    state: np.ndarray
    phase: np.ndarray
    state_names: tuple[str, ...]
    state_types: tuple[str, ...]
    phase_names: tuple[str, ...]
    fingers: tuple[str, ...]
    angle_labels: tuple[str, ...]
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.t)

    # -- queries ---------------------------------------------------------------------------------

    def states(self) -> list[str]:
        """The state name at each tick."""
        return [self.state_names[i] for i in self.state]

    def phases(self) -> list[str]:
        """The controller phase at each tick."""
        return [self.phase_names[i] for i in self.phase]

    def mask(self, *, state: str | None = None, phase: str | None = None) -> np.ndarray:
        """Ticks in ``state`` and/or ``phase`` (a boolean array)."""
        keep = np.ones(len(self), dtype=bool)
        if state is not None:
            _index(self.state_names, state)
            keep &= np.isin(self.state, [i for i, n in enumerate(self.state_names) if n == state])
        if phase is not None:
            keep &= self.phase == _index(self.phase_names, phase)
        return keep

    def segments(self, which: str = "state") -> list[tuple[str, float, float]]:
        """Runs of equal state (``"state"``) or of equal (state, phase) (``"phase"``), as
        ``(name, t_start, t_end)``; a run starts one control period before its first tick."""
        if not len(self):
            return []
        if which == "state":
            key = self.state
        elif which == "phase":
            key = self.state * (len(self.phase_names) + 1) + self.phase
        else:
            raise MpGymError(f"unknown segment kind '{which}'; valid: state, phase")
        period = float(self.meta.get("control_period", 0.0))
        cuts = np.flatnonzero(np.diff(key)) + 1
        starts = np.concatenate([[0], cuts])
        ends = np.concatenate([cuts, [len(key)]])
        out = []
        for a, b in zip(starts, ends, strict=True):
            names = self.state_names if which == "state" else self.phase_names
            name = names[(self.state if which == "state" else self.phase)[a]]
            out.append((name, float(self.t[a]) - period, float(self.t[b - 1])))
        return out

    def lateral_displacement(self, reference: int = 0) -> np.ndarray:
        """(n, 2) tcp displacement from tick ``reference`` in the hand's x-y plane at that tick
        (m): sideways motion, as the alignment phase makes it."""
        rot = self.tcp_rot[reference]
        return (self.tcp_pos - self.tcp_pos[reference]) @ rot[:, :2]

    # -- files -----------------------------------------------------------------------------------

    def save(self, path: str | os.PathLike) -> Path:
        """Write an ``.npz`` (no pickles: strings are stored as unicode arrays)."""
        path = Path(path)
        if path.suffix != ".npz":
            path = (
                path.with_suffix(path.suffix + ".npz") if path.suffix else path.with_suffix(".npz")
            )
        np.savez_compressed(
            path,
            t=self.t,
            wrench=self.wrench,
            wrench_tared=self.wrench_tared,
            finger_forces=self.finger_forces,
            finger_angles=self.finger_angles,
            tcp_pos=self.tcp_pos,
            tcp_rot=self.tcp_rot,
            state=self.state,
            phase=self.phase,
            state_names=np.array(self.state_names, dtype=str),
            state_types=np.array(self.state_types, dtype=str),
            phase_names=np.array(self.phase_names, dtype=str),
            fingers=np.array(self.fingers, dtype=str),
            angle_labels=np.array(self.angle_labels, dtype=str),
            meta=np.array(json.dumps(self.meta)),
        )
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> Recording:
        """Read a file written by :meth:`save` (an :class:`MpGymError` if it is not one)."""
        try:
            with np.load(path, allow_pickle=False) as f:
                arrays = {k: f[k] for k in f.files}
        except (OSError, ValueError, EOFError) as exc:
            raise MpGymError(f"{path}: not a recording of mp-gym run --record ({exc})") from None
        missing = [n for n in cls.__dataclass_fields__ if n not in arrays]
        if missing:
            raise MpGymError(
                f"{path}: not a recording of mp-gym run --record (missing {', '.join(missing)})"
            )
        text = {"state_names", "state_types", "phase_names", "fingers", "angle_labels"}
        values = {
            k: tuple(str(s) for s in arrays[k]) if k in text else arrays[k]
            for k in cls.__dataclass_fields__
            if k != "meta"
        }
        return cls(**values, meta=json.loads(str(arrays["meta"])))


def _index(names: tuple[str, ...], name: str) -> int:
    try:
        return names.index(name)
    except ValueError:
        from mp_gym.errors import choices

        raise MpGymError(choices(name, names, "name")) from None


class Recorder:
    """An ``on_tick`` callback recording the sensors at the control rate (every ``every`` ticks).

    >>> rec = Recorder()
    >>> trace = run_asm("asm/grasp_lift.xml", "tombatossals", on_tick=rec.on_tick)
    >>> rec.recording().save("grasp.npz")
    """

    def __init__(self, *, every: int = 1, asm: str = "", embodiment: str = "") -> None:
        self.every = max(1, int(every))
        self.meta: dict = {"asm": asm, "embodiment": embodiment, "thresholds": {}}
        self._robot = None
        self._ticks = 0
        # one list per field, appended each recorded tick, stacked by recording()
        self._t: list[float] = []
        self._wrench: list[np.ndarray] = []
        self._tare: list[np.ndarray | None] = []
        self._forces: list[list[float]] = []
        self._angles: list[np.ndarray] = []
        self._pos: list[np.ndarray] = []
        self._rot: list[np.ndarray] = []
        self._state: list[int] = []
        self._phase: list[int] = []
        self._state_names: list[str] = []
        self._state_types: list[str] = []
        self._phase_names: list[str] = [""]
        self._fingers: tuple[str, ...] = ()
        self._angle_labels: tuple[str, ...] = ()
        self._controller = None
        self._watch = None
        self._state_idx = 0
        self._phase_name = ""
        self._phase_idx = 0

    def _setup(self, robot) -> None:
        self._robot = robot
        spec = robot.spec
        self._fingers = tuple(f.name for f in spec.fingers)
        angles = robot.hand.finger_angles()
        self._angle_labels = tuple(
            f"{name}[{j}]" for name in self._fingers for j in range(len(angles[name]))
        )
        self.meta["control_period"] = float(robot.control_period)
        self.meta["embodiment"] = self.meta["embodiment"] or spec.name
        self.meta["fingers"] = list(self._fingers)

    def on_tick(self, context, state) -> None:
        self._ticks += 1
        if self.every > 1 and (self._ticks - 1) % self.every:
            return
        robot = self._robot
        if robot is None:
            robot = getattr(context.plant, "robot", None)
            if robot is None:
                raise MpGymError("Recorder needs a plant with a robot (mp_gym.robot.RobotPlant)")
            self._setup(robot)
        controller = context.controller
        if controller is not self._controller:  # a fresh controller per state visit
            self._enter(state, controller)
        self._t.append(context.plant.time)
        self._wrench.append(_wrench_noise_free(robot.sensors))
        watch = self._watch
        self._tare.append(watch.tare.copy() if watch is not None else None)
        self._forces.append(list(robot.hand.finger_forces().values()))
        self._angles.append(np.concatenate(list(robot.hand.finger_angles().values())))
        pos, rot = robot.arm.tcp_pose()
        self._pos.append(pos)
        self._rot.append(rot)
        phase = getattr(controller, "phase", "") or ""
        if phase != self._phase_name:
            self._phase_name = phase
            if phase not in self._phase_names:
                self._phase_names.append(phase)
            self._phase_idx = self._phase_names.index(phase)
        self._state.append(self._state_idx)
        self._phase.append(self._phase_idx)

    def _enter(self, state, controller) -> None:
        self._controller = controller
        watch = getattr(controller, "force", None)
        available = getattr(watch, "available", False) and hasattr(watch, "tare")
        self._watch = watch if available else None
        self._state_names.append(state.name)
        self._state_types.append(state.type)
        self._state_idx = len(self._state_names) - 1
        thresholds = {
            k: float(getattr(controller, k))
            for k in ("torque_threshold", "force_z_threshold", "force_threshold")
            if isinstance(getattr(controller, k, None), int | float)
        }
        if thresholds:
            self.meta["thresholds"][state.name] = thresholds
        self.meta.setdefault("controllers", {})[state.name] = getattr(controller, "name", "")

    def __len__(self) -> int:
        return len(self._t)

    def recording(self) -> Recording:
        """What was recorded so far. State visits are kept apart: a state visited twice appears
        twice in ``state_names`` (its name repeated), so segments never merge across visits."""
        n, nf, na = len(self), len(self._fingers), len(self._angle_labels)
        wrench = np.array(self._wrench).reshape(n, 6)
        nan = np.full(6, np.nan)
        tare = np.array([nan if x is None else x for x in self._tare]).reshape(n, 6)
        return Recording(
            t=np.array(self._t, dtype=float),
            wrench=wrench,
            wrench_tared=wrench - tare,
            finger_forces=np.array(self._forces, dtype=float).reshape(n, nf),
            finger_angles=np.array(self._angles, dtype=float).reshape(n, na),
            tcp_pos=np.array(self._pos, dtype=float).reshape(n, 3),
            tcp_rot=np.array(self._rot, dtype=float).reshape(n, 3, 3),
            state=np.array(self._state, dtype=np.int64),
            phase=np.array(self._phase, dtype=np.int64),
            state_names=tuple(self._state_names),
            state_types=tuple(self._state_types),
            phase_names=tuple(self._phase_names),
            fingers=self._fingers,
            angle_labels=self._angle_labels,
            meta=json.loads(json.dumps(self.meta)),
        )

    def save(self, path: str | os.PathLike) -> Path:
        return self.recording().save(path)


def _wrench_noise_free(sensors) -> np.ndarray:
    """The wrist wrench without drawing sensor noise (the run's random stream stays untouched)."""
    if not sensors.has_wrench:
        return np.zeros(6)
    noisy = sensors._ft_noisy
    sensors._ft_noisy = False
    try:
        return sensors.wrench("hand")
    finally:
        sensors._ft_noisy = noisy


# -- the figure ------------------------------------------------------------------------------------


#: A span's label runs across it when one character per this fraction of the time axis fits.
_CHAR_WIDTH = 0.009


def _span_label(name: str, width: float, size: float) -> dict:
    """A band label's text, rotation and font size for a span ``width`` (a fraction of the time
    axis) wide: across it where it fits, else upright with each word (``_``-separated) on its
    own line, smaller for a long word, so that no label is clipped to a fragment such as
    ``ding_grasp``."""
    longest = max(len(line) for line in name.splitlines())
    if longest * _CHAR_WIDTH * size / 8 <= width:
        return {"s": name, "rotation": 0, "fontsize": size}
    lines = name.replace("_", "_\n")
    longest = max(len(line) for line in lines.splitlines())
    return {"s": lines, "rotation": 90, "fontsize": size * min(1.0, 8 / max(longest, 1))}


def plot_recording(
    recording: Recording | str | os.PathLike,
    out: str | os.PathLike,
    *,
    states: list[str] | None = None,
    title: str | None = None,
    dpi: int = 120,
) -> Path:
    """Draw the timeline figure: a band of states (coloured by primitive) and controller
    phases, then wrist force, wrist torque (with the Eq. 1 threshold), tactile per finger,
    finger joint angles and the tcp's displacement, over time; state boundaries solid, phase
    boundaries dotted. ``states`` crops the time axis to those states' visits."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rec = recording if isinstance(recording, Recording) else Recording.load(recording)
    if not len(rec):
        raise MpGymError("the recording is empty: nothing was executed")
    keep = np.ones(len(rec), dtype=bool)
    if states:
        names = rec.states()
        for s in states:
            if s not in names:
                from mp_gym.errors import choices

                raise MpGymError(choices(s, dict.fromkeys(names), "state"))
        keep = np.array([n in states for n in names])
    t = rec.t
    lo, hi = float(t[keep].min()) - rec.meta.get("control_period", 0.0), float(t[keep].max())
    tared = rec.wrench_tared
    use_tared = np.isfinite(tared[keep]).all(axis=1)
    wrench = np.where(np.isfinite(tared), tared, rec.wrench)
    ref = int(np.flatnonzero(keep)[0])
    disp = (rec.tcp_pos - rec.tcp_pos[ref]) @ rec.tcp_rot[ref] * 100.0  # cm, hand frame at ref

    fig, axes = plt.subplots(
        6,
        1,
        figsize=(10, 11),
        sharex=True,
        gridspec_kw={"height_ratios": [0.55, 1, 1, 1, 1, 1]},
        constrained_layout=True,
    )
    band, ax_f, ax_t, ax_tac, ax_ang, ax_pos = axes
    state_segs = [s for s in rec.segments("state") if s[2] > lo and s[1] < hi]
    phase_segs = [s for s in rec.segments("phase") if s[2] > lo and s[1] < hi and s[0]]
    index = {n: i for i, n in enumerate(rec.state_names)}
    for name, a, b in state_segs:
        kind = rec.state_types[index[name]]
        band.axvspan(max(a, lo), min(b, hi), ymin=0.5, ymax=1.0, color=TYPE_COLOURS.get(kind))
        width = (min(b, hi) - max(a, lo)) / (hi - lo)
        label = name if width < 0.07 else f"{name}\n({kind})"
        middle = 0.5 * (max(a, lo) + min(b, hi))
        band.text(middle, 0.75, ha="center", va="center", **_span_label(label, width, 8))
    cmap = plt.get_cmap("tab20")
    phases = [p for p in rec.phase_names if p]
    for name, a, b in phase_segs:
        colour = cmap(phases.index(name) % 20)
        band.axvspan(max(a, lo), min(b, hi), ymin=0.0, ymax=0.48, color=colour, alpha=0.6)
        label = _span_label(name, (min(b, hi) - max(a, lo)) / (hi - lo), 7)
        band.text(0.5 * (max(a, lo) + min(b, hi)), 0.24, ha="center", va="center", **label)
    band.set_yticks([0.75, 0.24], ["state", "phase"])
    band.set_ylim(0, 1)
    band.set_title(title or _title(rec, bool(use_tared.any())), fontsize=10)

    for i, (label, colour) in enumerate(zip(("x", "y", "z"), ("C0", "C1", "C2"), strict=True)):
        ax_f.plot(t, wrench[:, i], colour, lw=1, label=f"F{label}")
        ax_t.plot(t, wrench[:, 3 + i], colour, lw=1, label=f"T{label}")
    ax_f.set_ylabel("wrist force (N)")
    ax_t.set_ylabel("wrist torque (Nm)")
    thresholds = {}
    for name, a, b in state_segs:
        th = rec.meta.get("thresholds", {}).get(name, {})
        if "torque_threshold" in th:
            thresholds.setdefault("Tt", []).append((a, b, th["torque_threshold"]))
        if "force_z_threshold" in th:
            thresholds.setdefault("Ft", []).append((a, b, th["force_z_threshold"]))
    for key, ax in (("Tt", ax_t), ("Ft", ax_f)):
        for k, (a, b, v) in enumerate(thresholds.get(key, [])):
            for sign in (1, -1):
                ax.hlines(sign * v, max(a, lo), min(b, hi), colors="k", linestyles="--", lw=0.8,
                          label=f"±{key} = {v:g}" if (k == 0 and sign == 1) else None)  # fmt: skip
    for k, finger in enumerate(rec.fingers):
        ax_tac.plot(t, rec.finger_forces[:, k], f"C{k}", lw=1, label=finger)
    ax_tac.set_ylabel("tactile (N)")
    for k, label in enumerate(rec.angle_labels):
        finger = label.split("[")[0]
        style = "-" if label.endswith("[0]") else ":"
        ax_ang.plot(t, rec.finger_angles[:, k], style, color=f"C{rec.fingers.index(finger)}",
                    lw=1, label=label)  # fmt: skip
    ax_ang.set_ylabel("finger joints (rad)")
    for i, label in enumerate(("x", "y", "z")):
        ax_pos.plot(t, disp[:, i], f"C{i}", lw=1, label=f"tcp {label} (hand frame)")
    ax_pos.set_ylabel("tcp displacement (cm)")
    ax_pos.set_xlabel("simulated time (s)")
    for ax in axes[1:]:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=7, ncol=4, framealpha=0.7)
    for ax in axes:
        for _, a, _b in state_segs:
            if a > lo:
                ax.axvline(a, color="k", lw=0.8)
        if ax is not band:
            for _, a, _b in phase_segs:
                if a > lo:
                    ax.axvline(a, color="0.4", lw=0.6, ls=":")
    ax_pos.set_xlim(lo, hi)
    marks = {ax_t: thresholds.get("Tt", []), ax_f: thresholds.get("Ft", [])}
    for ax in axes[1:]:
        _fit_y(ax, lo, hi, [sign * v for *_, v in marks.get(ax, []) for sign in (1.3, -1.3)])
    out = Path(out)
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
    return out


def _fit_y(ax, lo: float, hi: float, include=()) -> None:
    """Y limits from the curves' samples inside the shown time range (not the whole run), and
    the ``include`` values (the threshold marks)."""
    values = [np.asarray(include, dtype=float)]
    for line in ax.get_lines():
        x, y = (np.asarray(v, dtype=float) for v in line.get_data())
        if x.size > 2:  # curves, not threshold marks
            inside = (x >= lo) & (x <= hi) & np.isfinite(y)
            values.append(y[inside])
    values = np.concatenate(values)
    if values.size:
        a, b = float(values.min()), float(values.max())
        margin = 0.08 * (b - a) or 0.05 * max(abs(a), 1e-3)
        ax.set_ylim(a - margin, b + margin)


def _title(rec: Recording, tared: bool) -> str:
    meta = rec.meta
    what = "tared as the controller reads it, noise-free" if tared else "noise-free"
    return f"{meta.get('asm') or 'run'} on {meta.get('embodiment', '?')}: wrist wrench {what}"
