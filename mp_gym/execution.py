"""The FSM runtime and its trace (Sec. 3.2: "the FSM runs as is, with no abstraction overhead").

The runtime knows nothing of MuJoCo. It drives an embodiment-specific FSM (built by
:mod:`mp_gym.translation`) over a :class:`Plant` that advances the physics one control period at
a time: each tick it ticks the active controller, steps the plant, then evaluates the transitions
of the active state in document order and fires the first whose conditions all hold.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Protocol

from mp_gym.vocabulary import Event


class Plant(Protocol):
    """The physical side the runtime drives (implemented by the robot layer)."""

    @property
    def time(self) -> float:
        """Simulated time in seconds."""

    @property
    def physics_steps(self) -> int:
        """Physics steps taken so far."""

    def step(self) -> None:
        """Apply the current commands and advance one control period."""

    def fault(self) -> str | None:
        """A hardware fault detected since the last reset (divergence, actuator fault), or None."""


class Controller(Protocol):
    """An embodiment-specific reactive controller: a start, a tick per control period, an end."""

    name: str

    def start(self) -> None: ...

    def tick(self) -> None:
        """Set the commands for the next control period (never steps the physics)."""

    @property
    def completed(self) -> bool:
        """The controller has reached its goal (the success event's usual condition)."""

    @property
    def fault(self) -> str | None:
        """Why the controller cannot go on (unreachable target, limit reached), or None."""

    def end(self) -> None:
        """Leave the robot in a safe hold (arm stopped, hand as it is)."""


@dataclass
class Context:
    """What a condition may read at a tick; one object reused for the whole run."""

    plant: Plant
    controller: Controller | None = None
    elapsed: float = 0.0
    budget: float = 0.0


#: A concrete condition of an embodiment (rule 3 of Sec. 3.2: an abstract event may map to several).
Condition = Callable[[Context], bool]


@dataclass(frozen=True)
class FsmTransition:
    destination: str
    events: tuple[Event, ...]
    conditions: tuple[tuple[Condition, ...], ...]  # per event, all of which must hold
    default: bool = False  # added by the translator (timeout / hardware_failure to failure)


@dataclass(frozen=True)
class FsmState:
    name: str
    type: str  # primitive, "success" or "failure"
    build: Callable[[], Controller] | None  # a fresh controller per visit; None when terminal
    controller_name: str
    transitions: tuple[FsmTransition, ...]
    timeout: float
    probes: tuple[tuple[Event, tuple[Condition, ...]], ...] = ()  # every event, for the record


@dataclass(frozen=True)
class FSM:
    """An embodiment-specific state machine: one state per ASM state, one transition per ASM
    transition (plus the default ones)."""

    asm: str
    embodiment: str
    states: dict[str, FsmState]
    initial: str


@dataclass
class TraceStep:
    """One visited state, in abstract terms."""

    state: str
    type: str
    controller: str
    event: str | None  # the abstract event that ended it (the first of the fired transition)
    next: str | None
    sim_time: float  # seconds spent in this state
    physics_steps: int
    events: list[str] = field(default_factory=list)  # every abstract event that held at the end
    wall_time: float = 0.0
    detail: str = ""  # e.g. the fault or why no transition fired


@dataclass
class Trace:
    """An execution: ``outcome`` is ``success``, ``failure`` or ``error`` (then ``error`` holds
    ``{"kind": parse|validation|binding|translation, "message": ...}``)."""

    asm: str
    embodiment: str
    outcome: str = "error"
    steps: list[TraceStep] = field(default_factory=list)
    error: dict | None = None
    final_state: str | None = None
    wall_time: float = 0.0

    def to_dict(self) -> dict:
        """The trace as JSON data: the deterministic part (two runs with the same seed on one
        machine give the same) and, apart under ``"timing"``, the wall times."""
        record = asdict(self)
        timing = {"wall_time": record.pop("wall_time")}
        timing["step_wall_times"] = [step.pop("wall_time") for step in record["steps"]]
        record["timing"] = timing
        return record

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)


@dataclass(frozen=True)
class Budget:
    """Bounds of one execution: looping machines end as a failure when they are spent."""

    max_visits: int = 200
    max_sim_time: float = 600.0


def _holding(conditions: tuple[Condition, ...], context: Context) -> bool:
    return all(condition(context) for condition in conditions)


def run_fsm(
    fsm: FSM,
    plant: Plant,
    *,
    budget: Budget = Budget(),
    trace: Trace | None = None,
    on_tick: Callable[[Context, FsmState], None] | None = None,
) -> Trace:
    """Execute ``fsm`` from its initial state until a terminal state or the budget is spent."""
    trace = trace if trace is not None else Trace(fsm.asm, fsm.embodiment)
    context = Context(plant)
    name = fsm.initial
    start_time = plant.time
    for _ in range(budget.max_visits):
        state = fsm.states[name]
        if state.build is None:  # a terminal state ends with its outcome, whatever was spent
            break
        if trace.steps and plant.time - start_time > budget.max_sim_time:
            spent = f"execution budget of {budget.max_sim_time:g} s simulated time spent"
            trace.steps[-1].detail = spent
            trace.outcome, trace.final_state = "failure", name
            return trace
        step = run_state(state, plant, context, on_tick)
        trace.steps.append(step)
        if step.next is None:
            trace.outcome, trace.final_state = "failure", name
            return trace
        name = step.next
    state = fsm.states[name]
    if state.build is None:
        trace.outcome, trace.final_state = state.type, name
        return trace
    trace.outcome, trace.final_state = "failure", name
    if trace.steps:
        trace.steps[-1].detail = f"execution budget of {budget.max_visits} state visits spent"
    return trace


def run_state(
    state: FsmState,
    plant: Plant,
    context: Context,
    on_tick: Callable[[Context, FsmState], None] | None = None,
) -> TraceStep:
    """Run one state's controller until one of its transitions fires (or it completes with none)."""
    wall0 = time.perf_counter()
    controller = state.build()
    context.controller = controller
    context.budget = state.timeout
    t0, steps0 = plant.time, plant.physics_steps
    context.elapsed = 0.0
    controller.start()
    fired: FsmTransition | None = None
    detail = ""
    # Each transition's conditions flattened once: the same calls in the same order as nesting
    # all() per event, without a generator per event and tick.
    checks = [
        (transition, tuple(c for conds in transition.conditions for c in conds))
        for transition in state.transitions
    ]
    tick, step = controller.tick, plant.step
    while fired is None:
        tick()
        step()
        context.elapsed = plant.time - t0
        if on_tick is not None:
            on_tick(context, state)
        for transition, conditions in checks:
            for condition in conditions:
                if not condition(context):
                    break
            else:
                fired = transition
                break
        if fired is None and (controller.completed or controller.fault):
            detail = "controller ended and no transition's events all held"
            break
    controller.end()
    held = [event.value for event, conds in state.probes if _holding(conds, context)]
    if fired is not None and fired.events[0] is Event.HARDWARE_FAILURE:
        detail = plant.fault() or controller.fault or ""
    return TraceStep(
        state=state.name,
        type=state.type,
        controller=state.controller_name,
        event=fired.events[0].value if fired else None,
        next=fired.destination if fired else None,
        sim_time=round(plant.time - t0, 6),
        physics_steps=plant.physics_steps - steps0,
        events=held,
        wall_time=round(time.perf_counter() - wall0, 6),
        detail=detail,
    )


def summarize(traces: Sequence[Trace]) -> dict[str, int]:
    """Outcome counts over several traces."""
    counts: dict[str, int] = {}
    for trace in traces:
        counts[trace.outcome] = counts.get(trace.outcome, 0) + 1
    return counts
