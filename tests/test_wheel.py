"""The wheel ships envs/assets and asm, found from an install outside the repository."""

import os
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


#: one worker builds the wheel and its venv once (pytest-xdist's loadgroup)
pytestmark = pytest.mark.xdist_group("test_wheel")


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    pytest.importorskip("build")
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "build",
            "--wheel",
            "--no-isolation",
            "--outdir",
            str(out),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
    )
    wheel = next(out.glob("mp_gym-*.whl"))
    env_dir = out / "venv"
    venv.create(env_dir, with_pip=True)
    python = env_dir / "bin" / "python"
    subprocess.run(
        [python, "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)],
        check=True,
        capture_output=True,
    )
    return python, out


def test_installed_wheel_loads_a_library_asm(installed):
    python, workdir = installed
    # The dependencies (lxml, ...) come from this interpreter's site-packages, but not the
    # editable mp_gym: .pth files are not read from PYTHONPATH.
    env = dict(os.environ, PYTHONPATH=sysconfig.get_paths()["purelib"])
    code = (
        "import mp_gym, mp_gym.paths as p; a = mp_gym.load_asm(p.asm_dir() / 'grasp_lift.xml');"
        "print(mp_gym.__file__); print(p.asm_dir()); print(p.asset_path('CONVENTIONS.md'));"
        "print(a.name)"
    )
    result = subprocess.run(
        [python, "-c", code], cwd=workdir, env=env, capture_output=True, text=True, check=True
    )
    module, asm_dir, asset, name = result.stdout.split()
    assert str(ROOT) not in module and "_data" in asm_dir and "_data" in asset
    assert Path(asset).is_file() and name == "grasp_lift"
