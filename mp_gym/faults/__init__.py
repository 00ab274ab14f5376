"""Fault injection: sensors that lie, joints that lock, actuators that weaken or die, grips that
slip, simulations that diverge.

A :class:`FaultInjector` acts on a robot and its plant only through the hooks they declare
(read filters on the sensor readings, a step hook on the plant called after every control tick:
:mod:`mp_gym.faults.injector`) and is what :class:`FaultInjection` (a Gymnasium wrapper),
``run_asm(..., faults=...)`` and ``mp-gym run --faults LEVEL`` use. Its random draws come from
the env's ``faults`` stream (or one spawned from the run's robot stream), so a seed gives the same
faults again; the extra noise a :class:`SensorNoise` fault adds to a reading comes from a
``noise.faults`` stream of its own (:mod:`mp_gym.seeding`), so reading a sensor never shifts the
faults' draws.

=====================  ==========================================  ================================
fault                  what it does                                what the ASM sees
=====================  ==========================================  ================================
:class:`SensorNoise`   extra Gaussian noise on the wrist wrench,   spurious contact stops, late or
                       the tactile pads and the finger forces      early grasp events
:class:`SensorDropout` a channel reads zero for ``ticks`` ticks    ``grasp_lost`` (the detector
                       (each tick it drops with ``probability``)   debounces 30 ms), missed stops
:class:`StuckSensor`   a channel repeats one reading for ``ticks`` stale forces: late stops,
                       ticks                                       ``grasp_lost`` / ``timeout``
:class:`LockedJoint`   an arm joint's brake engages (a friction    the motion stalls: a
                       loss far above its actuator's force)        ``hardware_failure`` or
                                                                   ``timeout``
:class:`WeakActuator`  an actuator's gain, damping and force       slow, sagging motion:
                       range scaled down                           ``timeout``, a stall
:class:`DeadActuator`  an actuator switched off (its group in      ``hardware_failure`` (the drive
                       ``model.opt.disableactuator``)              reports it: ``announce``)
:class:`SlippingGrip`  the finger pads' friction scaled down       ``grasp_lost``
:class:`Divergence`    the simulation blows up: a huge velocity,   ``hardware_failure`` naming
                       a NaN position or command, a negative gain  MuJoCo's warning (BADQVEL, ...)
=====================  ==========================================  ================================

Channels are ``wrench`` and one ``tactile`` channel per finger (its pad readings and its finger
force together). The injector changes what the controllers, the grasp detector and the
observations read (``robot.sensors.wrench / tactile_raw / tactile``, ``robot.hand.finger_forces /
in_contact``); the hand's own servo loop keeps its true readings, as real hardware does (and so
does a reading asked for with ``filtered=False``).

Every fault has a window: it starts ``start`` seconds (simulated) after the episode starts, or
after the hand first holds something (``when="holding"``: two fingers pressing 1 N or more), and
lasts ``duration`` seconds (for good by default). The model is restored when a fault ends, at
every reset and on close, so nothing of a fault survives it. ``announce=True`` also declares a
hardware fault on the plant when the fault starts (a drive that reports its own failure).

Levels, in the spirit of the real-world RL suite's easy / medium / hard (Dulac-Arnold et al.):

==========  ================================================================================
``none``    nothing
``easy``    sensor noise (0.2 N, 0.01 Nm, 0.05 N per pad); 0.2 % dropout (2 ticks) and 0.2 %
            stuck (5 ticks) per channel and tick
``medium``  noise (0.5 N, 0.02 Nm, 0.15 N); 1 % dropout (4 ticks); 1 % stuck (10 ticks); one arm
            actuator at 60 %
``hard``    noise (1 N, 0.05 Nm, 0.3 N); 3 % dropout (6 ticks); 3 % stuck (20 ticks); one arm
            actuator at 30 %; the pads' friction at half
``diverge`` the velocities blow up 1 s into the run (to check that tooling survives a
            ``hardware_failure``)
==========  ================================================================================

The package: :mod:`~mp_gym.faults.kinds` (the faults and the levels),
:mod:`~mp_gym.faults.injector` (:class:`FaultInjector`), :mod:`~mp_gym.faults.wrapper`
(:class:`FaultInjection`).
"""

from mp_gym.faults.injector import FaultInjector, spawn_rng
from mp_gym.faults.kinds import (
    LEVELS,
    DeadActuator,
    Divergence,
    Fault,
    LockedJoint,
    SensorDropout,
    SensorNoise,
    SlippingGrip,
    StuckSensor,
    WeakActuator,
    resolve_faults,
)
from mp_gym.faults.wrapper import FaultInjection

__all__ = [
    "LEVELS",
    "DeadActuator",
    "Divergence",
    "Fault",
    "FaultInjection",
    "FaultInjector",
    "LockedJoint",
    "SensorDropout",
    "SensorNoise",
    "SlippingGrip",
    "StuckSensor",
    "WeakActuator",
    "resolve_faults",
    "spawn_rng",
]
