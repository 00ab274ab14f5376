"""Write an :class:`~mp_gym.asm.model.ASM` as XML (the inverse of the parser)."""

from __future__ import annotations

from enum import Enum

from lxml import etree

from mp_gym.asm.model import ASM, EnvItem, Position
from mp_gym.vocabulary import PRIMITIVES, Kind, Primitive


def _num(value: float) -> str:
    return repr(float(value))  # shortest text that reads back to the same float


def _nums(values) -> str:
    return " ".join(_num(v) for v in values)


def _position(parent: etree._Element, tag: str, position: Position) -> None:
    element = etree.SubElement(parent, tag)
    if position.object is not None:
        element.set("object", position.object)
    if position.param is not None:
        element.set("param", position.param)
    if position.xyz is not None:
        element.text = _nums(position.xyz)
    if any(position.offset):
        element.set("offset", _nums(position.offset))


def _env_item(parent: etree._Element, item: EnvItem) -> None:
    element = etree.SubElement(
        parent, item.role, name=item.name, shape=item.shape, size=_nums(item.size)
    )
    if item.mass is not None:
        element.set("mass", _num(item.mass))
    if item.model is not None:
        element.set("model", item.model)
    etree.SubElement(element, "position").text = _nums(item.position)
    if item.approach is not None:
        etree.SubElement(element, "approach").text = _nums(item.approach)


def write_asm(asm: ASM) -> str:
    root = etree.Element("statemachine", name=asm.name)
    if asm.parameters:
        params = etree.SubElement(root, "parameters")
        for decl in asm.parameters:
            element = etree.SubElement(params, "parameter", name=decl.name, type=decl.type)
            if decl.default is not None:
                element.set("default", _nums(decl.default))
    if asm.environment:
        env = etree.SubElement(root, "environment")
        for item in asm.environment:
            _env_item(env, item)
    for state in asm.states:
        element = etree.SubElement(root, "state", name=state.name, type=state.type)
        if state.terminal:
            continue
        # Declaration order, so the text reads the same way as Table 1.
        for spec in PRIMITIVES[Primitive(state.type)].params:
            if spec.name not in state.params:
                continue
            value = state.params[spec.name]
            if spec.kind is Kind.PATH:
                path = etree.SubElement(element, spec.name)
                for waypoint in value:
                    _position(path, "position", waypoint)
            elif spec.kind is Kind.POSITION:
                _position(element, spec.name, value)
            elif spec.kind is Kind.VECTOR:
                etree.SubElement(element, spec.name).text = _nums(value)
            elif isinstance(value, Enum):
                etree.SubElement(element, spec.name).text = value.value
            else:
                etree.SubElement(element, spec.name).text = _num(value)
    for transition in asm.transitions:
        element = etree.SubElement(
            root, "transition", origin=transition.origin, destination=transition.destination
        )
        for event in transition.events:
            etree.SubElement(element, event.value)
    return etree.tostring(root, pretty_print=True, encoding="unicode")
