"""Run a whole ASM on an embodiment in physics: ``mp_gym.run_asm`` and ``mp-gym run``.

The world is built from the ASM's ``<environment>`` (what the plan believes) unless a registered
task scene is named. With a seed, the real objects stand a little off the believed poses (a
perception error of ``pose_noise`` metres, uniform per axis on the table plane), so seeds differ
as real trials do. With ``MPGYM_PERTURB=N`` (:mod:`mp_gym.seeding`) the free objects are moved
by a further ~0.1 mm and the noise streams reseeded, a nearby trajectory of the same trial.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from mp_gym import embodiments
from mp_gym.asm import ASM, load_asm
from mp_gym.envs.scenes import SCENES, scene_session
from mp_gym.errors import (
    ASMError,
    BindingError,
    MpGymError,
    TranslationError,
    UnknownNameError,
    choices,
)
from mp_gym.execution import Budget, Trace, run_fsm
from mp_gym.translation import translate


def world_of(asm: ASM, rng: np.random.Generator | None, pose_noise: float):
    """Objects and obstacles of the ASM's environment for :func:`make_session`."""
    from mp_gym.world import ObjectPlacement, PrimitiveObject, available_objects  # MuJoCo

    library = set(available_objects())
    objects, primitives = [], []
    for item in asm.environment:
        x, y, z = item.position
        if item.role == "object" and rng is not None and pose_noise > 0:
            dx, dy = rng.uniform(-pose_noise, pose_noise, 2)
            x, y = x + dx, y + dy
        if item.role == "object" and item.model in library:
            objects.append(ObjectPlacement(item.model, (float(x), float(y)), name=item.name))
        else:
            primitives.append(
                PrimitiveObject(
                    item.name,
                    item.shape,
                    tuple(item.size),
                    mass=item.mass or 0.1,
                    pos=(float(x), float(y), z),
                    static=item.role == "obstacle",
                )
            )
    return objects, primitives


def _error_trace(asm_name: str, embodiment: str, kind: str, exc: MpGymError) -> Trace:
    trace = Trace(asm_name, embodiment)
    trace.error = {"kind": kind, "message": str(exc)}
    if isinstance(exc, TranslationError) and exc.line:  # the untranslatable state's line
        trace.error["line"] = exc.line
    return trace


def _error_kind(exc: MpGymError) -> str:
    if isinstance(exc, ASMError):
        return exc.kind
    if isinstance(exc, BindingError):
        return "binding"
    # the rest is not the plan's: an unknown or refused embodiment, scene or fault level
    return "translation" if isinstance(exc, TranslationError) else "input"


def run_asm(
    source: str | os.PathLike | ASM,
    embodiment: str,
    *,
    scene: str | None = None,
    seed: int | None = 0,
    bindings: Mapping[str, tuple[float, float, float]] | None = None,
    pose_noise: float = 0.01,
    budget: Budget | None = None,
    video: str | os.PathLike | None = None,
    on_tick: Callable | None = None,
    factory_options: Mapping | None = None,
    record: str | os.PathLike | object | None = None,
    faults=None,
) -> Trace:
    """Translate ``source`` for ``embodiment`` and execute it in physics.

    Invalid input (parse, validation, binding, translation errors) returns a trace with
    ``outcome == "error"`` and nothing simulated; otherwise the outcome is ``success`` or
    ``failure`` as the terminal state reached says.

    ``video``: write an MP4 with the state and event overlaid (:mod:`mp_gym.video`). ``record``:
    a path (``.npz``) or a :class:`mp_gym.recording.Recorder` to record the sensor timeline into.
    ``faults``: a level (``"easy"``, ``"medium"``, ``"hard"``, ...) or faults of
    :mod:`mp_gym.faults` to inject, drawn from the run's seeded generator.
    """
    from mp_gym.session import make_session  # MuJoCo is imported when a run starts, not before

    name = Path(source).stem if not isinstance(source, ASM) else source.name
    try:
        asm = source if isinstance(source, ASM) else load_asm(source)
        name = asm.name
        embodiments.check_translatable(asm, embodiment, bindings)  # before anything is compiled
        if scene is not None and scene not in SCENES:
            raise UnknownNameError(choices(scene, list(SCENES), "scene"))
        if faults is not None:
            from mp_gym.faults import FaultInjector, spawn_rng

            injector = FaultInjector(faults)  # an unknown level is an error before compiling
    except MpGymError as exc:
        return _error_trace(name, embodiment, _error_kind(exc), exc)
    rng = np.random.default_rng(seed) if seed is not None else None
    if scene is not None:
        session = scene_session(scene, embodiment, seed=seed, factory_options=factory_options)
    else:
        objects, primitives = world_of(asm, rng, pose_noise)
        session = make_session(
            embodiment,
            objects=objects,
            primitives=primitives,
            seed=seed,
            factory_options=factory_options,
        )
    fsm = translate(asm, session.factory(), bindings)
    trace = Trace(fsm.asm, fsm.embodiment)
    recorder = timeline = None
    if video is not None:
        from mp_gym.video import VideoRecorder

        recorder = VideoRecorder(session.model, session.data, video, trace=trace)
    if record is not None:
        from mp_gym.recording import Recorder

        timeline = record if isinstance(record, Recorder) else Recorder()
        timeline.meta.update(asm=asm.name, embodiment=embodiment)
    ticker = _chain(
        on_tick,
        recorder.on_tick if recorder is not None else None,
        timeline.on_tick if timeline is not None else None,
    )
    if faults is not None:
        injector.install(session.robot, session.plant, spawn_rng(session.robot.rng))
    wall = time.perf_counter()
    completed = False
    try:
        trace = run_fsm(fsm, session.plant, budget=budget or Budget(), trace=trace, on_tick=ticker)
        completed = True
    finally:
        if recorder is not None:
            recorder.close(complete=completed)  # an interrupted video stays named .partial
        if faults is not None:
            injector.uninstall()
    if timeline is not None and timeline is not record:
        timeline.save(record)
    trace.error = None
    trace.wall_time = round(time.perf_counter() - wall, 4)
    return trace


def _chain(*callbacks):
    active = [c for c in callbacks if c is not None]
    if not active:
        return None
    if len(active) == 1:
        return active[0]

    def both(context, state):
        for callback in active:
            callback(context, state)

    return both


__all__ = ["TranslationError", "run_asm", "world_of"]
