"""The third robot as a plugin: found through its entry point only, its model as its README says,
and the library's plans running on it unchanged."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from mp_gym import embodiments

REPO = Path(__file__).resolve().parents[3]


def test_it_is_an_installed_plugin_that_mp_gym_never_names():
    assert "ur5e_sdh" in embodiments.usable()
    assert "ur5e_sdh" not in embodiments.BUILTIN
    named = [
        str(path.relative_to(REPO))
        for path in (REPO / "mp_gym").rglob("*")
        if path.is_file()
        and path.suffix in (".py", ".xml", ".md", ".toml", ".json")
        and any(word in path.read_text() for word in ("ur5e", "Ur5e", "UR5e", "sdh", "SDH"))
    ]
    assert named == []


@pytest.fixture(scope="module")
def home():
    spec = embodiments.module("ur5e_sdh").SPEC
    model = mujoco.MjModel.from_xml_path(str(spec.scene_path()))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(spec.home_key).id)
    mujoco.mj_forward(model, data)
    return model, data


def test_home_puts_the_tcp_above_the_table_centre_pointing_down(home):
    _, data = home
    tcp = data.site("tcp")
    rot = tcp.xmat.reshape(3, 3)
    assert np.allclose(tcp.xpos, (0.0, 0.0, 0.30), atol=1e-3)
    assert rot[:, 2] @ (0.0, 0.0, -1.0) > np.cos(np.radians(1.0))  # approach axis down
    assert rot[:, 0] @ (1.0, 0.0, 0.0) > np.cos(np.radians(1.0))  # closing axis along +x


def test_the_open_hand_takes_the_widest_household_object(home):
    _, data = home
    tcp = data.site("tcp").xpos
    thumb = data.site("touch_thumb_0").xpos - tcp
    f1 = data.site("touch_f1_0").xpos - tcp
    assert f1[0] - thumb[0] > 0.060 + 0.03  # 60 mm objects with room either side
    tip = data.site("touch_thumb_4").xpos - tcp
    assert -0.045 < tip[2] < -0.015  # the open fingertips a few cm below the tcp


def test_the_library_plans_translate_and_a_grasp_lifts():
    from mp_gym.paths import library_asms
    from mp_gym.rollout import run_asm

    for path in library_asms():
        embodiments.check_translatable(_load(path), "ur5e_sdh")
    # measured 10 / 10 seeds (closing note of issue 24): 2 of 3 leaves room for other CPUs
    outcomes = [
        run_asm(REPO / "asm" / "grasp_lift.xml", "ur5e_sdh", seed=s).outcome for s in range(3)
    ]
    assert outcomes.count("success") >= 2, outcomes


def _load(path):
    from mp_gym.asm import load_asm

    return load_asm(path)
