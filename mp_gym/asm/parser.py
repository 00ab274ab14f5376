"""Read an ASM from a file or from text, with every problem located.

The bytes pass :mod:`mp_gym.asm.safe_xml` first (size, compression, DTDs, entities, encodings,
namespaces, depth); numbers are finite and within ``MAX_MAGNITUDE``.

Checks run in three passes, each reporting every problem it finds in document order:
1. structure and values (this module), with messages that name the valid choices;
2. the XSD (:mod:`mp_gym.asm.schema`), generated from the vocabulary, as the contract other tools
   validate against;
3. the graph (:mod:`mp_gym.asm.graph`): reachability of states and of a terminal state.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

from lxml import etree

from mp_gym.asm.graph import graph_problems
from mp_gym.asm.model import ASM, EnvItem, ParameterDecl, Position, State, Transition
from mp_gym.asm.safe_xml import read_source, safe_tree, tag_name
from mp_gym.asm.schema import schema_problems
from mp_gym.errors import ASMError, ParameterError, choices
from mp_gym.vocabulary import (
    PRESHAPE_ALIASES,
    PRIMITIVES,
    SHAPE_SIZES,
    SHAPES,
    STATE_TYPES,
    Event,
    Kind,
    Movement,
    ParamSpec,
    Preshape,
    Primitive,
    check_scalar,
    check_state_params,
    check_vector,
)

#: Largest magnitude of a number in an ASM (metres, kg): a table-top plan needs far less, and the
#: translator's sums of positions and offsets stay finite (run-time bindings have the same bound).
MAX_MAGNITUDE = 1e3

PARAMETER_TYPES = ("position",)


class _Reader:
    """Builds the ASM value from the tree, collecting every problem."""

    def __init__(self) -> None:
        self.problems: list[ASMError] = []

    def fail(self, element: etree._Element, reason: str) -> None:
        self.problems.append(
            ASMError(reason, line=element.sourceline or 0, element=tag_name(element))
        )

    # -- small value readers -------------------------------------------------------------------

    def attributes(self, element, required: tuple[str, ...], optional: tuple[str, ...] = ()):
        for name in element.attrib:
            if name not in required + optional:
                valid = ", ".join(required + optional) or "none"
                self.fail(element, f"unknown attribute '{name}'; valid attributes: {valid}")
        for name in required:
            if not element.get(name, "").strip():
                self.fail(element, f"missing required attribute '{name}'")
        return {name: element.get(name) for name in required + optional}

    def numbers(self, element, text: str | None, count: int | tuple[int, ...], what: str):
        counts = (count,) if isinstance(count, int) else count
        words = (text or "").split()
        try:
            values = tuple(float(w) for w in words)
        except ValueError:
            values = None
        if values is None or len(values) not in counts or not all(map(math.isfinite, values)):
            expected = " or ".join(str(c) for c in counts)
            self.fail(
                element,
                f"{what}: expected exactly {expected} finite numbers, got '{(text or '').strip()}'",
            )
            return None
        if any(abs(v) > MAX_MAGNITUDE for v in values):
            self.fail(
                element,
                f"{what}: '{(text or '').strip()}' has a value beyond +-{MAX_MAGNITUDE:g} "
                "(metres, kg)",
            )
            return None
        return values

    def no_children(self, element) -> None:
        for child in element:
            self.fail(child, f"unexpected element '{tag_name(child)}' inside '{tag_name(element)}'")

    def only_children(self, element, valid: tuple[str, ...]) -> list:
        kept = []
        for child in element:
            if tag_name(child) in valid:
                kept.append(child)
            else:
                self.fail(
                    child, choices(tag_name(child), valid, f"element inside '{tag_name(element)}'")
                )
        return kept

    def position(self, element, objects: set[str], params: set[str]) -> Position | None:
        attrs = self.attributes(element, (), ("object", "param", "offset"))
        self.no_children(element)
        text = (element.text or "").strip()
        given = [f"{name}=" for name in ("object", "param") if attrs[name] is not None]
        given += ["'x y z'"] if text else []
        if len(given) != 1:
            got = "nothing" if not given else " and ".join(given)
            self.fail(
                element,
                "a position is exactly one of: literal 'x y z', object=NAME, "
                f"param=NAME (got {got})",
            )
            return None
        offset = (0.0, 0.0, 0.0)
        if attrs["offset"] is not None:
            offset = self.numbers(element, attrs["offset"], 3, "offset")
            if offset is None:
                return None
        line = element.sourceline or 0
        if text:
            xyz = self.numbers(element, text, 3, "position")
            return None if xyz is None else Position(xyz=xyz, offset=offset, line=line)
        if attrs["object"] is not None:
            if attrs["object"] not in objects:
                self.fail(
                    element,
                    choices(
                        attrs["object"],
                        sorted(objects) or ["(none declared)"],
                        "object in <environment>",
                    ),
                )
                return None
            return Position(object=attrs["object"], offset=offset, line=line)
        if attrs["param"] not in params:
            self.fail(
                element,
                choices(
                    attrs["param"],
                    sorted(params) or ["(none declared)"],
                    "parameter in <parameters>",
                ),
            )
            return None
        return Position(param=attrs["param"], offset=offset, line=line)

    # -- sections ------------------------------------------------------------------------------

    def parameters(self, element) -> list[ParameterDecl]:
        self.attributes(element, ())
        decls = []
        for child in self.only_children(element, ("parameter",)):
            attrs = self.attributes(child, ("name",), ("type", "default"))
            self.no_children(child)
            kind = attrs["type"] or "position"
            if kind not in PARAMETER_TYPES:
                self.fail(child, choices(kind, PARAMETER_TYPES, "parameter type"))
            default = None
            if attrs["default"] is not None:
                default = self.numbers(child, attrs["default"], 3, "default")
            if attrs["name"]:
                if any(d.name == attrs["name"] for d in decls):
                    self.fail(child, f"duplicate parameter name '{attrs['name']}'")
                decls.append(ParameterDecl(attrs["name"], kind, default, child.sourceline or 0))
        return decls

    def environment(self, element) -> list[EnvItem]:
        self.attributes(element, ())
        items: list[EnvItem] = []
        for child in self.only_children(element, ("object", "obstacle")):
            attrs = self.attributes(child, ("name", "shape", "size"), ("mass", "model"))
            if not attrs["name"] or not attrs["shape"] or not attrs["size"]:
                continue
            if any(i.name == attrs["name"] for i in items):
                self.fail(child, f"duplicate environment name '{attrs['name']}'")
            shape = attrs["shape"]
            if shape not in SHAPE_SIZES:
                self.fail(child, choices(shape, SHAPES, "shape"))
                continue
            size = self.numbers(child, attrs["size"], SHAPE_SIZES[shape], f"size of a {shape}")
            if size is not None and min(size) <= 0:
                self.fail(child, f"size values must be positive, got '{attrs['size']}'")
                size = None
            mass = None
            if attrs["mass"] is not None:
                values = self.numbers(child, attrs["mass"], 1, "mass")
                if values is not None and values[0] <= 0:
                    self.fail(child, f"mass must be positive (kg), got '{attrs['mass']}'")
                mass = values[0] if values else None
            position = approach = None
            for sub in self.only_children(child, ("position", "approach")):
                self.attributes(sub, ())
                self.no_children(sub)
                if tag_name(sub) == "position":
                    position = self.numbers(sub, sub.text, 3, "position")
                else:
                    approach = self.vector(sub, ParamSpec("approach", Kind.VECTOR))
            if not any(tag_name(s) == "position" for s in child):
                self.fail(
                    child, f"{tag_name(child)} '{attrs['name']}' needs a <position>x y z</position>"
                )
            if size is None or position is None:
                continue
            items.append(
                EnvItem(
                    attrs["name"],
                    tag_name(child),
                    shape,
                    size,
                    position,
                    mass,
                    approach,
                    attrs["model"],
                    child.sourceline or 0,
                )
            )
        return items

    def vector(self, element, spec: ParamSpec):
        values = self.numbers(element, element.text, 3, spec.name)
        if values is None:
            return None
        if abs(math.sqrt(sum(v * v for v in values)) - 1.0) <= 1e-9:
            # already a unit vector: kept as written, so that a written ASM reads back equal
            # (normalising again could change the last bit)
            return values
        try:
            return check_vector(spec, values)
        except ParameterError as exc:
            self.fail(element, str(exc))
            return None

    def state(self, element, objects: set[str], params: set[str]) -> State | None:
        attrs = self.attributes(element, ("name", "type"))
        name, kind = attrs["name"], attrs["type"]
        if not name or not kind:
            return None
        if kind not in STATE_TYPES:
            self.fail(element, choices(kind, STATE_TYPES, "state type"))
            return None
        line = element.sourceline or 0
        if kind in ("success", "failure"):
            self.no_children(element)
            return State(name, kind, {}, line)
        spec = PRIMITIVES[Primitive(kind)]
        values: dict[str, Any] = {}
        for child in element:
            tag = tag_name(child)
            try:
                param = spec.param(tag)
            except ParameterError as exc:
                self.fail(child, f"in state '{name}': {exc}")
                continue
            if tag in values:
                self.fail(child, f"parameter '{tag}' given twice in state '{name}'")
                continue
            value = self.param_value(child, param, objects, params)
            if value is not None:
                values[tag] = value
        try:
            check_state_params(spec.primitive, values)
        except ParameterError as exc:
            self.fail(element, f"in state '{name}': {exc}")
        for required in spec.required:
            if required not in values and not any(tag_name(c) == required for c in element):
                hint = " (a motion needs a target)" if required == "path" else ""
                self.fail(
                    element,
                    f"state '{name}' ({kind}) lacks the required parameter <{required}>{hint}",
                )
        return State(name, kind, values, line)

    def param_value(self, element, spec: ParamSpec, objects, params):
        if spec.kind is Kind.PATH:
            self.attributes(element, ())
            waypoints = [
                self.position(p, objects, params)
                for p in self.only_children(element, ("position",))
            ]
            if not len(element):
                self.fail(element, "a path needs at least one <position>")
            return tuple(waypoints) if waypoints and None not in waypoints else None
        if spec.kind is Kind.POSITION:
            return self.position(element, objects, params)
        self.attributes(element, ())
        self.no_children(element)
        text = (element.text or "").strip()
        if spec.kind is Kind.MOVEMENT:
            return self.enum(element, text, Movement, {}, "movement")
        if spec.kind is Kind.PRESHAPE:
            return self.enum(element, text, Preshape, PRESHAPE_ALIASES, "hand shape")
        if spec.kind is Kind.VECTOR:
            return self.vector(element, spec)
        try:
            return check_scalar(spec, text)
        except ParameterError as exc:
            self.fail(element, str(exc))
            return None

    def enum(self, element, text: str, enum: type, aliases, what: str):
        if text in aliases:
            return aliases[text]
        try:
            return enum(text)
        except ValueError:
            self.fail(element, choices(text, [e.value for e in enum] + list(aliases), what))
            return None

    def transition(self, element, names: set[str]) -> Transition | None:
        attrs = self.attributes(element, ("origin", "destination"))
        ok = True
        for end in ("origin", "destination"):
            if attrs[end] and attrs[end] not in names:
                self.fail(element, f"{end}: " + choices(attrs[end], sorted(names), "state"))
                ok = False
        events = []
        for child in element:
            self.attributes(child, ())
            try:
                event = Event(tag_name(child))
            except ValueError:
                self.fail(child, choices(tag_name(child), [e.value for e in Event], "event"))
                ok = False
                continue
            if event in events:
                self.fail(child, f"event '{event}' listed twice")
            events.append(event)
            self.no_children(child)
        if not len(element):
            self.fail(element, "a transition lists at least one event, e.g. <success/>")
            ok = False
        if not (ok and attrs["origin"] and attrs["destination"]):
            return None
        return Transition(
            attrs["origin"], attrs["destination"], tuple(events), element.sourceline or 0
        )


def _build(root: etree._Element, reader: _Reader) -> ASM | None:
    if tag_name(root) != "statemachine" or root.tag != "statemachine":
        reader.fail(root, f"the root element must be <statemachine>, not <{root.tag}>")
        return None
    attrs = reader.attributes(root, ("name",))
    sections = ("parameters", "environment", "state", "transition")
    children = reader.only_children(root, sections)
    params: list[ParameterDecl] = []
    items: list[EnvItem] = []
    for tag in ("parameters", "environment"):
        found = [c for c in children if tag_name(c) == tag]
        for extra in found[1:]:
            reader.fail(extra, f"<{tag}> given more than once")
        if found:
            if tag == "parameters":
                params = reader.parameters(found[0])
            else:
                items = reader.environment(found[0])
    objects = {i.name for i in items}
    param_names = {p.name for p in params}
    states: list[State] = []
    for element in (c for c in children if tag_name(c) == "state"):
        state = reader.state(element, objects, param_names)
        if state is None:
            continue
        if any(s.name == state.name for s in states):
            reader.fail(element, f"duplicate state name '{state.name}'")
            continue
        states.append(state)
    if not states and not any(tag_name(c) == "state" for c in children):
        reader.fail(root, "a statemachine needs at least one <state>")
    # Names of states that failed to read still count, so one mistake is reported once.
    names = {c.get("name") for c in children if tag_name(c) == "state" and c.get("name")}
    transitions = [reader.transition(c, names) for c in children if tag_name(c) == "transition"]
    terminal = {s.name for s in states if s.terminal}
    for transition in transitions:
        if transition is not None and transition.origin in terminal:
            reader.fail(
                _at(root, transition.line),
                f"'{transition.origin}' is a terminal state and cannot have outgoing transitions",
            )
    if not attrs["name"]:
        return None
    return ASM(
        attrs["name"],
        tuple(states),
        tuple(t for t in transitions if t is not None),
        tuple(params),
        tuple(items),
    )


def _at(root: etree._Element, line: int) -> etree._Element:
    for element in root.iter("transition"):
        if element.sourceline == line:
            return element
    return root


def _first_line(problems: list[ASMError]) -> list[ASMError]:
    return sorted(problems, key=lambda p: p.line)


def parse_asm(source: str | bytes | os.PathLike, *, validate: Callable | None = None) -> ASM:
    """Read an ASM from a path, or from XML text (``str`` starting with ``<``, or ``bytes``).

    Raises:
        ASMError: with ``file``, ``line``, ``element`` of the first problem and every problem
            found in ``.problems``.
    """
    data, file = read_source(source)
    try:
        root = safe_tree(data)
        reader = _Reader()
        asm = _build(root, reader)
        if not reader.problems:
            reader.problems.extend(schema_problems(root))
        if not reader.problems and asm is not None:
            reader.problems.extend(graph_problems(asm))
        if reader.problems:
            problems = _first_line(reader.problems)
            problems[0].problems = problems
            raise problems[0]
    except ASMError as exc:
        raise exc.with_file(file) from None
    assert asm is not None
    return ASM(asm.name, asm.states, asm.transitions, asm.parameters, asm.environment, file)
