"""baselines/tick_instructions.py: callgrind_annotate's lines summed per shared object, the counted
run's code taken from the tree asked for, and what it cannot count refused with a usage error."""

import shutil
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
import tick_instructions

ANNOTATED = """\
--------------------------------------------------------------------------------
Ir                    file:function
--------------------------------------------------------------------------------
256,865,208 ( 4.35%)  ???:mj_collision [/venv/site-packages/mujoco/libmujoco.so.4.0.1]
162,441,514 ( 2.75%)  ???:mj_collideOBB [/venv/site-packages/mujoco/libmujoco.so.4.0.1]
 66,475,394 ( 0.91%)  ./string/memmove-vec.S:__memcpy_avx_unaligned_erms [/usr/lib/libc.so.6]
        570 ( 0.00%)  ???:0x0000000000001040 [/usr/lib/libc.so.6]
5,904,879,169 (100.0%)  PROGRAM TOTALS
"""


def test_the_annotated_lines_are_summed_per_shared_object():
    counts = tick_instructions.per_object(ANNOTATED)
    assert counts == {"libmujoco.so.4.0.1": 419_306_722, "libc.so.6": 66_475_964}


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["GraspRobustness-Melfa-v0", "--episodes", "0"], "--episodes"),
        (["Grasp-Melfa"], "env ID"),
        (["GraspRobustness-Melfa-v0", "--tree", "/nonexistent"], "--tree"),
    ],
)
def test_a_bad_argument_is_a_usage_error_not_a_traceback(capsys, argv, named):
    with pytest.raises(SystemExit) as exit_info:
        tick_instructions.main(argv)
    assert exit_info.value.code == 2
    assert named in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("valgrind") is None, reason="needs valgrind")
def test_one_episode_counts_physics_and_the_rest(tmp_path):
    r = tick_instructions.count("GraspRobustness-Melfa-v0", 1)
    assert r["ticks"] > 0 and r["episodes"] == 1
    # the physics is most of a tick's instructions, and the rest a twentieth of it or more
    assert r["physics_per_tick"] > r["outside_physics_per_tick"] > 0.05 * r["physics_per_tick"]
