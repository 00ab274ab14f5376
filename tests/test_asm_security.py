"""Files from strangers: nothing read, nothing fetched, nothing expanded, never a hang."""

import gzip

import pytest
from safety import no_hang

from mp_gym import ASMError, load_asm
from mp_gym.asm.safe_xml import MAX_BYTES

VALID_BODY = (
    '<state name="a" type="grasp"/><state name="ok" type="success"/>'
    '<transition origin="a" destination="ok"><success/></transition>'
)


def refused(text: str | bytes, reason: str):
    with no_hang(), pytest.raises(ASMError) as info:
        load_asm(text)
    assert reason in info.value.reason, info.value.reason
    return info.value


def test_external_file_entity_is_refused(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOPSECRET")
    error = refused(
        f'<?xml version="1.0"?>\n<!DOCTYPE s [<!ENTITY x SYSTEM "file://{secret}">]>'
        f'<statemachine name="&x;">{VALID_BODY}</statemachine>',
        "<!DOCTYPE",
    )
    assert error.line == 2 and "TOPSECRET" not in str(error)


def test_network_entities_and_dtds_make_no_connection(listener):
    url, hits = listener
    attacks = [
        f'<!DOCTYPE s [<!ENTITY x SYSTEM "{url}/e">]><statemachine name="&x;"/>',
        f'<!DOCTYPE s [<!ENTITY % p SYSTEM "{url}/p"> %p;]><statemachine name="x"/>',
        f'<!DOCTYPE s SYSTEM "{url}/x.dtd"><statemachine name="x"/>',
    ]
    for attack in attacks:
        refused(attack, "is not allowed")
    schema_location = (
        f'<statemachine name="t" xmlns:xsi="http://www.w3.org/2001/XMLSchema-'
        f'instance" xsi:schemaLocation="urn:x {url}/s.xsd">{VALID_BODY}'
        "</statemachine>"
    )
    refused(schema_location, "unknown attribute")
    xinclude = (
        f'<statemachine name="t" xmlns:xi="http://www.w3.org/2001/XInclude">'
        f'<xi:include href="{url}/inc.xml"/>{VALID_BODY}</statemachine>'
    )
    refused(xinclude, "unknown element")
    assert hits == []


def test_billion_laughs_and_quadratic_blowup_are_refused():
    lol = "".join(f'<!ENTITY l{i} "{f"&l{i - 1};" * 10}">' for i in range(1, 10))
    refused(f'<!DOCTYPE s [<!ENTITY l0 "lol">{lol}]><statemachine name="&l9;"/>', "<!DOCTYPE")
    big = "A" * 50_000
    refused(f'<!DOCTYPE s [<!ENTITY a "{big}">]><statemachine name="{"&a;" * 10}"/>', "<!DOCTYPE")


def test_size_depth_attributes_and_compression_limits():
    refused("<statemachine name='t'>" + " " * MAX_BYTES + "</statemachine>", "larger than")
    refused("<statemachine name='t'>" + "<a>" * 5000 + "</a>" * 5000 + "</statemachine>", "")
    refused(
        "<statemachine name='t'>" + "<a>" * 30 + "</a>" * 30 + "</statemachine>", "nested deeper"
    )
    attributes = " ".join(f'a{i:x}=""' for i in range(100_000))  # just under 1 MiB
    refused(f"<statemachine name='t' {attributes}/>", "attributes")
    refused(
        gzip.compress(f'<statemachine name="t">{VALID_BODY}</statemachine>'.encode()),
        "compressed input",
    )
    refused(b"\xff\xfe<\x00s\x00", "not UTF-8")


def test_a_valid_document_still_reads():
    asm = load_asm(f'<statemachine name="t">{VALID_BODY}</statemachine>')
    assert asm.initial.name == "a"
