"""baselines/ab_python.py: the paired comparison runs each code from its own tree, finds a commit
against itself the same trajectories, and refuses what it cannot compare with a usage error."""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
import ab_python

ROOT = ab_python.ROOT

pytestmark = pytest.mark.skipif(not (ROOT / ".git").exists(), reason="needs the git checkout")


def test_head_against_this_tree_runs_the_same_trajectories(tmp_path, capsys):
    out = tmp_path / "ab.json"
    assert (
        ab_python.main(
            ["HEAD", "--envs", "GraspRobustness-Melfa-v0", "--pairs", "2", "--json", str(out)]
        )
        == 0
    )
    record = json.loads(out.read_text())
    melfa = record["envs"]["GraspRobustness-Melfa-v0"]
    # a clean checkout is HEAD: what differs between the two is the hour, not the episodes
    if not record["provenance"]["dirty"]:
        assert melfa["same_trajectories"] is True
    assert melfa["pairs"] == 2 and melfa["old_us_per_tick"] > 0.0 and melfa["new_us_per_tick"] > 0.0
    lo, hi = melfa["saved_interval"]
    assert lo <= melfa["saved_us_per_tick"] <= hi
    assert len(record["old_commit"]) == 40
    # both sides ran this interpreter (no --old-python): the record says which
    assert record["interpreters"]["old"] == record["interpreters"]["new"]
    assert record["interpreters"]["new"]["python"] == sys.version.split()[0]
    assert "GraspRobustness-Melfa-v0" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["no-such-rev"], "no-such-rev"),
        (["HEAD", "--pairs", "1"], "--pairs"),
        (["HEAD", "--envs", "Grasp-Melfa"], "env ID"),
        (["HEAD", "--old-python", "/no/such/python"], "--old-python"),
    ],
)
def test_what_cannot_be_compared_is_a_usage_error(capsys, argv, named):
    with pytest.raises(SystemExit) as exc:
        ab_python.main(argv)
    assert exc.value.code == 2
    assert named in capsys.readouterr().err


def test_a_tree_without_the_bench_episode_ends_with_a_message(tmp_path, capfd):
    # an mp_gym older than mp_gym.bench._episode: its worker fails on import, and the comparison
    # says which tree's worker ended instead of hanging on its output
    (tmp_path / "mp_gym").mkdir()
    (tmp_path / "mp_gym" / "__init__.py").write_text("")
    with pytest.raises(RuntimeError, match="ended"):
        ab_python.compare(tmp_path, ["GraspRobustness-Melfa-v0"], 2)
    assert "mp_gym.bench" in capfd.readouterr().err


def test_a_worker_that_prints_to_stdout_is_a_message(tmp_path):
    # the protocol is one JSON line an answer: a tree whose import prints is named, not parsed
    (tmp_path / "mp_gym").mkdir()
    (tmp_path / "mp_gym" / "__init__.py").write_text("print('hello')\n")
    with pytest.raises(RuntimeError, match="printed 'hello'"):
        ab_python.compare(tmp_path, ["GraspRobustness-Melfa-v0"], 2)
