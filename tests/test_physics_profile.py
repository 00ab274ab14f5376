"""baselines/physics_profile.py: its variants are checked, and it times what it is given."""

import argparse
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
import physics_profile


def test_a_variant_names_model_opt_fields_with_numbers():
    assert physics_profile.parse_variant("") == {}
    assert physics_profile.parse_variant("impratio=10, noslip_iterations=4") == {
        "impratio": 10.0,
        "noslip_iterations": 4.0,
    }
    with pytest.raises(argparse.ArgumentTypeError, match=r"not a field of model\.opt"):
        physics_profile.parse_variant("impratoi=10")
    with pytest.raises(argparse.ArgumentTypeError, match="NAME=NUMBER"):
        physics_profile.parse_variant("impratio=ten")


@pytest.mark.parametrize(
    ("argv", "named"),
    [(["--variants", "impratio"], "--variants"), (["--sleep", "--attempts", "0"], "--attempts")],
)
def test_a_bad_argument_is_a_usage_error_not_a_traceback(capsys, argv, named):
    with pytest.raises(SystemExit) as exit_info:
        physics_profile.main(argv)
    assert exit_info.value.code == 2
    assert named in capsys.readouterr().err


def test_step_all_times_the_states_it_is_given():
    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><geom type="plane" size="1 1 0.1"/>'
        '<body pos="0 0 0.05"><freejoint/><geom type="box" size="0.05 0.05 0.05"/></body>'
        "</worldbody></mujoco>"
    )
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, 50)  # resting on the plane: in contact
    state = np.empty(mujoco.mj_stateSize(model, physics_profile.STATE))
    mujoco.mj_getState(model, data, state, physics_profile.STATE)
    us, timers, contacts = physics_profile.step_all(model, [state, state], steps=5)
    assert us > 0.0 and contacts == 4.0
    assert set(timers) == set(physics_profile.TIMERS) and timers["POS_COLLISION"] > 0.0
    # plain mj_step (the sensors in every step) does the same physics
    us, timers, contacts = physics_profile.step_all(
        model, [state], steps=5, sensors_every_step=True
    )
    assert us > 0.0 and contacts == 4.0 and timers["POS_COLLISION"] > 0.0


def test_the_sensors_every_step_row_is_printed_beside_the_variants(capsys):
    argv = ["--attempts", "1", "--repeats", "1", "--variants", "", "--sensors-every-step"]
    assert physics_profile.main(argv) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-2].startswith("as committed ") and out[-1].startswith(physics_profile.EVERY_STEP)


def test_sleep_is_profiled_live_with_and_without(capsys):
    assert physics_profile.main(["--sleep", "--attempts", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].startswith("sleep ") and lines[2].startswith("no sleep ")
    for line in lines[1:]:
        us = float(line.split("us/step")[0].split()[-1])
        steps = int(line.split("contacts; ")[1].split()[0])
        assert us > 0.0 and steps > 0
