"""The translator: ASM + embodiment factory -> embodiment-specific FSM (Sec. 3.2 of the paper).

The translator does the embodiment-independent book-keeping; the factory (one per embodiment, a
table like the paper's Table 3 / Table 5) maps each abstract state to a controller and each abstract
event to concrete conditions. Its rules:

1. one FSM state per ASM state;
2. one FSM transition per ASM transition (plus a default ``timeout`` and ``hardware_failure``
   transition to the first failure state where the ASM gives none, Sec. 3.1);
3. an abstract event may map to several concrete conditions, all of which must hold.

It is a pure function: it never steps physics. Positions are bound here: ``object=`` from the ASM's
environment (what the plan believes), ``param=`` from the run-time bindings or the declared default.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from mp_gym.asm.model import ASM, EnvItem, Position, State, Vec3
from mp_gym.errors import BindingError, MpGymError, ParameterError, TranslationError, choices
from mp_gym.execution import FSM, Condition, Context, Controller, FsmState, FsmTransition
from mp_gym.vocabulary import (
    PRIMITIVES,
    Event,
    Kind,
    Primitive,
    check_scalar,
    check_state_params,
    check_vector,
)

#: Largest magnitude (m) of a bound coordinate: the parser's and the bindings' bound, summed.
MAX_COORDINATE = 2e3
#: Bound (m) on a run-time parameter's coordinates (a bound point may add an offset to it).
MAX_BINDING = 1e3


@dataclass(frozen=True)
class BoundState:
    """An abstract state with every position resolved to world coordinates (metres)."""

    name: str
    primitive: Primitive
    params: Mapping[str, Any]  # as State.params, but paths are tuples of Vec3
    environment: tuple[EnvItem, ...]
    target_object: EnvItem | None  # the environment object its path refers to, if any


class Factory(Protocol):
    """What an embodiment implements so the translator can build its FSM."""

    embodiment: str

    def supported(self) -> frozenset[Primitive]:
        """Primitives this embodiment can execute (the action mask)."""

    def controller(self, state: BoundState) -> tuple[str, Callable[[], Controller]]:
        """The controller's name and a builder of a fresh instance (TranslationError if none)."""

    def conditions(self, event: Event, state: BoundState) -> tuple[Condition, ...]:
        """Concrete conditions for ``event`` in ``state``; TranslationError if unmapped."""

    def default_timeout(self, state: BoundState) -> float:
        """Time budget in seconds when the state gives none."""


def success_condition(context: Context) -> bool:
    # Never while the plant reports a fault: a divergence that MuJoCo silently reset (or a
    # controller that "arrived" because the state jumped) is a hardware_failure, not a success.
    controller = context.controller
    return controller is not None and controller.completed and context.plant.fault() is None


def timeout_condition(context: Context) -> bool:
    return context.elapsed >= context.budget


def hardware_failure_condition(context: Context) -> bool:
    controller = context.controller
    return context.plant.fault() is not None or (controller is not None and bool(controller.fault))


def bind_position(position: Position, asm: ASM, bindings: Mapping[str, Vec3]) -> Vec3:
    """World coordinates of ``position`` (literal, object-relative or parameter) plus its offset."""
    if position.xyz is not None:
        base = position.xyz
    elif position.object is not None:
        base = asm.item(position.object).position
    else:
        name = position.param
        if name in bindings:
            base = bindings[name]
        else:
            decl = next((d for d in asm.parameters if d.name == name), None)
            if decl is None or decl.default is None:
                raise BindingError(
                    f"parameter '{name}' has no value: bind it with "
                    f"--set {name}=x,y,z (or bindings={{'{name}': (x, y, z)}})"
                )
            base = decl.default
    return tuple(b + o for b, o in zip(base, position.offset, strict=True))


def check_bindings(asm: ASM, bindings: Mapping[str, Vec3]) -> dict[str, Vec3]:
    """``bindings`` validated against the ASM's declared parameters."""
    declared = [d.name for d in asm.parameters]
    checked = {}
    for name, value in bindings.items():
        if name not in declared:
            raise BindingError(choices(name, declared or ["(none declared)"], "parameter"))
        try:
            xyz = tuple(float(v) for v in value)
        except (TypeError, ValueError):
            raise BindingError(
                f"parameter '{name}': expected x,y,z numbers, got {value!r}"
            ) from None
        if len(xyz) != 3 or not all(abs(v) < MAX_BINDING for v in xyz):  # False for NaN
            raise BindingError(
                f"parameter '{name}': expected 3 coordinates (m), each finite and within "
                f"+-{MAX_BINDING:g} m, got {value!r}"
            )
        checked[name] = xyz
    return checked


def _bound_point(state: State, position: Position, asm: ASM, bindings) -> Vec3:
    """The bound ``position`` if it is three finite coordinates of a sane size (ASMs built in
    Python skip the parser's checks), else a :class:`TranslationError` naming the state."""
    xyz: Any = None
    try:
        xyz = bind_position(position, asm, bindings)
        point = tuple(float(v) for v in xyz)
    except MpGymError:
        raise
    except (TypeError, ValueError):  # e.g. an offset of two numbers
        point = ()
    if len(point) != 3 or not all(abs(v) <= MAX_COORDINATE for v in point):  # False for NaN
        raise TranslationError(
            f"state '{state.name}': position {xyz or position!r} is not 3 finite coordinates "
            f"within +-{MAX_COORDINATE:g} m",
            state=state.name,
            primitive=state.type,
            missing="a finite position",
        )
    return point


def _checked_value(spec, value):
    """A non-position parameter re-checked against its declaration (as the parser checks it)."""
    if spec.kind is Kind.SCALAR:
        return check_scalar(spec, value)
    if spec.kind is Kind.VECTOR:
        check_vector(spec, value)  # raises on a non-finite or zero vector; the value is kept
        return tuple(float(v) for v in value)
    return value


def bind_state(state: State, asm: ASM, bindings: Mapping[str, Vec3]) -> BoundState:
    spec = PRIMITIVES[Primitive(state.type)]
    for name in state.params:
        spec.param(name)  # a ParameterError naming the valid parameters
    params: dict[str, Any] = {}
    target = None
    for param in spec.params:
        if param.name not in state.params:
            continue
        value = state.params[param.name]
        if param.kind is Kind.PATH:
            if not value:
                raise ParameterError(f"state '{state.name}': a path needs at least one position")
            params[param.name] = tuple(_bound_point(state, p, asm, bindings) for p in value)
            refs = [p.object for p in value if p.object is not None]
            target = asm.item(refs[-1]) if refs else None
        elif param.kind is Kind.POSITION:
            params[param.name] = _bound_point(state, value, asm, bindings)
        else:
            params[param.name] = _checked_value(param, value)
    check_state_params(spec.primitive, params)
    return BoundState(state.name, Primitive(state.type), params, asm.environment, target)


def translate(asm: ASM, factory: Factory, bindings: Mapping[str, Vec3] | None = None) -> FSM:
    """The embodiment-specific FSM of ``asm`` (raises TranslationError / BindingError)."""
    bindings = check_bindings(asm, bindings or {})
    failure = next((s.name for s in asm.states if s.type == "failure"), None)
    supported = factory.supported()
    states: dict[str, FsmState] = {}
    for state in asm.states:
        if state.terminal:
            states[state.name] = FsmState(state.name, state.type, None, state.type, (), 0.0)
            continue
        try:
            states[state.name] = _translated(state, asm, factory, bindings, failure, supported)
        except TranslationError as exc:
            exc.line = exc.line or state.line  # the message's FILE:LINE
            raise
    return FSM(asm.name, factory.embodiment, states, asm.initial.name)


def _translated(
    state: State,
    asm: ASM,
    factory: Factory,
    bindings: Mapping[str, Vec3],
    failure: str | None,
    supported: frozenset[Primitive],
) -> FsmState:
    """One non-terminal state's controller, transitions, timeout and event probes."""
    primitive = Primitive(state.type)
    if primitive not in supported:
        raise TranslationError(
            f"state '{state.name}': {factory.embodiment} has no '{primitive}' primitive "
            f"(supported: {', '.join(sorted(supported))})",
            state=state.name,
            primitive=primitive.value,
            missing=f"primitive {primitive}",
        )
    bound = bind_state(state, asm, bindings)
    controller_name, build = factory.controller(bound)
    transitions = []
    for t in asm.transitions_from(state.name):
        conditions = tuple(factory.conditions(event, bound) for event in t.events)
        transitions.append(FsmTransition(t.destination, t.events, conditions))
    listed = {e for t in asm.transitions_from(state.name) for e in t.events}
    if failure is not None:
        for event in (Event.HARDWARE_FAILURE, Event.TIMEOUT):
            if event not in listed:
                transitions.append(
                    FsmTransition(
                        failure, (event,), (factory.conditions(event, bound),), default=True
                    )
                )
    timeout = state.params.get("timeout") or factory.default_timeout(bound)
    probes = tuple((event, factory.conditions(event, bound)) for event in Event)
    return FsmState(
        state.name,
        state.type,
        build,
        controller_name,
        tuple(transitions),
        float(timeout),
        probes,
    )
