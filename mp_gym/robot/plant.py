"""The robot as the runtime's :class:`~mp_gym.execution.Plant`: control ticks, simulated time,
physics steps, and hardware faults read from MuJoCo's own warning counters.

MuJoCo resets the data by itself when the accelerations diverge (BADQACC) and goes on as if
nothing happened; the plant keeps its own clock and compares the warning counters after every
control tick, so such a silent reset ends the primitive with ``hardware_failure`` instead of
being mistaken for progress. The counters are the whole watch: every ``mj_step`` checks qpos,
qvel and qacc (``mj_checkPos``/``Vel``/``Acc``: a NaN or a value past ``mjMAXVAL`` warns), so a
non-finite state never goes on without its warning.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar

import mujoco
import numpy as np

#: Warnings that mean the simulated hardware can no longer be trusted.
FAULT_WARNINGS = {
    int(mujoco.mjtWarning.mjWARN_BADQACC): "BADQACC: accelerations diverged",
    int(mujoco.mjtWarning.mjWARN_BADQVEL): "BADQVEL: velocities diverged",
    int(mujoco.mjtWarning.mjWARN_BADQPOS): "BADQPOS: positions diverged",
    int(mujoco.mjtWarning.mjWARN_CONTACTFULL): "CONTACTFULL: contact buffer full",
    int(mujoco.mjtWarning.mjWARN_CNSTRFULL): "CNSTRFULL: constraint buffer full",
    int(mujoco.mjtWarning.mjWARN_BADCTRL): "BADCTRL: NaN or huge actuator command",
}
_WARNING_IDS = np.array(sorted(FAULT_WARNINGS))


class RobotPlant:
    """Drives a :class:`~mp_gym.robot.robot.Robot` one control period per :meth:`step`."""

    #: The clock and the fault watch (:mod:`mp_gym.robot.state`)
    EPISODE_STATE: ClassVar[tuple[str, ...]] = (
        "time",
        "physics_steps",
        "_fault",
        "_counts",
        "_seen",
    )

    def __init__(self, robot) -> None:
        self.robot = robot
        self.time = 0.0
        self.physics_steps = 0
        #: Hooks that others add and take off again (a fault injector, a benchmark's recorder):
        #: after every control tick each is called ``hook(plant)``, in the order added.
        self.step_hooks: list[Callable[[RobotPlant], None]] = []
        self._fault: str | None = None
        self._counts = np.zeros(len(_WARNING_IDS), dtype=np.int64)
        # A live view of every warning counter: comparing its bytes with the last tick's is the
        # cheap per-tick test; the fault counters are read one by one only when it changed.
        self._warnings = robot.data.warning.number
        self._seen = b""
        self._nstep = robot.physics_steps_per_tick
        self._tick_time = self._nstep * robot.model.opt.timestep
        self.reset()

    def reset(self) -> None:
        """Forget faults, rebase the warning counters and restart the clock (call after a physics
        reset): an episode's timings then never depend on what ran before it."""
        self.time = 0.0
        self.physics_steps = 0
        self._fault = None
        self._counts[:] = self._read_counts()
        self._seen = self._warnings.tobytes()

    def _read_counts(self) -> np.ndarray:
        return self._warnings[_WARNING_IDS].astype(np.int64)

    def step(self) -> None:
        try:
            self.robot.step()
        except mujoco.FatalError as exc:  # e.g. the arena overflowed mid-step: the step is lost
            if self._fault is None:
                self._fault = f"MuJoCo error: {str(exc).splitlines()[0]}"
        self.physics_steps += self._nstep
        self.time += self._tick_time
        if self._fault is None:
            seen = self._warnings.tobytes()
            if seen != self._seen:
                self._seen = seen
                counts = self._read_counts()
                if np.any(counts != self._counts):
                    which = int(_WARNING_IDS[np.argmax(counts != self._counts)])
                    self._fault = FAULT_WARNINGS[which]
        for hook in self.step_hooks:
            hook(self)

    def fault(self) -> str | None:
        return self._fault

    def inject_fault(self, reason: str) -> None:
        """Declare a hardware fault (fault injection, a dead actuator detected elsewhere)."""
        self._fault = reason
