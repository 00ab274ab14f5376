"""The embodiments: one module per robot with its name map (``SPEC``) and its factory table.

Modules are imported on first use so that ``import mp_gym`` stays cheap and MuJoCo-free.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from mp_gym.errors import UnknownNameError, choices

_MODULES = {"tombatossals": "mp_gym.embodiments.tombatossals", "melfa": "mp_gym.embodiments.melfa"}


def names() -> tuple[str, ...]:
    """Names of the embodiments (``--embodiment NAME``)."""
    return tuple(_MODULES)


def module(name: str) -> ModuleType:
    """The module of embodiment ``name``."""
    if name not in _MODULES:
        raise UnknownNameError(choices(name, names(), "embodiment"))
    return importlib.import_module(_MODULES[name])


def factory(name: str, robot=None):
    """The factory of embodiment ``name``; without a robot it can translate but not execute."""
    return module(name).Factory(robot)


def check_translatable(asm, name: str, bindings=None) -> None:
    """Raise TranslationError (or BindingError) if ``asm`` cannot be translated for ``name``
    with the run-time parameter ``bindings`` (name -> x, y, z)."""
    from mp_gym.translation import translate

    translate(asm, factory(name), bindings)
