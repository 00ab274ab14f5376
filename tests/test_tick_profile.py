"""baselines/tick_profile.py: its parts hold the Python of the steps they time, and it leaves the
env's modules as it found them."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
import tick_profile

from mp_gym.envs import primitive_env, spaces
from mp_gym.translation import translate


def test_the_parts_are_what_the_ticks_spent_and_the_modules_are_restored():
    parts, python, physics, per_step = tick_profile.profile("GraspRobustness-Melfa-v0", 1)
    assert python > 0.0 and physics > 0.0 and per_step >= 1.0
    for name in (
        "tick: arm servo",
        "tick: hand servo",
        "conditions: grasp_lost",
        "step: decode action",
        "step: translate ASM",
        "tick: ParallelGrasp.tick",
    ):
        assert parts[name] > 0.0, name
    # the physics ran inside Robot.step, and no part is more than the Python it is part of
    assert parts["tick: Robot.step around the physics"] >= 0.0
    assert parts["run loop and the rest"] >= 0.0
    assert sum(parts.values()) == pytest.approx(python)
    assert primitive_env.decode_action is spaces.decode_action
    assert primitive_env.translate is translate


@pytest.mark.parametrize(
    ("argv", "named"),
    [(["GraspRobustness-Melfa-v0", "--episodes", "0"], "--episodes"), (["Grasp-Melfa"], "env ID")],
)
def test_a_bad_argument_is_a_usage_error_not_a_traceback(capsys, argv, named):
    with pytest.raises(SystemExit) as exit_info:
        tick_profile.main(argv)
    assert exit_info.value.code == 2
    assert named in capsys.readouterr().err
