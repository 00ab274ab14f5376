"""Translator and runtime over a fake embodiment: the three rules of Sec. 3.2, bindings,
default transitions, budgets and traces. No physics."""

import json

import pytest

from mp_gym import BindingError, TranslationError, load_asm
from mp_gym.execution import Budget, run_fsm
from mp_gym.paths import asm_dir
from mp_gym.translation import (
    hardware_failure_condition,
    success_condition,
    timeout_condition,
    translate,
)
from mp_gym.vocabulary import Event, Primitive


class FakePlant:
    def __init__(self, dt=0.01):
        self.time, self.physics_steps, self.dt, self.broken = 0.0, 0, dt, None

    def step(self):
        self.time += self.dt
        self.physics_steps += 5

    def fault(self):
        return self.broken


class FakeController:
    def __init__(self, name, ticks, log):
        self.name, self.ticks, self.log, self.n = name, ticks, log, 0
        self.fault = None

    def start(self):
        self.log.append(("start", self.name))

    def tick(self):
        self.n += 1

    @property
    def completed(self):
        return self.n >= self.ticks

    def end(self):
        self.log.append(("end", self.name))


class FakeFactory:
    embodiment = "fake"

    def __init__(self, supported=frozenset(Primitive), ticks=3, grasp=True):
        self._supported, self.ticks, self.grasp, self.log, self.bound = (
            supported,
            ticks,
            grasp,
            [],
            {},
        )

    def supported(self):
        return self._supported

    def controller(self, state):
        self.bound[state.name] = state
        name = f"fake.{state.primitive.value}"
        return name, lambda: FakeController(name, self.ticks, self.log)

    def conditions(self, event, state):
        if event is Event.SUCCESS:
            return (success_condition, lambda c: True)  # rule 3: several concrete conditions
        if event is Event.GRASP_STABLE:
            return (lambda c: self.grasp,)
        if event is Event.GRASP_LOST:
            return (lambda c: not self.grasp and c.elapsed > 0.015,)
        if event is Event.TIMEOUT:
            return (timeout_condition,)
        return (hardware_failure_condition,)

    def default_timeout(self, state):
        return 1.0


def test_rules_one_state_and_one_transition_each_plus_defaults():
    asm = load_asm(asm_dir() / "grasp_lift.xml")
    fsm = translate(asm, FakeFactory())
    assert list(fsm.states) == [s.name for s in asm.states]
    for state in asm.states:
        explicit = [t for t in fsm.states[state.name].transitions if not t.default]
        assert [(t.destination, t.events) for t in explicit] == [
            (t.destination, t.events) for t in asm.transitions_from(state.name)
        ]
    defaults = [t for t in fsm.states["approach"].transitions if t.default]
    assert {t.events for t in defaults} == {(Event.TIMEOUT,), (Event.HARDWARE_FAILURE,)}
    assert all(t.destination == "fail_end" for t in defaults)
    assert fsm.states["lift_object"].transitions[0].conditions[0][0] is success_condition


def test_object_positions_are_bound_from_the_environment():
    factory = FakeFactory()
    translate(load_asm(asm_dir() / "grasp_lift.xml"), factory)
    assert factory.bound["approach"].params["path"] == (pytest.approx((0.05, 0.0, 0.24)),)
    assert factory.bound["approach"].target_object.name == "can"


def test_parameters_bind_from_defaults_and_overrides():
    asm = load_asm(asm_dir() / "pick_and_place.xml")
    factory = FakeFactory()
    translate(asm, factory)
    assert factory.bound["put_down"].params["path"] == (pytest.approx((0.0, 0.14, 0.07)),)
    translate(asm, factory, {"place": (0.1, 0.1, 0.0)})
    assert factory.bound["put_down"].params["path"] == (pytest.approx((0.1, 0.1, 0.07)),)
    with pytest.raises(BindingError, match="unknown parameter 'plce'"):
        translate(asm, factory, {"plce": (0, 0, 0)})
    with pytest.raises(BindingError, match="each finite and within"):
        translate(asm, factory, {"place": (0, 0)})


def test_unbound_parameter_without_default_fails():
    xml = (asm_dir() / "pick_and_place.xml").read_text().replace(' default="0.0 0.14 0.0"', "")
    with pytest.raises(BindingError, match="--set place=x,y,z"):
        translate(load_asm(xml), FakeFactory())


def test_unsupported_primitive_names_state_and_capability():
    factory = FakeFactory(supported=frozenset(Primitive) - {Primitive.SLIDE})
    with pytest.raises(TranslationError) as info:
        translate(load_asm(asm_dir() / "slide_flat.xml"), factory)
    assert info.value.state == "slide_object" and info.value.primitive == "slide"
    assert "has no 'slide' primitive" in str(info.value)


def test_run_reaches_success_with_a_trace():
    factory = FakeFactory()
    trace = run_fsm(translate(load_asm(asm_dir() / "grasp_lift.xml"), factory), FakePlant())
    assert trace.outcome == "success" and trace.final_state == "success_end"
    assert [s.state for s in trace.steps] == [
        "approach",
        "preshape_hand",
        "grasp_object",
        "lift_object",
    ]
    assert trace.steps[2].event == "success" and trace.steps[2].next == "lift_object"
    assert trace.steps[0].controller == "fake.move" and trace.steps[0].physics_steps == 15
    assert "grasp_stable" in trace.steps[3].events
    data = json.loads(trace.to_json())
    assert set(data) >= {"asm", "embodiment", "outcome", "steps", "error"}
    assert set(data["steps"][0]) >= {
        "state",
        "type",
        "controller",
        "event",
        "next",
        "sim_time",
        "physics_steps",
    }
    assert [e for e in factory.log if e[0] == "end"] == [
        ("end", n) for n in ("fake.move", "fake.move", "fake.grasp", "fake.transport")
    ]


def test_grasp_lost_interrupts_and_completion_without_transition_fails():
    factory = FakeFactory(ticks=10, grasp=False)
    trace = run_fsm(translate(load_asm(asm_dir() / "grasp_lift.xml"), factory), FakePlant())
    # grasp completes but grasp_stable does not hold: the second transition (success alone)
    assert trace.outcome == "failure" and trace.steps[-1].state == "grasp_object"
    assert trace.steps[-1].next == "fail_end"


def test_timeout_and_hardware_failure_defaults():
    factory = FakeFactory(ticks=10_000)
    trace = run_fsm(translate(load_asm(asm_dir() / "grasp_lift.xml"), factory), FakePlant())
    assert trace.outcome == "failure" and trace.steps[-1].event == "timeout"
    assert trace.steps[-1].sim_time == pytest.approx(1.0, abs=0.02)
    plant = FakePlant()
    plant.broken = "BADQACC"
    trace = run_fsm(translate(load_asm(asm_dir() / "grasp_lift.xml"), FakeFactory()), plant)
    assert trace.steps[-1].event == "hardware_failure" and trace.steps[-1].detail == "BADQACC"


def test_looping_machine_is_bounded():
    xml = """<statemachine name="loop">
      <state name="a" type="grasp"/><state name="b" type="release"/>
      <state name="ok" type="success"/>
      <transition origin="a" destination="b"><success/></transition>
      <transition origin="b" destination="a"><success/></transition>
      <transition origin="b" destination="ok"><timeout/></transition>
    </statemachine>"""
    trace = run_fsm(
        translate(load_asm(xml), FakeFactory(ticks=1)), FakePlant(), budget=Budget(max_visits=7)
    )
    assert trace.outcome == "failure" and len(trace.steps) == 7
    assert "budget" in trace.steps[-1].detail


def test_a_terminal_state_reached_after_the_budget_is_spent_keeps_its_outcome():
    # the last state alone uses more than the simulated-time budget, then reaches success_end:
    # the outcome is the terminal state's, not a budget failure overwriting it
    factory = FakeFactory(ticks=50)  # 0.5 s per state
    fsm = translate(load_asm(asm_dir() / "grasp_lift.xml"), factory)
    trace = run_fsm(fsm, FakePlant(), budget=Budget(max_sim_time=1.6))
    assert trace.final_state == "success_end" and trace.outcome == "success"
    assert all("budget" not in s.detail for s in trace.steps)
    # spent before a non-terminal state: a failure at that state, said on the last step
    trace = run_fsm(fsm, FakePlant(), budget=Budget(max_sim_time=0.7))
    assert trace.outcome == "failure" and trace.final_state == "grasp_object"
    assert "budget" in trace.steps[-1].detail
