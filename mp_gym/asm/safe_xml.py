"""Load XML from strangers safely: the byte-level checks an ASM passes before it is read.

Files may come from strangers (the paper's RoboEarth outlook). Before lxml sees a byte, the input
is size-limited, compressed input is refused and so is any DTD or entity declaration, a declared
encoding other than UTF-8 (UTF-7 could hide a DTD from that check) and more than
``MAX_NAMESPACES`` namespace declarations; lxml then reads the same UTF-8 text with entity
resolution, network access and DTD loading off. XInclude is never processed and
``xsi:schemaLocation`` is never followed. Every rejection is a ``parse`` :class:`ASMError` with a
line (line 1 for problems of the input as a whole).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from lxml import etree

from mp_gym.errors import ASMError

#: Refuse inputs larger than this many bytes.
MAX_BYTES = 1 << 20
#: Deepest element nesting a valid ASM needs is 4 (statemachine/state/path/position).
MAX_DEPTH = 12
#: Attributes on one element (a valid ASM uses at most 4).
MAX_ATTRIBUTES = 16
#: Elements in one document.
MAX_ELEMENTS = 50_000
#: Namespace declarations in one document (the ASM language uses none; counted in the text,
#: before lxml builds its maps of them).
MAX_NAMESPACES = 64

_DECLARATION = re.compile(r"<!(DOCTYPE|ENTITY|ELEMENT|ATTLIST)", re.IGNORECASE)
_COMPRESSED_MAGIC = (b"\x1f\x8b", b"BZh", b"\xfd7zXZ", b"PK\x03\x04", b"\x28\xb5\x2f\xfd")
_XMLNS = re.compile(r"\sxmlns[:=\s]")
_ENCODING = re.compile(r"""\A\s*<\?xml[^>]*?\sencoding\s*=\s*["']([^"']*)["']""")


def parse_error(reason: str, **kwargs) -> ASMError:
    return ASMError(reason, kind="parse", **kwargs)


def _secure_parser() -> etree.XMLParser:
    return etree.XMLParser(
        # The text was decoded as UTF-8 and checked as such: libxml2 must read the same text, so
        # an ``encoding="UTF-7"`` declaration cannot hide a ``<!DOCTYPE`` from that check.
        encoding="utf-8",
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_comments=True,
        remove_pis=True,
        collect_ids=False,
    )


def read_source(source: str | bytes | os.PathLike) -> tuple[bytes, str]:
    """The raw bytes of ``source`` and the name to report errors under."""
    if isinstance(source, bytes):
        return source, "<string>"
    if isinstance(source, str) and source.lstrip("\ufeff \t\r\n").startswith("<"):
        try:
            return source.encode("utf-8"), "<string>"
        except UnicodeEncodeError as exc:  # a lone surrogate: no UTF-8 text can hold it
            raise parse_error(
                f"not UTF-8 text (character {exc.start} is a lone surrogate)",
                line=source.count("\n", 0, exc.start) + 1,
            ) from None
    path = Path(source)
    try:
        if path.exists() and not path.is_file():  # a FIFO would block, a directory fail later
            kind = "a directory" if path.is_dir() else "not a regular file"
            raise parse_error(
                f"cannot read the file: {kind} (a plan is an .xml file)", file=str(path)
            )
        with path.open("rb") as handle:
            data = handle.read(MAX_BYTES + 1)
    except (OSError, ValueError) as exc:  # ValueError: a NUL or a lone surrogate in the path
        reason = getattr(exc, "strerror", None) or exc
        name = str(path) if str(path).isprintable() else ascii(str(path))[1:-1]
        raise parse_error(f"cannot read the file: {reason}", file=name) from None
    return data, str(path)


def safe_tree(data: bytes) -> etree._Element:
    # Problems of the input as a whole are reported at line 1 (every rejection has a line).
    if len(data) > MAX_BYTES:
        raise parse_error(
            f"input larger than the limit of {MAX_BYTES} bytes; an ASM is a few KiB", line=1
        )
    if data.startswith(_COMPRESSED_MAGIC):
        raise parse_error("compressed input is not accepted; give the plain XML text", line=1)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise parse_error(
            f"not UTF-8 text (byte {exc.start}); ASM files are UTF-8 XML",
            line=data.count(b"\n", 0, exc.start) + 1,
        ) from None
    declared = _ENCODING.match(text)
    if declared and declared.group(1).lower().replace("_", "-") not in ("utf-8", "utf8"):
        raise parse_error(
            f"encoding '{declared.group(1)}' declared; ASM files are UTF-8 XML",
            line=text.count("\n", 0, declared.start(1)) + 1,
        )
    found = _DECLARATION.search(text)
    if found:
        line = text.count("\n", 0, found.start()) + 1
        raise parse_error(
            f"'<!{found.group(1)}' is not allowed: ASMs take no DTD and no entity declarations",
            line=line,
        )
    for count, found in enumerate(_XMLNS.finditer(text), start=1):
        if count > MAX_NAMESPACES:
            raise parse_error(
                f"more than {MAX_NAMESPACES} namespace declarations",
                line=text.count("\n", 0, found.start()) + 1,
            )
    try:
        root = etree.fromstring(text.encode("utf-8"), _secure_parser())
    except etree.XMLSyntaxError as exc:
        line = max(exc.lineno or 1, 1)
        message = str(exc.msg if hasattr(exc, "msg") else exc)
        message = re.sub(r", line \d+, column \d+$", "", message)
        raise parse_error(f"malformed XML: {message}", line=line) from None
    for count, element in enumerate(root.iter(), start=1):
        if count > MAX_ELEMENTS:
            raise parse_error(f"more than {MAX_ELEMENTS} elements", line=element.sourceline or 0)
        if not isinstance(element.tag, str):
            raise parse_error("entity references are not allowed", line=element.sourceline or 0)
        # Namespace declarations (xmlns:p="...") are attributes in the text but not in .attrib:
        # they count towards the limit too.
        attributes = len(element.attrib) + _declared_namespaces(element)
        if attributes > MAX_ATTRIBUTES:
            raise parse_error(
                f"{attributes} attributes (namespace declarations included); at most "
                f"{MAX_ATTRIBUTES} allowed",
                line=element.sourceline or 0,
                element=tag_name(element),
            )
    _check_depth(root)
    return root


def _declared_namespaces(element: etree._Element) -> int:
    """How many namespace declarations ``element`` itself carries."""
    nsmap = element.nsmap
    if not nsmap:
        return 0
    parent = element.getparent()
    inherited = parent.nsmap if parent is not None else {}
    return sum(1 for prefix, uri in nsmap.items() if inherited.get(prefix) != uri)


def _check_depth(root: etree._Element) -> None:
    stack = [(root, 1)]
    while stack:
        element, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise parse_error(
                f"elements nested deeper than {MAX_DEPTH} levels",
                line=element.sourceline or 0,
                element=tag_name(element),
            )
        stack.extend((child, depth + 1) for child in element)


def tag_name(element: etree._Element) -> str:
    tag = element.tag if isinstance(element.tag, str) else "?"
    return tag.split("}", 1)[1] if tag.startswith("{") else tag
