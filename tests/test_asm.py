"""The ASM language: every validation rule has a failing fixture asserting line and reason."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mp_gym import ASMError, load_asm
from mp_gym.asm import ASM, EnvItem, ParameterDecl, Position, State, Transition, write_asm
from mp_gym.paths import library_asms
from mp_gym.vocabulary import Event, Movement, Preshape

HEAD = '<statemachine name="t">\n'
GOOD_TAIL = (
    '<state name="done" type="success"/>\n<state name="fail" type="failure"/>\n'
    '<transition origin="a" destination="done"><success/></transition>\n</statemachine>'
)
MOVE_A = (
    '<state name="a" type="move"><path><position>0 0 0.2</position></path>'
    "<movement>free</movement></state>\n"
)


def test_library_asms_are_valid_and_round_trip():
    paths = library_asms()
    assert {p.name for p in paths} >= {"grasp_lift.xml", "push_away.xml", "pick_and_place.xml"}
    kinds = set()
    for path in paths:
        asm = load_asm(path)
        assert load_asm(write_asm(asm)) == asm
        kinds |= {s.type for s in asm.states}
    assert {"slide", "place", "release"} <= kinds


def test_fig2_reads_as_the_paper_draws_it():
    asm = load_asm(next(p for p in library_asms() if p.name == "grasp_lift.xml"))
    assert asm.initial.name == "approach"
    assert asm.state("preshape_hand").params["hand_shape"] is Preshape.PARALLEL
    assert asm.state("approach").params["movement"] is Movement.FREE
    lift = [t for t in asm.transitions if t.origin == "lift_object"]
    assert lift[0].events == (Event.SUCCESS, Event.GRASP_STABLE)
    assert lift[1].events == (Event.GRASP_LOST,)
    target = asm.state("approach").params["path"][0]
    assert target.object == "can" and target.offset == (0.0, 0.0, 0.18)


def test_minimal_valid_text():
    asm = load_asm(HEAD + MOVE_A + GOOD_TAIL)
    assert asm.name == "t" and [s.name for s in asm.states] == ["a", "done", "fail"]


# (xml, line, element, substring of the reason)
INVALID = {
    "wrong root": ('<machine name="t"/>', 1, "machine", "root element must be <statemachine>"),
    "unknown state type": (
        HEAD + '<state name="a" type="grap"/>\n' + GOOD_TAIL,
        2,
        "state",
        "unknown state type 'grap' (did you mean 'grasp'?)",
    ),
    "unknown event": (
        HEAD + MOVE_A + '<state name="done" type="success"/>\n'
        '<transition origin="a" destination="done"><sucess/></transition>\n'
        "</statemachine>",
        4,
        "sucess",
        "unknown event 'sucess'",
    ),
    "unknown movement": (
        HEAD + '<state name="a" type="move"><path><position>0 0 0.2</position>'
        "</path>\n<movement>fast</movement></state>\n" + GOOD_TAIL,
        3,
        "movement",
        "unknown movement 'fast'; valid: free, guarded, constrained",
    ),
    "unknown preshape": (
        HEAD + '<state name="a" type="grasp">\n<hand_shape>claw</hand_shape></state>\n' + GOOD_TAIL,
        3,
        "hand_shape",
        "unknown hand shape 'claw'",
    ),
    "duplicate state": (HEAD + MOVE_A + MOVE_A + GOOD_TAIL, 3, "state", "duplicate state name 'a'"),
    "transition to missing state": (
        HEAD + MOVE_A + '<state name="done" type="success"/>\n'
        '<transition origin="a" destination="dne"><success/></transition>\n</statemachine>',
        4,
        "transition",
        "destination: unknown state 'dne' (did you mean 'done'?)",
    ),
    "transition from missing state": (
        HEAD
        + MOVE_A
        + GOOD_TAIL.replace("</statemachine>", "")
        + '<transition origin="b" destination="done"><success/></transition>\n</statemachine>',
        6,
        "transition",
        "origin: unknown state 'b'",
    ),
    "unreachable state": (
        HEAD + MOVE_A + '<state name="b" type="move"><path><position>0 0 0.2</position></path>'
        "<movement>free</movement></state>\n" + '<state name="done" type="success"/>\n'
        '<transition origin="a" destination="done"><success/></transition>\n'
        '<transition origin="b" destination="done"><success/></transition>\n</statemachine>',
        3,
        "state",
        "state 'b' is unreachable from the first state 'a'",
    ),
    "no terminal reachable": (
        HEAD + MOVE_A + '<state name="b" type="move"><path><position>0 0 0.2</position></path>'
        "<movement>free</movement></state>\n"
        + GOOD_TAIL.replace("</statemachine>", "")
        + '<transition origin="a" destination="b"><timeout/></transition>\n</statemachine>',
        3,
        "state",
        "no terminal state (success or failure) is reachable from state 'b'",
    ),
    "missing target": (
        HEAD + '<state name="a" type="move"><movement>free</movement></state>\n' + GOOD_TAIL,
        2,
        "state",
        "lacks the required parameter <path> (a motion needs a target)",
    ),
    "missing movement": (
        HEAD + '<state name="a" type="push"><path><position>0 0 0</position>'
        "</path></state>\n" + GOOD_TAIL,
        2,
        "state",
        "<movement>",
    ),
    "position with two numbers": (
        HEAD + '<state name="a" type="move"><path>\n<position>0 0.1</position></path>'
        "<movement>free</movement></state>\n" + GOOD_TAIL,
        3,
        "position",
        "expected exactly 3 finite numbers, got '0 0.1'",
    ),
    "position not finite": (
        HEAD + '<state name="a" type="move"><path>\n<position>0 nan 1</position></path>'
        "<movement>free</movement></state>\n" + GOOD_TAIL,
        3,
        "position",
        "3 finite numbers",
    ),
    "position both literal and object": (
        HEAD + '<environment><object name="c" shape="sphere" size="0.03"><position>0 0 0.03'
        '</position></object></environment>\n<state name="a" type="move"><path>\n'
        '<position object="c">0 0 1</position></path><movement>free</movement></state>\n'
        + GOOD_TAIL,
        4,
        "position",
        "exactly one of",
    ),
    "unknown object": (
        HEAD + '<state name="a" type="move"><path>\n<position object="cup"/>'
        "</path><movement>free</movement></state>\n" + GOOD_TAIL,
        3,
        "position",
        "unknown object in <environment> 'cup'",
    ),
    "undeclared parameter": (
        HEAD + '<parameters><parameter name="pick"/></parameters>\n<state name="a" type="move">'
        '<path>\n<position param="pik"/></path><movement>free</movement></state>\n' + GOOD_TAIL,
        4,
        "position",
        "unknown parameter in <parameters> 'pik' (did you mean 'pick'?)",
    ),
    "parameter of another primitive": (
        HEAD + '<state name="a" type="grasp">\n<movement>free</movement></state>\n' + GOOD_TAIL,
        3,
        "movement",
        "in state 'a': 'movement' is a parameter of move, transport, place and push; grasp takes "
        "hand_shape, pregrasp_size, grip_force, timeout",
    ),
    "scalar out of range": (
        HEAD + '<state name="a" type="grasp">\n<timeout>-3</timeout></state>\n' + GOOD_TAIL,
        3,
        "timeout",
        "outside [0.01, 600] s",
    ),
    "unknown section": (
        HEAD + "<sate/>\n" + MOVE_A + GOOD_TAIL,
        2,
        "sate",
        "unknown element inside 'statemachine' 'sate' (did you mean 'state'?)",
    ),
    "missing attribute": (
        HEAD + '<state type="success"/>\n' + MOVE_A + GOOD_TAIL,
        2,
        "state",
        "missing required attribute 'name'",
    ),
    "unknown attribute": (
        HEAD.replace(
            '">',
            '" xmlns:xsi="http://www.w3.org/2001/XMLSchema-'
            'instance" xsi:schemaLocation="http://127.0.0.1:9/x.xsd">',
        )
        + MOVE_A
        + GOOD_TAIL,
        1,
        "statemachine",
        "unknown attribute",
    ),
    "terminal with a transition": (
        HEAD
        + MOVE_A
        + GOOD_TAIL.replace("</statemachine>", "")
        + '<transition origin="done" destination="a"><success/></transition>\n</statemachine>',
        6,
        "transition",
        "'done' is a terminal state",
    ),
    "transition without event": (
        HEAD
        + MOVE_A
        + GOOD_TAIL.replace("</statemachine>", "")
        + '<transition origin="a" destination="fail"/>\n</statemachine>',
        6,
        "transition",
        "at least one event",
    ),
    "malformed XML": (
        HEAD + "<state name='a' type='move'>\n</statemachine>",
        3,
        "",
        "malformed XML",
    ),
    "bad env shape": (
        HEAD + '<environment>\n<object name="c" shape="cube" size="1"><position>0 0 0'
        "</position></object></environment>\n" + MOVE_A + GOOD_TAIL,
        3,
        "object",
        "unknown shape 'cube'; valid: box, cylinder, sphere",
    ),
    "no state": ('<statemachine name="t"/>', 1, "statemachine", "at least one <state>"),
    "schema: environment after states": (
        HEAD
        + MOVE_A
        + GOOD_TAIL.replace("</statemachine>", "")
        + "<environment/>\n</statemachine>",
        6,
        "environment",
        "schema: This element is not expected",
    ),
}


@pytest.mark.parametrize("case", sorted(INVALID))
def test_invalid_input_is_located(case):
    xml, line, element, reason = INVALID[case]
    with pytest.raises(ASMError) as info:
        load_asm(xml)
    error = info.value
    assert reason in error.reason, error.reason
    assert error.line == line, (error.line, error.reason)
    assert error.element == element
    assert str(error).startswith(f"<string>:{line}:")


def test_every_problem_is_reported_in_order(tmp_path):
    path = tmp_path / "two.xml"
    path.write_text(
        HEAD + '<state name="a" type="grap"/>\n<state name="b" type="mvoe"/>\n' + GOOD_TAIL
    )
    with pytest.raises(ASMError) as info:
        load_asm(path)
    assert [p.line for p in info.value.problems] == [2, 3]
    assert all(p.file == str(path) for p in info.value.problems)


def test_missing_file_is_an_asm_error(tmp_path):
    with pytest.raises(ASMError, match="cannot read the file"):
        load_asm(tmp_path / "nope.xml")


# -- round trip over generated machines ----------------------------------------------------------

names = st.text(alphabet="abcdefghij_", min_size=1, max_size=8)
coords = st.floats(min_value=-2, max_value=2, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(coords, coords, coords)


@st.composite
def machines(draw):
    state_names = draw(st.lists(names, min_size=1, max_size=5, unique=True))
    items = [
        EnvItem(
            "obj",
            "object",
            "sphere",
            (0.03,),
            draw(vec3),
            mass=draw(st.none() | st.floats(0.01, 3)),
        )
    ]
    params = [ParameterDecl("p", "position", draw(st.none() | vec3))]

    def position():
        kind = draw(st.sampled_from(["literal", "object", "param"]))
        offset = draw(vec3)
        if kind == "literal":
            return Position(xyz=draw(vec3), offset=offset)
        return (
            Position(object="obj", offset=offset)
            if kind == "object"
            else Position(param="p", offset=offset)
        )

    states = []
    for name in state_names:
        kind = draw(
            st.sampled_from(["move", "transport", "place", "push", "slide", "grasp", "release"])
        )
        values = {}
        if kind in ("move", "transport", "place", "push", "slide"):
            values["path"] = tuple(position() for _ in range(draw(st.integers(1, 3))))
        if kind in ("move", "transport", "place", "push"):
            values["movement"] = draw(st.sampled_from(list(Movement)))
        if kind in ("move", "grasp"):
            values["hand_shape"] = draw(st.sampled_from(list(Preshape)))
        if draw(st.booleans()):
            values["timeout"] = draw(st.floats(0.01, 600))
        states.append(State(name, kind, values))
    states += [State("zz_ok", "success"), State("zz_fail", "failure")]
    transitions = [Transition(name, "zz_ok", (Event.SUCCESS,)) for name in state_names]
    transitions += [
        Transition(
            state_names[0],
            s,
            draw(
                st.lists(st.sampled_from(list(Event)), min_size=1, max_size=3, unique=True).map(
                    tuple
                )
            ),
        )
        for s in state_names[1:]
    ]
    return ASM(draw(names), tuple(states), tuple(transitions), tuple(params), tuple(items))


@settings(max_examples=150, deadline=None, derandomize=True)
@given(machines())
def test_write_then_parse_gives_an_equal_asm(asm):
    text = write_asm(asm)
    again = load_asm(text)
    assert again == asm
    assert write_asm(again) == text


def test_committed_xsd_is_generated_from_the_vocabulary():
    from mp_gym.asm.schema import generate_xsd
    from mp_gym.paths import asm_dir

    assert (asm_dir() / "asm.xsd").read_text() == generate_xsd(), (
        "asm/asm.xsd is stale: run `python -m mp_gym.asm.schema > asm/asm.xsd`"
    )
