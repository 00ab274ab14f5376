"""defusedxml's list of XML attacks against the ASM reader: each is refused, nothing is read,
nothing is fetched, memory stays bounded, nothing hangs.

``tests/test_asm_security.py`` has the first example of most kinds; this file adds the variants
(parameter entities, PUBLIC identifiers, entities in text, XInclude of files, declared encodings
that hide a DTD, namespace declarations as attributes, compression bombs, infinite files), proves
"nothing read" with a FIFO that records whether anyone opened it, proves "no connection" with a
loopback listener, and measures the peak memory of all attacks in a fresh interpreter.
"""

from __future__ import annotations

import bz2
import contextlib
import gzip
import io
import lzma
import os
import subprocess
import sys
import threading
import zipfile
from pathlib import Path

import pytest
from safety import no_hang

from mp_gym import ASMError, load_asm
from mp_gym.asm.safe_xml import MAX_ATTRIBUTES, MAX_BYTES, MAX_DEPTH

SECRET = "TOPSECRET-7f3a"
BODY = (
    '<state name="a" type="grasp"/><state name="ok" type="success"/>'
    '<transition origin="a" destination="ok"><success/></transition>'
)


def valid(extra_attributes: str = "", body: str = BODY) -> str:
    return f'<statemachine name="t" {extra_attributes}>{body}</statemachine>'


class Tripwire:
    """A FIFO holding a secret: whoever opens it for reading trips the wire (a plain file could
    be read without a trace; a FIFO's writer learns of every reader)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        os.mkfifo(path)
        self.tripped = threading.Event()
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        with contextlib.suppress(OSError):
            fd = os.open(self.path, os.O_WRONLY)  # blocks until a reader opens the FIFO
            if not self.closing:
                self.tripped.set()
            with contextlib.suppress(OSError):
                os.write(fd, SECRET.encode())
            os.close(fd)

    closing = False

    def close(self) -> bool:
        """Release the writer; whether anyone had opened the FIFO before."""
        tripped = self.tripped.is_set()
        self.closing = True
        fd = os.open(self.path, os.O_RDONLY | os.O_NONBLOCK)
        self._thread.join(2)
        os.close(fd)
        return tripped


@pytest.fixture
def tripwire(tmp_path):
    wire = Tripwire(tmp_path / "secret")
    yield wire
    assert not wire.close(), "the ASM reader opened a file named by the document"


def attacks(url: str, secret: str) -> dict[str, str | bytes]:
    """Every attack, by name. ``url`` should be a listener, ``secret`` a file path."""
    file_url = f"file://{secret}"
    lol = "".join(f'<!ENTITY l{i} "{f"&l{i - 1};" * 10}">' for i in range(1, 10))
    plol = "".join(f'<!ENTITY % p{i} "{f"&#37;p{i - 1};" * 10}">' for i in range(1, 10))
    big = "B" * 100_000
    utf7_doctype = (
        '<?xml version="1.0" encoding="UTF-7"?>+ADw-!DOCTYPE s +AFs-+ADw-!ENTITY x SYSTEM '
        f"+ACI-{file_url}+ACI-+AD4-+AF0-+AD4-+ADw-statemachine name=+ACI-+ACY-x;+ACI-/+AD4-"
    )
    return {
        # external entities: file, network, parameter
        "file entity in an attribute": f'<!DOCTYPE s [<!ENTITY x SYSTEM "{file_url}">]>'
        + valid().replace('name="t"', 'name="&x;"'),
        "file entity in text": f'<!DOCTYPE s [<!ENTITY x SYSTEM "{file_url}">]>'
        + valid(body=BODY.replace("/>", "><hand_shape>&x;</hand_shape></state>", 1)),
        "file entity, plain path": f'<!DOCTYPE s [<!ENTITY x SYSTEM "{secret}">]>'
        + valid().replace('name="t"', 'name="&x;"'),
        "PUBLIC file entity": f'<!DOCTYPE s [<!ENTITY x PUBLIC "-//A//B" "{file_url}">]>'
        + valid().replace('name="t"', 'name="&x;"'),
        "lowercase doctype": f'<!doctype s [<!entity x SYSTEM "{file_url}">]>' + valid(),
        "doctype after a BOM, comments and blanks": "\ufeff \n<!-- hi -->\n"
        f'<!DOCTYPE s [<!ENTITY x SYSTEM "{file_url}">]>' + valid(),
        "doctype hidden by a UTF-7 declaration": utf7_doctype,
        "network entity": f'<!DOCTYPE s [<!ENTITY x SYSTEM "{url}/e">]>'
        + valid().replace('name="t"', 'name="&x;"'),
        "parameter entity, network": f'<!DOCTYPE s [<!ENTITY % p SYSTEM "{url}/p"> %p;]>' + valid(),
        "parameter entity, file": f'<!DOCTYPE s [<!ENTITY % p SYSTEM "{file_url}"> %p;]>' + valid(),
        "entity without a declaration": valid().replace('name="t"', 'name="&x;"'),
        # entity expansion
        "billion laughs": f'<!DOCTYPE s [<!ENTITY l0 "lol">{lol}]>'
        + valid().replace('name="t"', 'name="&l9;"'),
        "billion laughs in text": f'<!DOCTYPE s [<!ENTITY l0 "lol">{lol}]>'
        + valid(body=BODY.replace("/>", "><hand_shape>&l9;</hand_shape></state>", 1)),
        "billion laughs through parameter entities": f'<!DOCTYPE s [<!ENTITY % p0 "x">{plol}]>'
        + valid(),
        "billion laughs hidden by UTF-7": (
            '<?xml version="1.0" encoding="UTF-7"?>+ADw-!DOCTYPE s +AFs-+ADw-!ENTITY l0 +ACI-lol'
            "+ACI-+AD4-"
            + "".join(
                f"+ADw-!ENTITY l{i} +ACI-{f'+ACY-l{i - 1};' * 10}+ACI-+AD4-" for i in range(1, 10)
            )
            + "+AF0-+AD4-+ADw-statemachine name=+ACI-+ACY-l9;+ACI-/+AD4-"
        ),
        "quadratic blowup": f'<!DOCTYPE s [<!ENTITY a "{big}">]>'
        + valid().replace('name="t"', f'name="{"&a;" * 8000}"'),
        # external DTDs
        "external DTD, network": f'<!DOCTYPE statemachine SYSTEM "{url}/x.dtd">' + valid(),
        "external DTD, file": f'<!DOCTYPE statemachine SYSTEM "{file_url}">' + valid(),
        "PUBLIC external DTD": f'<!DOCTYPE statemachine PUBLIC "-//A//DTD" "{url}/p.dtd">'
        + valid(),
        # XInclude, schema locations, xml:base
        "XInclude, network": valid(
            'xmlns:xi="http://www.w3.org/2001/XInclude"',
            f'<xi:include href="{url}/inc.xml"/>' + BODY,
        ),
        "XInclude of a file as text": valid(
            'xmlns:xi="http://www.w3.org/2001/XInclude"',
            f'<xi:include href="{file_url}" parse="text"/>' + BODY,
        ),
        "XInclude with a fallback": valid(
            'xmlns:xi="http://www.w3.org/2001/XInclude"',
            f'<xi:include href="{url}/a"><xi:fallback><xi:include href="{file_url}"/>'
            "</xi:fallback></xi:include>" + BODY,
        ),
        "xsi:schemaLocation": valid(
            'xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" '
            f'xsi:schemaLocation="urn:asm {url}/s.xsd"'
        ),
        "xsi:noNamespaceSchemaLocation": valid(
            'xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" '
            f'xsi:noNamespaceSchemaLocation="{url}/s.xsd"'
        ),
        "xml:base": valid(f'xml:base="{url}/"'),
        # compression (a 10 MB gzip bomb included: refused by its magic, never inflated)
        "gzip": gzip.compress(valid().encode()),
        "gzip bomb": _gzip_bomb(10_000_000),
        "bzip2": bz2.compress(valid().encode()),
        "xz": lzma.compress(valid().encode()),
        "zip": _zipped(valid().encode()),
        "zstd magic": b"\x28\xb5\x2f\xfd" + valid().encode(),
        # sizes
        "100,000 attributes": valid(" ".join(f'a{i:x}=""' for i in range(100_000))),
        "60,000 namespace declarations": valid(
            " ".join(f'xmlns:{chr(97 + i % 26)}{i}="u"' for i in range(60_000))
        ),
        f"{MAX_ATTRIBUTES + 1} namespace declarations": valid(
            " ".join(f'xmlns:n{i}="urn:{i}"' for i in range(MAX_ATTRIBUTES + 1))
        ),
        f"{MAX_ATTRIBUTES + 1} attributes": valid(
            " ".join(f'a{i}="1"' for i in range(MAX_ATTRIBUTES))
        ),
        "100,000 levels deep": valid(body="<a>" * 100_000 + "</a>" * 100_000),
        f"{MAX_DEPTH + 1} levels deep": valid(body="<a>" * MAX_DEPTH + "</a>" * MAX_DEPTH),
        "oversize text": valid(body=BODY + " " * MAX_BYTES),
        "oversize bytes": valid(body=BODY + "<!-- x -->" * (MAX_BYTES // 10)).encode(),
        # encodings
        "UTF-16 bytes": valid().encode("utf-16"),
        "UTF-32 bytes": valid().encode("utf-32"),
        "EBCDIC declared": '<?xml version="1.0" encoding="EBCDIC-US"?>' + valid(),
        "Latin-1 declared": '<?xml version="1.0" encoding="ISO-8859-1"?>' + valid(),
    }


def _gzip_bomb(size: int) -> bytes:
    """``size`` bytes of XML-looking blanks, gzipped (about 10 kB), built without the buffer."""
    buffer = io.BytesIO()
    with gzip.GzipFile(fileobj=buffer, mode="wb") as archive:
        archive.write(b"<statemachine>")
        chunk = b" " * 1_000_000
        for _ in range(size // len(chunk)):
            archive.write(chunk)
    return buffer.getvalue()


def _zipped(data: bytes) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr("asm.xml", data)
    return buffer.getvalue()


ATTACK_NAMES = sorted(attacks("http://127.0.0.1:9", "/nonexistent"))


@pytest.mark.parametrize("name", ATTACK_NAMES)
def test_each_attack_is_refused_without_reading_or_connecting(name, listener, tripwire):
    url, hits = listener
    document = attacks(url, str(tripwire.path))[name]
    with no_hang(), pytest.raises(ASMError) as info:
        load_asm(document)
    error = info.value
    assert error.line >= 1 and error.kind in ("parse", "validation")
    assert SECRET not in str(error) and all(SECRET not in p.reason for p in error.problems)
    assert hits == [], hits


@pytest.mark.parametrize(
    "name",
    ["file entity in an attribute", "XInclude of a file as text", "network entity", "gzip"],
)
def test_attacks_in_files_on_disk_are_refused_the_same_way(name, tmp_path, listener, tripwire):
    url, hits = listener
    document = attacks(url, str(tripwire.path))[name]
    path = tmp_path / "attack.xml"
    path.write_bytes(document if isinstance(document, bytes) else document.encode())
    with no_hang(), pytest.raises(ASMError) as info:
        load_asm(path)
    assert info.value.file == str(path) and SECRET not in str(info.value)
    assert hits == []


def test_a_processing_instruction_fetches_nothing(listener):
    """<?xml-stylesheet?> is dropped (a PI is not part of an ASM); the rest reads."""
    url, hits = listener
    with no_hang():
        asm = load_asm(f'<?xml-stylesheet type="text/xsl" href="{url}/x.xsl"?>' + valid())
    assert asm.name == "t" and hits == []


def test_a_device_is_refused_and_a_big_file_is_read_only_up_to_the_limit(tmp_path):
    with no_hang(), pytest.raises(ASMError, match="not a regular file"):
        load_asm("/dev/zero")  # endless; a FIFO would block: neither is a plan file
    big = tmp_path / "big.xml"
    big.write_bytes(valid().encode() + b" " * (3 * MAX_BYTES))
    with no_hang(), pytest.raises(ASMError, match="larger than"):
        load_asm(big)


def test_a_utf8_declaration_still_reads():
    for declaration in ('<?xml version="1.0" encoding="UTF-8"?>', "<?xml version='1.0'?>"):
        assert load_asm(declaration + "\n" + valid()).name == "t"


#: Runs every attack in a fresh interpreter and reports its memory (kB) and Python heap peak.
_MEMORY_PROBE = r"""
import gc, importlib.util, os, sys, tracemalloc
from mp_gym import ASMError, load_asm
sys.path.insert(0, os.path.dirname(sys.argv[1]))  # the tests' own helpers
spec = importlib.util.spec_from_file_location("attacks", sys.argv[1])
module = importlib.util.module_from_spec(spec)
spec.loader.exec_module(module)
def rss(field):
    for line in open("/proc/self/status"):
        if line.startswith(field):
            return int(line.split()[1])
load_asm(module.valid())
documents = list(module.attacks("http://127.0.0.1:9", "/nonexistent").values())
def attack_all():
    refused = 0
    for _ in range(3):
        for document in documents:
            try:
                load_asm(document)
            except ASMError:
                refused += 1
        # a refused document's error and parse tree form reference cycles that the cyclic GC
        # frees when its allocation counters say so: collect once a round, so that what is
        # measured is what the attacks hold, not where import-time allocations left those
        # counters (32 MB of difference between two builds of the same parser)
        gc.collect()
    return refused
# resident memory first, untraced: tracemalloc's own book-keeping (a traceback per block) would
# count as growth; then the Python heap's peak over the same attacks, traced
before = rss("VmRSS:")
refused = attack_all()
growth = rss("VmHWM:") - before
tracemalloc.start()
attack_all()
peak = tracemalloc.get_traced_memory()[1]
print(refused, growth, peak // 1024, before)
"""


def test_memory_growth_of_all_attacks_stays_under_50_mb():
    """Peak resident memory (lxml's C heap included) of every attack, three times over, in a
    fresh interpreter: at most 50 MB above the resident size before the first attack (the
    documents themselves already built)."""
    out = subprocess.run(
        [sys.executable, "-c", _MEMORY_PROBE, __file__],
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    ).stdout
    refused, rss_growth_kb, heap_peak_kb, _ = map(int, out.split())
    assert refused == 3 * len(ATTACK_NAMES)
    assert rss_growth_kb < 50 * 1024, f"peak RSS grew by {rss_growth_kb} kB"
    assert heap_peak_kb < 50 * 1024, f"Python heap peaked at {heap_peak_kb} kB"
