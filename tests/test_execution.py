"""The FSM runtime on its own (no MuJoCo): a clock plant and scripted controllers show the order of
a tick (controller, plant, transitions in document order), what a trace records and how the
budget ends a looping machine."""

from __future__ import annotations

from mp_gym.execution import (
    FSM,
    Budget,
    Context,
    FsmState,
    FsmTransition,
    Trace,
    run_fsm,
    summarize,
)
from mp_gym.vocabulary import Event

PERIOD = 0.04


class ClockPlant:
    """A plant that only keeps time: 20 physics steps per control period."""

    def __init__(self, fault: str | None = None) -> None:
        self.time, self.physics_steps, self._fault, self.log = 0.0, 0, fault, []

    def step(self) -> None:
        self.log.append("step")
        self.time += PERIOD
        self.physics_steps += 20

    def fault(self) -> str | None:
        return self._fault


class Countdown:
    """Completes after ``ticks`` ticks; records its calls into the plant's log."""

    def __init__(self, name: str, ticks: int, log: list, fault: str | None = None) -> None:
        self.name, self.ticks, self.log, self._fault, self.done = name, ticks, log, fault, 0

    def start(self) -> None:
        self.log.append(f"start {self.name}")

    def tick(self) -> None:
        self.log.append("tick")
        self.done += 1

    @property
    def completed(self) -> bool:
        return self.done >= self.ticks

    @property
    def fault(self) -> str | None:
        return self._fault if self.done >= self.ticks else None

    def end(self) -> None:
        self.log.append(f"end {self.name}")


def completed(context: Context) -> bool:
    return context.controller.completed


def over_budget(context: Context) -> bool:
    return context.elapsed > context.budget


def never(context: Context) -> bool:
    return False


def _state(name, plant, ticks, transitions, timeout=10.0, fault=None, probes=()):
    return FsmState(
        name=name,
        type="move",
        build=lambda: Countdown(name, ticks, plant.log, fault),
        controller_name="countdown",
        transitions=tuple(transitions),
        timeout=timeout,
        probes=probes,
    )


def _terminal(name: str, kind: str) -> FsmState:
    return FsmState(name, kind, None, "", (), 0.0)


def _go(destination: str, event: Event, *conditions) -> FsmTransition:
    return FsmTransition(destination, (event,), (tuple(conditions),))


def _machine(name: str, *states: FsmState) -> FSM:
    """An FSM of ``states``, starting at the first."""
    return FSM(name, "clock", {state.name: state for state in states}, states[0].name)


def test_a_tick_is_controller_then_plant_then_transitions_and_the_trace_says_so():
    plant = ClockPlant()
    fsm = _machine(
        "two",
        _state("a", plant, 3, [_go("b", Event.SUCCESS, completed)]),
        _state("b", plant, 2, [_go("done", Event.SUCCESS, completed)]),
        _terminal("done", "success"),
    )
    trace = run_fsm(fsm, plant)
    assert trace.outcome == "success" and trace.final_state == "done"
    assert [(s.state, s.event, s.next) for s in trace.steps] == [
        ("a", "success", "b"),
        ("b", "success", "done"),
    ]
    assert [s.physics_steps for s in trace.steps] == [60, 40]
    assert abs(trace.steps[0].sim_time - 3 * PERIOD) < 1e-9
    assert plant.log[:7] == ["start a", "tick", "step", "tick", "step", "tick", "step"]
    assert plant.log[7] == "end a"


def test_the_first_transition_in_document_order_wins():
    plant = ClockPlant()
    fsm = _machine(
        "order",
        _state(
            "a",
            plant,
            1,
            [_go("first", Event.SUCCESS, completed), _go("second", Event.SUCCESS, completed)],
        ),
        _terminal("first", "success"),
        _terminal("second", "failure"),
    )
    assert run_fsm(fsm, plant).final_state == "first"


def test_a_controller_that_ends_with_no_transition_holding_fails_the_run_with_a_reason():
    plant = ClockPlant()
    fsm = _machine(
        "stuck",
        _state("a", plant, 2, [_go("done", Event.SUCCESS, never)]),
        _terminal("done", "success"),
    )
    trace = run_fsm(fsm, plant)
    assert trace.outcome == "failure" and trace.final_state == "a"
    assert trace.steps[-1].next is None and "no transition" in trace.steps[-1].detail


def test_a_timeout_transition_fires_once_the_state_budget_is_spent():
    plant = ClockPlant()
    fsm = _machine(
        "slow",
        _state(
            "a",
            plant,
            1000,
            [
                _go("done", Event.SUCCESS, completed),
                _go("fail_end", Event.TIMEOUT, over_budget),
            ],
            timeout=0.2,
        ),
        _terminal("done", "success"),
        _terminal("fail_end", "failure"),
    )
    trace = run_fsm(fsm, plant)
    assert trace.outcome == "failure" and trace.steps[0].event == "timeout"
    assert 0.2 < trace.steps[0].sim_time <= 0.2 + PERIOD + 1e-9


def test_a_hardware_failure_records_the_plants_fault():
    plant = ClockPlant(fault="joint 3 diverged")
    fsm = _machine(
        "broken",
        _state("a", plant, 1, [_go("fail_end", Event.HARDWARE_FAILURE, lambda c: True)]),
        _terminal("fail_end", "failure"),
    )
    trace = run_fsm(fsm, plant)
    assert trace.steps[0].event == "hardware_failure"
    assert trace.steps[0].detail == "joint 3 diverged"


def test_probes_record_every_event_that_held_at_the_end_of_a_state():
    plant = ClockPlant()
    probes = ((Event.SUCCESS, (completed,)), (Event.GRASP_LOST, (never,)))
    fsm = _machine(
        "probed",
        _state("a", plant, 1, [_go("done", Event.SUCCESS, completed)], probes=probes),
        _terminal("done", "success"),
    )
    assert run_fsm(fsm, plant).steps[0].events == ["success"]


def test_a_looping_machine_ends_as_a_failure_when_its_visits_are_spent_and_says_why():
    plant = ClockPlant()
    fsm = _machine(
        "loop",
        _state("a", plant, 1, [_go("b", Event.SUCCESS, completed)]),
        _state("b", plant, 1, [_go("a", Event.SUCCESS, completed)]),
    )
    trace = run_fsm(fsm, plant, budget=Budget(max_visits=7))
    assert trace.outcome == "failure" and len(trace.steps) == 7
    assert "7 state visits" in trace.steps[-1].detail


def test_simulated_time_budget_stops_a_loop_between_states():
    plant = ClockPlant()
    fsm = _machine(
        "loop",
        _state("a", plant, 5, [_go("a", Event.SUCCESS, completed)]),
    )
    trace = run_fsm(fsm, plant, budget=Budget(max_visits=1000, max_sim_time=1.0))
    assert trace.outcome == "failure"
    assert plant.time <= 1.0 + 5 * PERIOD + 1e-9
    assert "simulated time" in trace.steps[-1].detail


def test_a_trace_serialises_and_summarize_counts_outcomes():
    traces = [Trace("x", "clock", outcome=o) for o in ("success", "failure", "success")]
    assert summarize(traces) == {"success": 2, "failure": 1}
    assert '"outcome": "success"' in traces[0].to_json()
