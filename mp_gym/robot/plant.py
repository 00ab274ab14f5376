"""The robot as the runtime's :class:`~mp_gym.execution.Plant`: control ticks, simulated time,
physics steps, and hardware faults read from MuJoCo's own warning counters.

MuJoCo resets the data by itself when the accelerations diverge (BADQACC) and goes on as if
nothing happened; the plant keeps its own clock and compares the warning counters after every
control tick, so such a silent reset ends the primitive with ``hardware_failure`` instead of
being mistaken for progress.
"""

from __future__ import annotations

import mujoco
import numpy as np

#: Warnings that mean the simulated hardware can no longer be trusted.
FAULT_WARNINGS = {
    int(mujoco.mjtWarning.mjWARN_BADQACC): "BADQACC: accelerations diverged",
    int(mujoco.mjtWarning.mjWARN_BADQVEL): "BADQVEL: velocities diverged",
    int(mujoco.mjtWarning.mjWARN_BADQPOS): "BADQPOS: positions diverged",
    int(mujoco.mjtWarning.mjWARN_CONTACTFULL): "CONTACTFULL: contact buffer full",
    int(mujoco.mjtWarning.mjWARN_CNSTRFULL): "CNSTRFULL: constraint buffer full",
}
_WARNING_IDS = np.array(sorted(FAULT_WARNINGS))


class RobotPlant:
    """Drives a :class:`~mp_gym.robot.robot.Robot` one control period per :meth:`step`."""

    def __init__(self, robot, *, on_step=None) -> None:
        self.robot = robot
        self.time = 0.0
        self.physics_steps = 0
        self.on_step = on_step  # e.g. a fault injector or a recorder, called after each tick
        self._fault: str | None = None
        self._counts = np.zeros(len(_WARNING_IDS), dtype=np.int64)
        self.reset()

    def reset(self) -> None:
        """Forget faults and rebase the warning counters (call after a physics reset)."""
        self._fault = None
        self._counts[:] = self._read_counts()

    def _read_counts(self) -> np.ndarray:
        warning = self.robot.data.warning
        return np.array([warning[i].number for i in _WARNING_IDS], dtype=np.int64)

    def step(self) -> None:
        robot = self.robot
        robot.step()
        n = robot.physics_steps_per_tick
        self.physics_steps += n
        self.time += n * robot.model.opt.timestep
        if self._fault is None:
            counts = self._read_counts()
            if np.any(counts != self._counts):
                which = int(_WARNING_IDS[np.argmax(counts != self._counts)])
                self._fault = FAULT_WARNINGS[which]
            elif not np.isfinite(robot.data.qacc).all():
                self._fault = "non-finite accelerations"
        if self.on_step is not None:
            self.on_step(self)

    def fault(self) -> str | None:
        return self._fault

    def inject_fault(self, reason: str) -> None:
        """Declare a hardware fault (fault injection, a dead actuator detected elsewhere)."""
        self._fault = reason
