"""The one exception root of mp-gym and its specific subclasses.

Every error that bad input can cause is an :class:`MpGymError`; its message names the bad value and
the valid choices. Errors about a place in an ASM file carry ``file``, ``line`` and ``element`` so
that the CLI can print ``FILE:LINE: element: reason``.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class MpGymError(Exception):
    """Root of every error mp-gym raises on bad input or an impossible request."""


class ParameterError(MpGymError, ValueError):
    """A primitive parameter has a wrong value (out of range, not finite, wrong length)."""


class ASMError(MpGymError):
    """An ASM cannot be read: malformed or unsafe XML, a schema or a semantic violation.

    Attributes:
        reason: what is wrong, with the bad value and the valid choices.
        file: the source file (``"<string>"`` for text).
        line: 1-based line of the offending element (0 when unknown).
        element: tag of the offending element (``""`` when unknown).
        problems: every problem found, this one first (the parser reports all it can).
        kind: ``"parse"`` (not readable as safe XML) or ``"validation"`` (schema, semantics).
    """

    def __init__(
        self,
        reason: str,
        *,
        line: int = 0,
        element: str = "",
        file: str = "<string>",
        problems: list[ASMError] | None = None,
        kind: str = "validation",
    ) -> None:
        self.reason = reason
        self.kind = kind
        self.line = line
        self.element = element
        self.file = file
        self.problems = problems if problems is not None else [self]
        super().__init__(self.location())

    def location(self) -> str:
        """``FILE:LINE: element: reason``, the format the CLI prints."""
        where = f"{self.file}:{self.line}:" if self.line else f"{self.file}:"
        return (
            f"{where} {self.element}: {self.reason}" if self.element else f"{where} {self.reason}"
        )

    def with_file(self, file: str) -> ASMError:
        """This error (and every problem it lists) attributed to ``file``."""
        for problem in self.problems:
            problem.file = file
            problem.args = (problem.location(),)
        return self


class BindingError(MpGymError):
    """A run-time parameter of an ASM is missing, unknown or malformed."""


class TranslationError(MpGymError):
    """An embodiment's factory cannot map an abstract state or event (Sec. 3.2 of the paper).

    Attributes:
        state: the abstract state that failed, ``""`` for the machine as a whole.
        primitive: its primitive type.
        missing: what the embodiment lacks (a capability, a controller, a parameter).
        line: the state's line in its XML file (0: unknown), set by the translator.
    """

    def __init__(
        self, reason: str, *, state: str = "", primitive: str = "", missing: str = "", line: int = 0
    ):
        self.reason = reason
        self.state = state
        self.primitive = primitive
        self.missing = missing
        self.line = line
        super().__init__(reason)


class UnknownNameError(MpGymError, KeyError):
    """A name (embodiment, task, scene, experiment) that does not exist."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


def choices(bad: str, valid: Iterable[str], what: str = "value") -> str:
    """A sentence naming ``bad``, a close match if any, and every valid choice (``bad`` that is
    not a string, e.g. a number where a name belongs, is named by its repr)."""
    valid = list(valid)
    if not isinstance(bad, str):
        return f"unknown {what} {bad!r}: expected one of the names {', '.join(valid)}"
    close = difflib.get_close_matches(bad, valid, n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    return f"unknown {what} '{bad}'{hint}; valid: {', '.join(valid)}"
