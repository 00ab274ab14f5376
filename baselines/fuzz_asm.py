"""Fuzz the ASM reader and the translator: parse + validate + translate, for long runs.

Every input goes through :func:`check`, the oracle that ``tests/test_fuzz.py`` also uses:

- ``mp_gym.load_asm`` either returns an ASM or raises an ``ASMError`` whose problems all carry a
  line number >= 1 (for any non-empty input); any other exception is a finding;
- an accepted ASM writes back to XML that reads back to an equal ASM and writes to the same text
  (the round trip is stable);
- it translates for every embodiment (factories built without a robot), unbound and with every
  parameter bound, raising nothing but ``MpGymError`` subclasses.

Inputs are ASMs generated from the vocabulary (:func:`generate`) and the library ``asm/*.xml``,
then mutated (:func:`mutate`): byte flips, insertions, deletions, truncation, element and
attribute deletion and duplication, random tags, numbers turned into nan / inf / huge values,
deep nesting and unicode.

Two ways to run it::

    # coverage-guided, with atheris (libFuzzer); extra arguments go to libFuzzer
    pip install --target /tmp/atheris atheris        # outside the project's venv
    PYTHONPATH=/tmp/atheris python baselines/fuzz_asm.py -atheris [CORPUS_DIR] \\
        -max_total_time=3600 -rss_limit_mb=2048

    # without atheris: the same oracle over N generated and mutated inputs (seeded, repeatable)
    python baselines/fuzz_asm.py -n 100000 --seed 0

With atheris, the corpus directory (created and seeded with ``asm/*.xml`` when empty) keeps the
inputs that found new coverage, and a custom mutator applies this module's structure-aware
mutations to half of libFuzzer's inputs. A crash is written as ``crash-<sha1>`` by libFuzzer;
reproduce it with ``python baselines/fuzz_asm.py --replay crash-<sha1>``.

Atheris ships wheels for CPython up to 3.11 on x86-64 Linux (atheris 3.0); where it does not
install (other Pythons, no wheel, no clang to build it), this module still imports, ``check``,
``generate`` and ``mutate`` still work, and the fallback loop runs (``-n``).
"""

from __future__ import annotations

import argparse
import contextlib
import random
import re
import sys
import time
from pathlib import Path

from lxml import etree

from mp_gym import embodiments
from mp_gym.asm import load_asm, write_asm
from mp_gym.errors import ASMError, MpGymError
from mp_gym.translation import translate
from mp_gym.vocabulary import (
    PRESHAPE_ALIASES,
    PRIMITIVES,
    STATE_TYPES,
    Event,
    Kind,
    Movement,
    Preshape,
)

try:  # optional: coverage-guided runs
    import atheris
except ImportError:  # pragma: no cover - depends on the machine
    atheris = None

ROOT = Path(__file__).resolve().parents[1]
LIBRARY = tuple(sorted((ROOT / "asm").glob("*.xml")))

#: Factories built without a robot: they translate but cannot execute.
FACTORIES = {name: embodiments.factory(name) for name in embodiments.names()}

# -- the oracle -----------------------------------------------------------------------------------


class Finding(AssertionError):
    """The oracle's verdict on an input that broke a property (not a crash: a wrong answer)."""


def check(data: bytes | str) -> str:
    """Run ``data`` through parse + validate + translate; ``"accepted"`` or ``"rejected"``.

    Raises :class:`Finding` when a property fails; any exception other than an ``MpGymError``
    propagates (that is a crash).
    """
    try:
        asm = load_asm(data)
    except ASMError as exc:
        if data.strip():
            unlocated = [p.location() for p in exc.problems if p.line < 1]
            if unlocated:
                raise Finding(f"rejection without a line number: {unlocated[:3]}") from None
        if not exc.problems or exc.problems[0] is not exc:
            raise Finding("ASMError.problems must list the error first") from None
        return "rejected"
    text = write_asm(asm)
    try:
        again = load_asm(text)
    except ASMError as exc:
        raise Finding(f"accepted ASM writes XML that does not read back: {exc}\n{text}") from None
    if again != asm:
        raise Finding(f"round trip changed the ASM:\n{asm}\n!=\n{again}")
    if write_asm(again) != text:
        raise Finding("round trip is not stable: writing twice gives different text")
    bound = {p.name: (0.01, -0.02, 0.1) for p in asm.parameters}
    for factory in FACTORIES.values():
        for bindings in ({}, bound):
            with contextlib.suppress(MpGymError):
                translate(asm, factory, bindings)
    return "accepted"


# -- generation -----------------------------------------------------------------------------------

#: Numbers worth trying where the language expects one.
ODD_NUMBERS = (
    "nan", "NaN", "-nan", "inf", "-inf", "Infinity", "1e309", "-1e309", "1e308", "-1.7e308",
    "1e-400", "4.9e-324", "-0", "+1", "1_000", "0x10", "1e", ".", "-", "1.5.2", "١٢", "１",
    "9" * 400, "1e999999", " ", "0.1 0.2", "1,2,3",
)  # fmt: skip
ODD_TEXT = (
    "é", "中文", "\u202e", "\u200b", "\ufeff", "\U0001f600", "e\u0301", "\u2028", "ǅ", "ß",
    "\U00010400", "Ω", "ﬁ", "İ", "\u00a0", "&amp;", "&lt;", "]]>", "'", '"', "\t", "\n",
)  # fmt: skip
UNICODE_BYTES = (
    "é".encode(), "\U0001f600".encode(), b"\xed\xa0\x80", b"\xc0\x80", b"\xff", b"\xfe\xff",
    b"\xef\xbb\xbf", b"\x00", b"\x1b", b"\xf4\x90\x80\x80", b"\xe2\x80\xae",
)  # fmt: skip
RANDOM_TAGS = (
    *STATE_TYPES, *(e.value for e in Event), "statemachine", "state", "transition", "parameters",
    "parameter", "environment", "object", "obstacle", "position", "approach", "path", "xi:include",
    "a", "x", "Statemachine", "STATE", "état", "中",
    *{p.name for spec in PRIMITIVES.values() for p in spec.params},
)  # fmt: skip
RANDOM_ATTRS = ("name", "type", "origin", "destination", "object", "param", "offset", "shape",
                "size", "mass", "model", "default", "id", "xmlns", "x")  # fmt: skip


def _odd(rnd: random.Random) -> bool:
    """Whether to draw an odd value this time (each generated ASM has its own rate)."""
    return rnd.random() < getattr(rnd, "odd", 0.2)


def _number(rnd: random.Random) -> str:
    if _odd(rnd):
        if rnd.random() < 0.4:
            return repr(rnd.choice([0.0, 0.01, 600.0, 601.0, -1.0, 1e3, 1001.0, 1e300]))
        return rnd.choice(ODD_NUMBERS)
    return repr(round(rnd.uniform(-0.3, 0.3), rnd.randint(0, 6)))


def _numbers(rnd: random.Random, n: int) -> str:
    if _odd(rnd) and rnd.random() < 0.3:
        n = rnd.choice([0, 1, 2, 4])
    return " ".join(_number(rnd) for _ in range(n))


def _name(rnd: random.Random, pool: list[str] | None = None) -> str:
    if pool and not _odd(rnd):
        return rnd.choice(pool)
    if not _odd(rnd):
        return "".join(rnd.choice("abcdefghij_") for _ in range(rnd.randint(1, 6)))
    if rnd.random() < 0.7:
        return rnd.choice(ODD_TEXT) + str(rnd.randint(0, 9))
    return rnd.choice(["", " ", " a", "a ", "a b", "x" * 300])


def _position(parent, rnd, objects, params, tag="position") -> None:
    element = etree.SubElement(parent, tag)
    kind = rnd.choice(["literal", "object", "param", "literal"])
    if kind == "object" and _odd(rnd):  # a reference to nothing declared
        objects = objects or ["nothing"]
    if kind == "literal" or (kind == "object" and not objects) or (kind == "param" and not params):
        element.text = _numbers(rnd, 3)
    elif kind == "object":
        element.set("object", _name(rnd, objects))
    else:
        element.set("param", _name(rnd, params))
    if rnd.random() < 0.5:
        element.set("offset", _numbers(rnd, 3))


def _parameter_value(element, spec, rnd, objects, params) -> None:
    if spec.kind is Kind.PATH:
        for _ in range(rnd.choice([0, 4]) if _odd(rnd) else rnd.choice([1, 1, 2, 3])):
            _position(element, rnd, objects, params)
    elif spec.kind is Kind.POSITION:
        _position(element.getparent(), rnd, objects, params, tag=spec.name)
        element.getparent().remove(element)
    elif spec.kind is Kind.MOVEMENT:
        odd = ["fast", " free ", "", "FREE"] if _odd(rnd) else []
        element.text = rnd.choice(odd or [m.value for m in Movement])
    elif spec.kind is Kind.PRESHAPE:
        odd = ["claw", "Open", ""] if _odd(rnd) else []
        element.text = rnd.choice(odd or [*(p.value for p in Preshape), *PRESHAPE_ALIASES])
    elif spec.kind is Kind.VECTOR:
        element.text = _numbers(rnd, 3)
    else:
        lo = spec.low if spec.low > -1e9 else -1e3
        hi = spec.high if spec.high < 1e9 else 1e3
        element.text = _number(rnd) if _odd(rnd) else repr(rnd.uniform(lo, hi))


def generate(rnd: random.Random) -> bytes:
    """A random ASM from the vocabulary: valid or a little off (each draws its own rate of odd
    values: none for about a third of them)."""
    rnd.odd = rnd.choice([0.0, 0.0, 0.01, 0.03, 0.1, 0.3])
    root = etree.Element("statemachine", name=_name(rnd))
    params = list(dict.fromkeys(_name(rnd) for _ in range(rnd.choice([0, 0, 1, 2]))))
    objects = list(dict.fromkeys(_name(rnd) for _ in range(rnd.choice([0, 1, 1, 2]))))
    if params:
        section = etree.SubElement(root, "parameters")
        for name in params:
            element = etree.SubElement(section, "parameter", name=name)
            if rnd.random() < 0.5:
                element.set("type", "pose" if _odd(rnd) else "position")
            if rnd.random() < 0.6:
                element.set("default", _numbers(rnd, 3))
    if objects:
        section = etree.SubElement(root, "environment")
        for name in objects:
            shape = "cone" if _odd(rnd) else rnd.choice(["box", "cylinder", "sphere"])
            size = {"box": 3, "cylinder": 2, "sphere": 1}.get(shape, 2)
            element = etree.SubElement(
                section,
                rnd.choice(["object", "object", "obstacle"]),
                name=name,
                shape=shape,
                size=" ".join(repr(rnd.uniform(0.005, 0.1)) for _ in range(size)),
            )
            if rnd.random() < 0.5:
                element.set("mass", _number(rnd) if _odd(rnd) else "0.2")
            if rnd.random() < 0.3:
                element.set("model", rnd.choice(["can", "ball", "nothing"]))
            etree.SubElement(element, "position").text = " ".join(
                repr(round(rnd.uniform(-0.2, 0.2), 3)) for _ in range(3)
            )
            if rnd.random() < 0.3:
                etree.SubElement(element, "approach").text = _numbers(rnd, 3)
    names = list(dict.fromkeys(_name(rnd) for _ in range(rnd.randint(1, 5))))
    for name in names:
        kind = rnd.choice(STATE_TYPES if _odd(rnd) else STATE_TYPES[:-2])
        state = etree.SubElement(root, "state", name=name, type=kind)
        if kind in ("success", "failure"):
            continue
        for spec in PRIMITIVES[kind].params:
            if spec.required or rnd.random() < 0.3:
                _parameter_value(etree.SubElement(state, spec.name), spec, rnd, objects, params)
    etree.SubElement(root, "state", name="ok", type="success")
    if not _odd(rnd):
        etree.SubElement(root, "state", name="fail", type="failure")
    # a chain through the states (so that all are reachable), then random extra transitions
    for origin, destination in zip(names, [*names[1:], "ok"], strict=True):
        extra = [_name(rnd, [*names, "ok", "fail"]) for _ in range(rnd.choice([0, 0, 1, 2]))]
        for target in [destination, *extra]:
            element = etree.SubElement(root, "transition", origin=origin, destination=target)
            for event in rnd.sample(list(Event), rnd.choice([1, 1, 2, 3])):
                etree.SubElement(element, event.value)
    return etree.tostring(root, pretty_print=rnd.random() < 0.8, encoding="utf-8")


# -- mutation -------------------------------------------------------------------------------------

_NUMBER = re.compile(rb"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")
_TREE_PARSER = etree.XMLParser(
    resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False
)


def _tree(data: bytes):
    try:
        return etree.fromstring(data, _TREE_PARSER)
    except (etree.XMLSyntaxError, ValueError):
        return None


def _serialize(root) -> bytes:
    return etree.tostring(root, encoding="utf-8")


def _pick(rnd, root, *, non_root=False):
    elements = [e for e in root.iter() if isinstance(e.tag, str)]
    if non_root:
        elements = elements[1:]
    return rnd.choice(elements) if elements else None


def flip_byte(data: bytes, rnd: random.Random) -> bytes:
    if not data:
        return bytes([rnd.randrange(256)])
    i = rnd.randrange(len(data))
    return data[:i] + bytes([data[i] ^ (1 << rnd.randrange(8))]) + data[i + 1 :]


def random_byte(data: bytes, rnd: random.Random) -> bytes:
    i = rnd.randrange(len(data) + 1)
    return data[:i] + bytes([rnd.randrange(256)]) + data[i + 1 :]


def insert_bytes(data: bytes, rnd: random.Random) -> bytes:
    i = rnd.randrange(len(data) + 1)
    chunk = rnd.choice(
        [*UNICODE_BYTES, b"<", b">", b"&", b"&x;", b"&#0;", b"&#x110000;", b"<!--", b"<![CDATA[",
         b"<?pi x?>", b"<!DOCTYPE s>", b'"', b"'", b"=", b"/>", b"</", b"\r\n", b"<a>", b"</a>"]
    )  # fmt: skip
    return data[:i] + chunk + data[i:]


def delete_span(data: bytes, rnd: random.Random) -> bytes:
    if not data:
        return data
    i = rnd.randrange(len(data))
    return data[:i] + data[i + rnd.randint(1, 40) :]


def duplicate_span(data: bytes, rnd: random.Random) -> bytes:
    if not data:
        return data
    i = rnd.randrange(len(data))
    j = min(len(data), i + rnd.randint(1, 200))
    k = rnd.randrange(len(data) + 1)
    return data[:k] + data[i:j] + data[k:]


def truncate(data: bytes, rnd: random.Random) -> bytes:
    return data[: rnd.randrange(len(data) + 1)]


def odd_numbers(data: bytes, rnd: random.Random) -> bytes:
    """A number of the text turned into nan, inf, a huge or a malformed value."""
    spans = [m.span() for m in _NUMBER.finditer(data)]
    if not spans:
        return data
    i, j = rnd.choice(spans)
    return data[:i] + rnd.choice(ODD_NUMBERS).encode() + data[j:]


def delete_element(data: bytes, rnd: random.Random) -> bytes:
    root = _tree(data)
    element = None if root is None else _pick(rnd, root, non_root=True)
    if element is None:
        return delete_span(data, rnd)
    element.getparent().remove(element)
    return _serialize(root)


def duplicate_element(data: bytes, rnd: random.Random) -> bytes:
    from copy import deepcopy

    root = _tree(data)
    element = None if root is None else _pick(rnd, root, non_root=True)
    if element is None:
        return duplicate_span(data, rnd)
    element.addnext(deepcopy(element))
    return _serialize(root)


def delete_attribute(data: bytes, rnd: random.Random) -> bytes:
    root = _tree(data)
    if root is None:
        return data
    elements = [e for e in root.iter() if isinstance(e.tag, str) and e.attrib]
    if not elements:
        return data
    element = rnd.choice(elements)
    del element.attrib[rnd.choice(list(element.attrib))]
    return _serialize(root)


def duplicate_attribute(data: bytes, rnd: random.Random) -> bytes:
    """An attribute copied onto another element, or written twice (malformed XML)."""
    root = _tree(data)
    if root is None:
        return data
    sources = [e for e in root.iter() if isinstance(e.tag, str) and e.attrib]
    target = _pick(rnd, root)
    if not sources or target is None:
        return data
    name, value = rnd.choice(list(rnd.choice(sources).attrib.items()))
    if rnd.random() < 0.2:  # textually twice: lxml must refuse it
        text = _serialize(root)
        return text.replace(f'{name}="'.encode(), f'{name}="x" {name}="'.encode(), 1)
    target.set(name, value)
    return _serialize(root)


def random_attribute(data: bytes, rnd: random.Random) -> bytes:
    root = _tree(data)
    element = None if root is None else _pick(rnd, root)
    if element is None:
        return data
    value = rnd.choice([_number(rnd), _numbers(rnd, 3), _name(rnd), rnd.choice(ODD_TEXT)])
    try:
        element.set(rnd.choice(RANDOM_ATTRS[:-2]), value)
    except ValueError:
        return data
    return _serialize(root)


def random_tag(data: bytes, rnd: random.Random) -> bytes:
    """An element renamed, or a new one inserted, with a tag of the language or a random one."""
    root = _tree(data)
    element = None if root is None else _pick(rnd, root)
    if element is None:
        return data
    tag = rnd.choice(RANDOM_TAGS)
    if ":" in tag:
        tag = "{http://www.w3.org/2001/XInclude}include"
    if rnd.random() < 0.5:
        element.tag = tag
    else:
        child = etree.Element(tag)
        if rnd.random() < 0.5:
            child.text = rnd.choice([_numbers(rnd, 3), _name(rnd), ""])
        element.insert(rnd.randint(0, len(element)), child)
    return _serialize(root)


def deep_nesting(data: bytes, rnd: random.Random) -> bytes:
    root = _tree(data)
    element = None if root is None else _pick(rnd, root, non_root=True)
    depth = rnd.choice([2, 8, 11, 13, 40, 300, 5000])
    if element is None:
        i = rnd.randrange(len(data) + 1)
        return data[:i] + b"<a>" * depth + b"</a>" * depth + data[i:]
    parent = element.getparent()
    index = parent.index(element)
    outer = inner = etree.Element(rnd.choice(RANDOM_TAGS[:20]))
    for _ in range(depth - 1):
        inner = etree.SubElement(inner, rnd.choice(RANDOM_TAGS[:20]))
    parent.remove(element)
    inner.append(element)
    parent.insert(index, outer)
    return _serialize(root)


def unicode_text(data: bytes, rnd: random.Random) -> bytes:
    """Unicode in a name, an element's text or an attribute value."""
    root = _tree(data)
    element = None if root is None else _pick(rnd, root)
    if element is None:
        return insert_bytes(data, rnd)
    text = rnd.choice(ODD_TEXT) * rnd.choice([1, 1, 3, 100])
    try:
        if element.attrib and rnd.random() < 0.7:
            name = rnd.choice(list(element.attrib))
            value = element.get(name)
            i = rnd.randint(0, len(value))
            element.set(name, value[:i] + text + value[i:])
        else:
            element.text = (element.text or "") + text
    except ValueError:
        return data
    return _serialize(root)


MUTATIONS = (
    flip_byte, random_byte, insert_bytes, delete_span, duplicate_span, truncate, odd_numbers,
    odd_numbers, delete_element, duplicate_element, delete_attribute, duplicate_attribute,
    random_attribute, random_tag, deep_nesting, unicode_text, unicode_text,
)  # fmt: skip


def mutate(data: bytes, rnd: random.Random, n: int | None = None) -> bytes:
    """``data`` with ``n`` (default 1-4) random mutations applied in turn."""
    for _ in range(rnd.randint(1, 4) if n is None else n):
        data = rnd.choice(MUTATIONS)(data, rnd)
    return data


def sample(rnd: random.Random) -> bytes:
    """One fuzz input: a generated or library ASM, mutated (or, three times in ten, not)."""
    library = LIBRARY and rnd.random() < 0.25
    data = rnd.choice(LIBRARY).read_bytes() if library else generate(rnd)
    return data if rnd.random() < 0.3 else mutate(data, rnd)


# -- drivers --------------------------------------------------------------------------------------


def run_random(n: int, seed: int = 0, *, progress: bool = False) -> dict[str, int]:
    """The oracle over ``n`` samples; counts of ``accepted`` and ``rejected``."""
    rnd = random.Random(seed)
    counts = {"accepted": 0, "rejected": 0}
    t0 = time.perf_counter()
    for i in range(n):
        data = sample(rnd)
        try:
            counts[check(data)] += 1
        except BaseException:
            path = Path(f"crash-seed{seed}-{i}.xml")
            path.write_bytes(data)
            print(f"input {i} (seed {seed}) failed; written to {path}", file=sys.stderr)
            raise
        if progress and (i + 1) % 5000 == 0:
            print(f"{i + 1} inputs, {counts}, {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return counts


def test_one_input(data: bytes) -> None:
    """The atheris / libFuzzer entry point."""
    check(data)


def custom_mutator(data: bytes, max_size: int, seed: int) -> bytes:
    """libFuzzer's byte mutations, or this module's structure-aware ones (half the time each)."""
    rnd = random.Random(seed)
    if atheris is not None and rnd.random() < 0.5:
        return atheris.Mutate(data, max_size)
    return mutate(data, rnd)[:max_size]


def _atheris_main(argv: list[str]) -> None:
    if atheris is None:
        raise SystemExit(
            "atheris is not installed: `pip install --target /tmp/atheris atheris` and run with "
            "PYTHONPATH=/tmp/atheris, or use the fallback: python baselines/fuzz_asm.py -n N"
        )
    corpus = next((Path(a) for a in argv[1:] if not a.startswith("-")), None)
    if corpus is not None:
        corpus.mkdir(parents=True, exist_ok=True)
        if not any(corpus.iterdir()):
            for path in LIBRARY:
                (corpus / path.name).write_bytes(path.read_bytes())
    atheris.instrument_all()
    atheris.Setup(argv, test_one_input, custom_mutator=custom_mutator)
    atheris.Fuzz()


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    if "-atheris" in argv:
        argv.remove("-atheris")
        _atheris_main(argv)
        return 0
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-n", type=int, default=10_000, help="inputs (fallback loop)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--replay", metavar="FILE", help="run the oracle on one saved input")
    args = parser.parse_args(argv[1:])
    if args.replay:
        print(check(Path(args.replay).read_bytes()))
        return 0
    t0 = time.perf_counter()
    counts = run_random(args.n, args.seed, progress=True)
    print(f"{args.n} inputs (seed {args.seed}): {counts}, {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
