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
    prints = json.loads(out.read_text())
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


@pytest.mark.parametrize("text", ["not json", "[1, 2]", '{"E/0": [1]}'])
def test_a_file_that_is_no_fingerprint_is_a_usage_error(tmp_path, capsys, text):
    bad = tmp_path / "bad.json"
    bad.write_text(text)
    with pytest.raises(SystemExit) as exit_info:
        fingerprint.main(["--env", ENV, "--compare", str(bad)])
    assert exit_info.value.code == 2
    assert "--compare" in capsys.readouterr().err
