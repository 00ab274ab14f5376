"""Embodiments as plugins (entry-point group ``mp_gym.embodiments``): an installed package's robot
is found, checked at load, listed, and gets the env IDs; a broken one is refused with a message
naming it and the problem while the others keep working.

The plugins here are written into a temporary folder as a distribution's metadata
(``*.dist-info/entry_points.txt``) beside their modules, the way ``pip install`` leaves a package:
a twin of Melfa under another name, and one plugin per defect.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from mp_gym import embodiments
from mp_gym.paths import asset_path

TWIN = """
    import dataclasses

    from mp_gym.embodiments import melfa

    SPEC = dataclasses.replace(melfa.SPEC, name="{name}", scene_xml={scene!r}{extra})


    class Factory(melfa.Factory):
        embodiment = "{name}"
    {factory_body}
"""

PLUGINS = {
    # name: (module source, what its refusal says)
    "melfa_twin": (TWIN, None),
    "no_spec": ("VALUE = 1\n", "defines no SPEC"),
    "broken_import": ("import not_a_module_anywhere\n", "import failed: ModuleNotFoundError"),
    "bad_joint": (
        TWIN,
        "SPEC's arm_joints names the joint 'arm_joint9', which scene.xml lacks",
    ),
    "no_grasp": (TWIN, "its Factory's table has no 'grasp' (every embodiment has it)"),
    "no_scene": (TWIN, "does not exist (SPEC.scene_xml)"),
}


def _source(name: str) -> str:
    template, _ = PLUGINS[name]
    scene = str(asset_path("melfa/scene.xml"))
    extra, body = "", "    pass"
    if name == "bad_joint":
        extra = ", arm_joints=tuple(f'arm_joint{i}' for i in (1, 2, 3, 4, 5, 9))"
    if name == "no_grasp":
        body = textwrap.indent(
            textwrap.dedent("""
                def _build_table(self):
                    table = super()._build_table()
                    del table[melfa.Primitive.GRASP]
                    return table
            """),
            "    ",
        )
    if name == "no_scene":
        scene = "/nonexistent/robot/scene.xml"
    return textwrap.dedent(template).format(name=name, scene=scene, extra=extra, factory_body=body)


@pytest.fixture
def installed(tmp_path, monkeypatch):
    """The plugins above installed in ``tmp_path`` (on sys.path), the loader's memory fresh."""
    dist = tmp_path / "mpgym_test_robots-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: mpgym-test-robots\nVersion: 0.1\n")
    lines = ["[mp_gym.embodiments]"]
    for name in PLUGINS:
        (tmp_path / f"plugin_{name}.py").write_text(_source(name))
        lines.append(f"{name} = plugin_{name}")
    (dist / "entry_points.txt").write_text("\n".join(lines) + "\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(embodiments, "_loaded", {})
    monkeypatch.setattr(embodiments, "_failed", {})
    return tmp_path


def test_the_built_in_robots_are_entry_points_of_the_group():
    import importlib.metadata

    points = importlib.metadata.entry_points(group=embodiments.ENTRY_POINT_GROUP)
    assert {p.name: p.value for p in points if p.name in embodiments.BUILTIN} == (
        embodiments.BUILTIN
    )
    assert embodiments.names()[:2] == ("tombatossals", "melfa")
    assert embodiments.refused() == {}


def test_an_installed_plugin_is_found_checked_and_translates(installed):
    assert set(PLUGINS) <= set(embodiments.names())
    twin = embodiments.module("melfa_twin")
    assert twin.SPEC.name == "melfa_twin"
    assert embodiments.factory("melfa_twin").supported() == embodiments.factory("melfa").supported()
    assert "melfa_twin" in embodiments.usable()


@pytest.mark.parametrize("name", [n for n, (_, why) in PLUGINS.items() if why])
def test_a_broken_plugin_is_refused_naming_it_and_the_problem(installed, name):
    _, why = PLUGINS[name]
    with pytest.raises(embodiments.EmbodimentError) as caught:
        embodiments.module(name)
    message = str(caught.value)
    assert message.startswith(f"embodiment plugin '{name}' (plugin_{name}): ")
    assert why in message
    # refused once, and the others keep working
    assert embodiments.refused()[name] == message
    assert {"tombatossals", "melfa", "melfa_twin"} <= set(embodiments.usable())
    assert name not in embodiments.usable()


def _run(installed, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(installed), *sys.path])}
    return subprocess.run(
        [sys.executable, *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        cwd=Path(__file__).resolve().parents[1],
    )


def test_a_plugin_robot_gets_env_ids_the_cli_and_refusals_in_the_listing(installed):
    done = _run(
        installed,
        "-c",
        "import gymnasium as gym, mp_gym\n"
        "env = gym.make('GraspRobustness-MelfaTwin-v0', observation_mode='blind')\n"
        "obs, info = env.reset(seed=0)\n"
        "print('made', env.unwrapped.embodiment, obs.shape)\n",
    )
    assert done.returncode == 0, done.stderr
    assert "made melfa_twin" in done.stdout
    listing = _run(installed, "-m", "mp_gym.cli", "list")
    assert listing.returncode == 0, listing.stderr
    line = next(x for x in listing.stdout.splitlines() if x.startswith("embodiments: "))
    listed = line.split(": ")[1].split(", ")
    assert listed[:2] == ["tombatossals", "melfa"] and "melfa_twin" in listed
    assert not {n for n, (_, why) in PLUGINS.items() if why} & set(listed)
    refusals = [x.strip() for x in listing.stdout.splitlines() if "refused:" in x]
    assert len(refusals) == len(PLUGINS) - 1
    assert "PushPick-MelfaTwin-v0" in listing.stdout and "NoSpec" not in listing.stdout
    check = _run(
        installed, "-m", "mp_gym.cli", "check", "asm/slide_flat.xml", "--embodiment", "melfa_twin"
    )
    assert check.returncode == 2 and "melfa_twin has no 'slide' primitive" in check.stdout + (
        check.stderr
    )
    broken = _run(
        installed, "-m", "mp_gym.cli", "run", "asm/grasp_lift.xml", "--embodiment", "no_spec"
    )
    assert broken.returncode == 2
    assert "embodiment plugin 'no_spec' (plugin_no_spec): it defines no SPEC" in (
        broken.stdout + broken.stderr
    )
    assert "Traceback" not in broken.stdout + broken.stderr
