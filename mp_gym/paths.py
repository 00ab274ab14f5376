"""The one place that resolves the data shipped with mp-gym (MJCF assets and the ASM library).

In a source checkout (editable install) they live at the repository's top level, ``envs/assets``
and ``asm``; in an installed wheel they are packaged as ``mp_gym/_data/{assets,asm}``.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent
_INSTALLED = _PACKAGE_DIR / "_data"
_CHECKOUT = _PACKAGE_DIR.parent


def assets_dir() -> Path:
    """Directory holding the MJCF assets (one folder per embodiment, ``objects/``)."""
    installed = _INSTALLED / "assets"
    return installed if installed.is_dir() else _CHECKOUT / "envs" / "assets"


def asm_dir() -> Path:
    """Directory holding the ASM library (``*.xml``) and its schema ``asm.xsd``."""
    installed = _INSTALLED / "asm"
    return installed if installed.is_dir() else _CHECKOUT / "asm"


def asset_path(relative: str) -> Path:
    """Path of an asset file, e.g. ``asset_path("tombatossals/scene.xml")``."""
    return assets_dir() / relative


def library_asms() -> list[Path]:
    """The ASM files of the library, sorted by name."""
    return sorted(asm_dir().glob("*.xml"))
