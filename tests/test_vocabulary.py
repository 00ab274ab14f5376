import math

import pytest

from mp_gym import PRIMITIVES, Event, ParameterError, Primitive
from mp_gym.vocabulary import (
    MOTION_PRIMITIVES,
    Kind,
    check_scalar,
    check_vector,
    parse_movement,
    parse_preshape,
    primitive_spec,
)


def test_the_seven_primitives_and_five_events():
    assert [p.value for p in Primitive] == [
        "move",
        "transport",
        "place",
        "push",
        "slide",
        "grasp",
        "release",
    ]
    assert [e.value for e in Event] == [
        "success",
        "grasp_stable",
        "grasp_lost",
        "timeout",
        "hardware_failure",
    ]
    assert set(PRIMITIVES) == set(Primitive)


def test_table1_required_parameters():
    for primitive in ("move", "transport", "place", "push"):
        assert primitive_spec(primitive).required == ("path", "movement")
    assert primitive_spec("slide").required == ("path",)
    assert primitive_spec("grasp").required == ()
    assert primitive_spec("release").required == ()
    assert {
        Primitive(p) for p in ("move", "transport", "place", "push", "slide")
    } == MOTION_PRIMITIVES


def test_every_scalar_declares_a_unit_and_range():
    for spec in PRIMITIVES.values():
        for param in spec.params:
            if param.kind is Kind.SCALAR:
                assert param.unit and math.isfinite(param.low) and math.isfinite(param.high)
                assert param.doc


def test_aliases_and_errors_name_valid_choices():
    assert parse_preshape("pinch_grasp_preshape").value == "parallel"
    with pytest.raises(ParameterError, match="did you mean 'spherical'"):
        parse_preshape("spherial")
    with pytest.raises(ParameterError, match="valid: free, guarded, constrained"):
        parse_movement("fast")
    with pytest.raises(ParameterError, match="valid: move, transport"):
        primitive_spec("teleport")
    with pytest.raises(ParameterError, match="valid: hand_shape, pregrasp_size"):
        primitive_spec("grasp").param("force")


def test_scalar_and_vector_checks():
    timeout = primitive_spec("move").param("timeout")
    assert check_scalar(timeout, "2.5") == 2.5
    for bad in ("nan", "inf", -1, "abc", None):
        with pytest.raises(ParameterError, match="timeout"):
            check_scalar(timeout, bad)
    approach = primitive_spec("move").param("approach")
    assert check_vector(approach, (0, 0, -2)) == (0.0, 0.0, -1.0)
    for bad in ((0, 0, 0), (1, 2), ("a", 1, 1), (math.nan, 0, 1)):
        with pytest.raises(ParameterError):
            check_vector(approach, bad)
