"""The embodiments, found as plugins: every robot is an entry point of the group
``mp_gym.embodiments`` naming a module with its name map ``SPEC`` (a
:class:`~mp_gym.robot.spec.RobotSpec`) and its factory table ``Factory`` (a
:class:`~mp_gym.embodiments.base.BaseFactory`). The two built-in robots are entry points of
mp-gym's own ``pyproject.toml``; a third is a package that declares one
(``docs/adding_a_robot.md``):

.. code-block:: toml

    [project.entry-points."mp_gym.embodiments"]
    myrobot = "myrobot_mpgym.embodiment"

Names are read without importing anything (``import mp_gym`` stays cheap and MuJoCo-free), so
every installed robot has its env IDs. A module is loaded on first use and checked then
(:func:`module`): its ``SPEC`` and ``Factory``, its MJCF folder (``scene.xml`` that compiles, a
README and a CHANGELOG beside it, the ``home`` keyframe), every name its map reads, and the
primitives its factory table must hold. A plugin that fails is refused with an
:class:`EmbodimentError` naming it and what is wrong; the others keep working
(:func:`refused` lists what failed and why).
"""

from __future__ import annotations

import importlib.metadata
import re
from types import ModuleType

from mp_gym.errors import MpGymError, UnknownNameError, choices
from mp_gym.vocabulary import Primitive

ENTRY_POINT_GROUP = "mp_gym.embodiments"
#: The built-in robots' entry points as ``pyproject.toml`` declares them, read from here only
#: where mp-gym runs from a source tree that was never installed (no metadata to find them in).
BUILTIN = {"tombatossals": "mp_gym.embodiments.tombatossals", "melfa": "mp_gym.embodiments.melfa"}
#: What every factory table holds: the library's pick and place. The others (push, slide) only
#: where the embodiment's capabilities include what its factory's ``requires`` asks of them.
REQUIRED_PRIMITIVES = (
    Primitive.MOVE,
    Primitive.TRANSPORT,
    Primitive.PLACE,
    Primitive.GRASP,
    Primitive.RELEASE,
)
#: Files of a robot's MJCF folder beside ``scene.xml`` (MuJoCo Menagerie's layout).
FOLDER_FILES = ("README.md", "CHANGELOG.md")
_NAME = re.compile(r"[a-z][a-z0-9_]*\Z")


class EmbodimentError(MpGymError):
    """An embodiment plugin that cannot be used: the message names it and what is wrong."""


def _declared() -> dict[str, list[str]]:
    """Name -> the entry points declaring it (one, unless two packages claim one name)."""
    found: dict[str, list[str]] = {}
    for point in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        values = found.setdefault(point.name, [])
        if point.value not in values:
            values.append(point.value)
    if not all(name in found for name in BUILTIN):  # a source tree run without installing
        for name, value in BUILTIN.items():
            found.setdefault(name, [value])
    return found


def names() -> tuple[str, ...]:
    """Every declared embodiment (``--embodiment NAME``), the built-in ones first; a declared
    one may still be refused when it is loaded (:func:`refused`)."""
    declared = _declared()
    return tuple(n for n in BUILTIN if n in declared) + tuple(
        sorted(n for n in declared if n not in BUILTIN)
    )


def env_name(name: str) -> str:
    """The embodiment's part of an env ID: ``tombatossals`` -> ``Tombatossals``,
    ``my_robot`` -> ``MyRobot``."""
    return "".join(part[:1].upper() + part[1:] for part in name.split("_"))


_loaded: dict[str, ModuleType] = {}
_failed: dict[str, str] = {}


def module(name: str) -> ModuleType:
    """The checked module of embodiment ``name`` (loaded once per process).

    Raises:
        UnknownNameError: no such embodiment is declared (the message lists those there are).
        EmbodimentError: its plugin is broken (the message names it and the problem).
    """
    if name in _loaded:
        return _loaded[name]
    if name in _failed:
        raise EmbodimentError(_failed[name])
    declared = _declared()
    if name not in declared:
        raise UnknownNameError(choices(name, names(), "embodiment"))
    values = declared[name]
    where = f"embodiment plugin {name!r} ({' and '.join(values)})"
    try:
        if len(values) > 1:
            raise EmbodimentError("declared by more than one entry point; rename one of them")
        mod = _load(name, values[0])
    except EmbodimentError as exc:
        _failed[name] = f"{where}: {exc}"
        raise EmbodimentError(_failed[name]) from None
    _loaded[name] = mod
    return mod


def refused() -> dict[str, str]:
    """Declared embodiments that fail their checks -> why (``mp-gym list`` shows them)."""
    out = {}
    for name in names():
        try:
            module(name)
        except EmbodimentError as exc:
            out[name] = str(exc)
    return out


def usable() -> tuple[str, ...]:
    """The declared embodiments that load and pass their checks."""
    bad = refused()
    return tuple(n for n in names() if n not in bad)


def factory(name: str, robot=None):
    """The factory of embodiment ``name``; without a robot it can translate but not execute."""
    return module(name).Factory(robot)


def check_translatable(asm, name: str, bindings=None) -> None:
    """Raise TranslationError (or BindingError) if ``asm`` cannot be translated for ``name``
    with the run-time parameter ``bindings`` (name -> x, y, z)."""
    from mp_gym.translation import translate

    translate(asm, factory(name), bindings)


# -- the checks ------------------------------------------------------------------------------------


def _load(name: str, value: str) -> ModuleType:
    from mp_gym.embodiments.base import BaseFactory
    from mp_gym.robot.spec import RobotSpec

    if not _NAME.match(name):
        raise EmbodimentError(
            "its name must be lower case letters, digits and underscores, starting with a "
            "letter (it names the robot on the command line and in env IDs)"
        )
    try:
        mod = importlib.metadata.EntryPoint(name, value, ENTRY_POINT_GROUP).load()
    except Exception as exc:
        raise EmbodimentError(f"import failed: {type(exc).__name__}: {exc}") from None
    spec = getattr(mod, "SPEC", None)
    if not isinstance(spec, RobotSpec):
        raise EmbodimentError("it defines no SPEC (a mp_gym.robot.spec.RobotSpec)")
    if spec.name != name:
        raise EmbodimentError(f"its SPEC is named {spec.name!r}; the entry point says {name!r}")
    factory_class = getattr(mod, "Factory", None)
    if not (isinstance(factory_class, type) and issubclass(factory_class, BaseFactory)):
        raise EmbodimentError(
            "it defines no Factory (a subclass of mp_gym.embodiments.base.BaseFactory)"
        )
    _check_folder(spec)
    _check_names(spec)
    _check_table(factory_class, spec)
    return mod


def _check_folder(spec) -> None:
    scene = spec.scene_path()
    if not scene.is_file():
        raise EmbodimentError(f"its scene {scene} does not exist (SPEC.scene_xml)")
    missing = [f for f in FOLDER_FILES if not (scene.parent / f).is_file()]
    if missing:
        raise EmbodimentError(
            f"its MJCF folder {scene.parent} lacks {', '.join(missing)} (a robot's folder "
            "holds scene.xml, a README with its sources and approximations, and a CHANGELOG)"
        )


def _check_names(spec) -> None:
    from mp_gym.robot.robot import missing_name

    problem = missing_name(spec)
    if problem:
        raise EmbodimentError(problem)


def _check_table(factory_class, spec) -> None:
    try:
        table = factory_class(None).table
    except Exception as exc:
        raise EmbodimentError(
            f"its Factory's table cannot be built: {type(exc).__name__}: {exc}"
        ) from None
    claimed = [
        p for p, capability in factory_class.requires.items() if capability in spec.capabilities
    ]
    for primitive in (*REQUIRED_PRIMITIVES, *claimed):
        if primitive not in table:
            why = (
                "every embodiment has it"
                if primitive in REQUIRED_PRIMITIVES
                else f"its capabilities include {factory_class.requires[primitive]!r}"
            )
            raise EmbodimentError(
                f"its Factory's table has no {primitive.value!r} ({why}); it has "
                f"{', '.join(p.value for p in table)}"
            )
