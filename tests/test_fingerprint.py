"""baselines/fingerprint.py: one run's fingerprint equals the next one's, and a difference is
named by its first step."""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
import fingerprint

ENV = "GraspRobustness-Melfa-v0"  # the cheapest scene


def test_two_runs_of_one_build_give_the_same_fingerprint(tmp_path, capsys):
    out = tmp_path / "a.json"
    assert fingerprint.main(["--env", ENV, "--seeds", "0", "--out", str(out)]) == 0
    document = json.loads(out.read_text())
    prints = document["episodes"]
    assert document["provenance"]["numerics"]["outcome"]  # the kernels it ran, recorded
    assert list(prints) == [f"{ENV}/0"] and len(prints[f"{ENV}/0"]) > fingerprint.RANDOM_ACTIONS
    assert fingerprint.main(["--env", ENV, "--seeds", "0", "--compare", str(out)]) == 0
    assert "bitwise the same" in capsys.readouterr().out


def test_a_difference_is_named_by_its_first_step():
    before = {"E/0": ["a", "b", "c"], "E/1": ["x"], "F/0": ["y"]}
    now = {"E/0": ["a", "B", "C"], "E/1": ["x", "z"], "G/0": ["w"]}
    assert fingerprint.differences(now, before) == {
        "E/0": "differs from step 1",
        "E/1": "2 steps against 1",
        "G/0": "not in the other fingerprint",
    }
    assert fingerprint.differences(before, before) == {}


@pytest.mark.parametrize(
    ("argv", "named"),
    [(["--seeds", "zero"], "--seeds"), (["--env", "Nope-v0"], "--env")],
)
def test_a_bad_argument_is_a_usage_error_not_a_traceback(capsys, argv, named):
    with pytest.raises(SystemExit) as exit_info:
        fingerprint.main(argv)
    assert exit_info.value.code == 2
    assert named in capsys.readouterr().err


@pytest.mark.parametrize(
    "text", ["not json", "[1, 2]", '{"E/0": [1]}', '{"episodes": {"E/0": [1]}, "provenance": {}}']
)
def test_a_file_that_is_no_fingerprint_is_a_usage_error(tmp_path, capsys, text):
    bad = tmp_path / "bad.json"
    bad.write_text(text)
    with pytest.raises(SystemExit) as exit_info:
        fingerprint.main(["--env", ENV, "--compare", str(bad)])
    assert exit_info.value.code == 2
    assert "--compare" in capsys.readouterr().err


def test_a_provenance_that_is_no_record_is_left_unread(tmp_path, capsys):
    out = tmp_path / "a.json"
    assert fingerprint.main(["--env", ENV, "--seeds", "0", "--out", str(out)]) == 0
    odd = tmp_path / "odd.json"
    odd.write_text(
        json.dumps({"episodes": json.loads(out.read_text())["episodes"], "provenance": ["x"]})
    )
    assert fingerprint.main(["--env", ENV, "--seeds", "0", "--compare", str(odd)]) == 0
    assert "bitwise the same" in capsys.readouterr().out


def test_a_bare_map_of_an_earlier_fingerprint_still_compares(tmp_path, capsys):
    out = tmp_path / "a.json"
    assert fingerprint.main(["--env", ENV, "--seeds", "0", "--out", str(out)]) == 0
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps(json.loads(out.read_text())["episodes"]))
    assert fingerprint.main(["--env", ENV, "--seeds", "0", "--compare", str(bare)]) == 0
    assert "bitwise the same" in capsys.readouterr().out


def test_other_numerics_are_named_beside_the_difference():
    now = {
        "numpy": "2.4.6",
        "mujoco": "4.0.1",
        "python": "3.11.7",
        "numerics": {"blas_core": "Haswell", "numpy_simd": ["X86_V3"]},
    }
    other = {
        **now,
        "numpy": "2.5.0",
        "numerics": {"blas_core": "SkylakeX", "numpy_simd": ["X86_V3", "X86_V4"]},
    }
    assert fingerprint.machine_differences(now, now) == []
    assert fingerprint.machine_differences(now, {**now, "numerics": "x"}) == [
        "blas_core None against Haswell",
        "numpy_simd None against ['X86_V3']",
    ]
    assert fingerprint.machine_differences(now, other) == [
        "numpy 2.5.0 against 2.4.6",
        "blas_core SkylakeX against Haswell",
        "numpy_simd ['X86_V3', 'X86_V4'] against ['X86_V3']",
    ]


def test_other_versions_with_the_same_trajectories_are_named_as_such(tmp_path, capsys):
    # another interpreter build that runs the same episodes is no cause for alarm: the message
    # names the difference and says the trajectories are these
    out = tmp_path / "a.json"
    assert fingerprint.main(["--env", ENV, "--seeds", "0", "--out", str(out)]) == 0
    document = json.loads(out.read_text())
    document["provenance"]["python"] = "3.11.0"
    other = tmp_path / "other.json"
    other.write_text(json.dumps(document))
    capsys.readouterr()
    assert fingerprint.main(["--env", ENV, "--seeds", "0", "--compare", str(other)]) == 0
    printed = capsys.readouterr().out
    assert "bitwise the same" in printed and "and its trajectories are these" in printed
    assert "python 3.11.0 against" in printed


COMMITTED = Path(__file__).resolve().parents[1] / "baselines" / "results" / "fingerprint.json"


@pytest.mark.slow
def test_this_machine_runs_the_committed_trajectories(capsys):
    """Bitwise reproduction on another machine is the subject here: with the pinned kernels and
    the committed fingerprint's versions, every one of its 18 episodes is the same (23 s)."""
    from mp_gym.provenance import provenance

    committed = json.loads(COMMITTED.read_text())
    origin = provenance()
    other = fingerprint.machine_differences(origin, committed["provenance"])
    if origin["numerics"]["outcome"] != "pinned" or other:
        pytest.skip(
            f"not the committed fingerprint's numerics: {origin['numerics']['outcome']}, {other}"
        )
    assert fingerprint.main(["--compare", str(COMMITTED)]) == 0, capsys.readouterr().out
