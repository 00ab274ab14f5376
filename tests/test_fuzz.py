"""Fuzzing parse + validate + translate: plans from strangers never crash the reader.

The oracle is ``baselines/fuzz_asm.py: check`` (also the atheris target for long runs): only
``MpGymError`` subclasses, every ``ASMError`` located at a line >= 1, a stable round trip for
every accepted ASM, and translation for both embodiments raising nothing else. Inputs are ASMs
generated from the vocabulary and the library ``asm/*.xml``, mutated (byte flips, element and
attribute deletion / duplication, random tags, nan / inf / huge numbers, deep nesting, unicode).

Derandomized: the same 1,000 inputs every run (10,000 under ``pytest -m slow``). Each input is
drawn from a seed that hypothesis picks (a failure names it: rerun it with
``FUZZ.sample(random.Random(seed))``); seeds are cheaper than ``st.randoms()`` by a factor of four.
"""

import importlib.util
import math
import random
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mp_gym import ASMError, MpGymError, load_asm
from mp_gym.asm import ASM, EnvItem, ParameterDecl, Position, State, Transition, write_asm
from mp_gym.translation import translate
from mp_gym.vocabulary import Event, Movement, Preshape

ROOT = Path(__file__).resolve().parents[1]


def _load_fuzzer():
    spec = importlib.util.spec_from_file_location("fuzz_asm", ROOT / "baselines" / "fuzz_asm.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


FUZZ = _load_fuzzer()
check = FUZZ.check

FUZZ_SETTINGS = dict(
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=list(HealthCheck),
)


# -- generated and mutated ASMs ------------------------------------------------------------------


SEEDS = st.integers(min_value=0, max_value=2**64 - 1)


@settings(max_examples=1000, **FUZZ_SETTINGS)
@given(SEEDS)
def test_generated_and_mutated_asms(seed):
    check(FUZZ.sample(random.Random(seed)))


@pytest.mark.slow
@settings(max_examples=10_000, **FUZZ_SETTINGS)
@given(SEEDS)
def test_generated_and_mutated_asms_long(seed):
    check(FUZZ.sample(random.Random(seed)))


def test_the_fuzzer_reaches_both_verdicts_and_every_mutation():
    """The generator is not all noise: a fair share of inputs is accepted (and translated)."""
    counts = FUZZ.run_random(300, seed=11)
    assert counts["accepted"] >= 45 and counts["rejected"] >= 100, counts
    rnd = random.Random(5)
    seed = FUZZ.LIBRARY[0].read_bytes()
    for mutation in FUZZ.MUTATIONS:
        for _ in range(5):
            check(mutation(seed, rnd))


# -- hypothesis-native inputs: raw bytes, arbitrary text, every number slot ------------------------

MINIMAL = (
    '<statemachine name="t">\n'
    '  <parameters><parameter name="p" default="0 0 0.1"/></parameters>\n'
    '  <environment><object name="o" shape="box" size="0.02 0.02 0.02" mass="0.1">'
    "<position>0 0 0.02</position><approach>0 0 -1</approach></object></environment>\n"
    '  <state name="a" type="move"><path><position offset="0 0 0.1">{0}</position>'
    '<position object="o" offset="{1}"/></path><movement>free</movement>'
    "<yaw>{2}</yaw><timeout>{3}</timeout><approach>{4}</approach></state>\n"
    '  <state name="ok" type="success"/><state name="no" type="failure"/>\n'
    '  <transition origin="a" destination="ok"><success/></transition>\n'
    "</statemachine>\n"
)
GOOD_SLOTS = ("0 0 0.2", "0 0 0.1", "10", "5", "0 0 -1")


@settings(max_examples=300, **FUZZ_SETTINGS)
@given(st.binary(max_size=3000))
def test_raw_bytes(data):
    check(data)


@settings(max_examples=300, **FUZZ_SETTINGS)
@given(st.text(max_size=500))
def test_arbitrary_text_in_every_value_slot(text):
    for slot in range(len(GOOD_SLOTS)):
        values = list(GOOD_SLOTS)
        values[slot] = text.replace("<", "").replace("&", "")
        try:
            document = MINIMAL.format(*values)
        except (IndexError, KeyError, ValueError):
            continue
        check(document.encode("utf-8", "surrogatepass"))
        if not any(0xD800 <= ord(c) <= 0xDFFF for c in document):
            check(document)  # the str path as well


NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(allow_nan=True, allow_infinity=True).map(str),
    st.integers(min_value=-(10**400), max_value=10**400).map(str),
    st.sampled_from(FUZZ.ODD_NUMBERS),
)


@settings(max_examples=300, **FUZZ_SETTINGS)
@given(st.lists(NUMBERS, min_size=13, max_size=13))
def test_any_number_in_every_number_slot(numbers):
    values = [
        " ".join(numbers[0:3]),
        " ".join(numbers[3:6]),
        numbers[6],
        numbers[7],
        " ".join(numbers[8:11]),
    ]
    verdict = check(MINIMAL.format(*values).encode())
    finite = all(_finite(n) for n in numbers[:11])
    if verdict == "accepted":
        assert finite, numbers


def _finite(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except (ValueError, OverflowError):
        return False


@settings(max_examples=200, **FUZZ_SETTINGS)
@given(st.text(min_size=0, max_size=60))
def test_any_name(name):
    """Names are opaque text: any XML-legal one is accepted and reads back the same."""
    escaped = name.replace("&", "&amp;").replace("<", "&lt;").replace('"', "&quot;")
    document = MINIMAL.format(*GOOD_SLOTS).replace('name="a"', f'name="{escaped}"', 1)
    document = document.replace('origin="a"', f'origin="{escaped}"')
    try:
        document.encode("utf-8")
    except UnicodeEncodeError:
        return
    check(document.encode())


# -- ASMs built in Python (no parser in between) reach the translator ------------------------------

ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
ANY_VEC = st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT)


@st.composite
def python_asms(draw):
    position = st.one_of(
        st.builds(Position, xyz=ANY_VEC, offset=ANY_VEC),
        st.builds(Position, object=st.just("o"), offset=ANY_VEC),
        st.builds(Position, param=st.just("p"), offset=ANY_VEC),
    )
    kind = draw(st.sampled_from(["move", "transport", "place", "push", "slide", "grasp"]))
    params = {}
    if kind != "grasp":
        params["path"] = tuple(draw(st.lists(position, min_size=0, max_size=3)))
        params["movement"] = draw(st.sampled_from(list(Movement)))
    else:
        params["hand_shape"] = draw(st.sampled_from(list(Preshape)))
        params["grip_force"] = draw(ANY_FLOAT)
    if draw(st.booleans()):
        params["timeout"] = draw(ANY_FLOAT)
    if kind in ("move", "transport", "place", "push") and draw(st.booleans()):
        params["approach"] = draw(ANY_VEC)
        params["yaw"] = draw(ANY_FLOAT)
    item = EnvItem("o", "object", "sphere", (0.03,), draw(ANY_VEC))
    return ASM(
        "py",
        (State("a", kind, params), State("ok", "success"), State("no", "failure")),
        (Transition("a", "ok", (Event.SUCCESS,)),),
        (ParameterDecl("p", "position", draw(st.none() | ANY_VEC)),),
        (item,),
    )


@settings(max_examples=300, **FUZZ_SETTINGS)
@given(python_asms())
def test_python_built_asms_translate_or_raise_mp_gym_errors(asm):
    for factory in FUZZ.FACTORIES.values():
        try:
            fsm = translate(asm, factory)
        except MpGymError:
            continue
        state = fsm.states["a"]
        assert math.isfinite(state.timeout) and state.timeout > 0


# -- regressions: the crashes and wrong answers the fuzzer found ----------------------------------


def test_regression_not_utf8_is_located_at_its_line():
    with pytest.raises(ASMError) as info:
        load_asm(b'<statemachine name="t">\n\n<state name="\xff"/></statemachine>')
    assert info.value.line == 3 and info.value.kind == "parse"


def test_regression_size_and_compression_refusals_have_a_line():
    import gzip

    for data in (b"<a>" + b" " * (1 << 21), gzip.compress(b"<statemachine/>")):
        with pytest.raises(ASMError) as info:
            load_asm(data)
        assert info.value.line == 1


@pytest.mark.parametrize(
    "source", ["\x00.xml", "\ud800.xml", "<statemachine name='\ud800'/>", "x" * 5000]
)
def test_regression_odd_str_sources_are_asm_errors(source):
    """A NUL or a lone surrogate used to escape as ValueError / UnicodeEncodeError."""
    with pytest.raises(ASMError):
        load_asm(source)


def test_regression_a_huge_approach_no_longer_overflows_to_a_zero_vector():
    document = MINIMAL.format("0 0 0.2", "0 0 0.1", "10", "5", "1e300 -0.3 4.9e-324")
    with pytest.raises(ASMError, match="beyond"):
        load_asm(document)
    assert check(document.encode()) == "rejected"


def test_regression_huge_coordinates_are_refused_before_translation_makes_inf():
    document = MINIMAL.format("1e308 0 0", "1e308 0 0", "10", "5", "0 0 -1")
    with pytest.raises(ASMError, match="beyond"):
        load_asm(document)


def test_regression_a_normalised_approach_reads_back_bit_for_bit():
    document = MINIMAL.format("0 0 0.2", "0 0 0.1", "10", "5", "0.2 1.0 -0.000935")
    asm = load_asm(document)
    assert load_asm(write_asm(asm)) == asm
    assert check(document.encode()) == "accepted"


def test_regression_python_built_nan_parameters_are_translation_errors():
    factory = FUZZ.FACTORIES["melfa"]
    nan = float("nan")
    cases = [
        {"path": (Position(xyz=(nan, 0.0, 0.1)),), "movement": Movement.FREE},
        {"path": (Position(xyz=(0.0, 0.0, 0.1), offset=(0.0, 0.0)),), "movement": Movement.FREE},
        {"path": (), "movement": Movement.FREE},
        {"path": (Position(xyz=(0.0, 0.0, 0.1)),), "movement": Movement.FREE, "timeout": nan},
        {"path": (Position(xyz=(0, 0, 0.1)),), "movement": Movement.FREE, "approach": (0, 0, 0)},
        {"path": (Position(xyz=(0, 0, 0.1)),), "movement": Movement.FREE, "speed": 1.0},
    ]
    for params in cases:
        asm = ASM(
            "py",
            (State("a", "move", params), State("ok", "success"), State("no", "failure")),
            (Transition("a", "ok", (Event.SUCCESS,)),),
        )
        with pytest.raises(MpGymError):
            translate(asm, factory)


# -- the atheris target ----------------------------------------------------------------------------


def test_atheris_target_imports_and_runs_without_atheris(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "atheris", None)  # `import atheris` raises ImportError
    module = _load_fuzzer()
    assert module.atheris is None
    module.test_one_input(FUZZ.LIBRARY[0].read_bytes())
    assert module.custom_mutator(b"<statemachine/>", 100, 3)
    monkeypatch.chdir(tmp_path)
    assert module.main(["fuzz_asm.py", "-n", "20", "--seed", "1"]) == 0
    with pytest.raises(SystemExit, match="atheris is not installed"):
        module.main(["fuzz_asm.py", "-atheris"])
