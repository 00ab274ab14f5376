"""The benchmark runs end to end on one env and writes its JSON and markdown (no timed asserts)."""

import json
import os
import sys

from mp_gym.bench import ENV_KEYS, JSON_KEYS
from mp_gym.cli import main


def test_bench_one_env_writes_json_and_markdown(tmp_path):
    out, md = tmp_path / "bench.json", tmp_path / "BENCHMARKS.md"
    argv = [
        "bench",
        "--env",
        "GraspRobustness-Melfa-v0",
        "--repeats",
        "1",
        "--experiment",
        "",
        "--in-process",
        "--json",
        str(out),
        "--md",
        str(md),
    ]
    assert main(argv) == 0
    result = json.loads(out.read_text())
    assert set(JSON_KEYS) <= set(result)
    (env,) = result["envs"]
    assert set(ENV_KEYS) <= set(env)
    assert env["env_id"] == "GraspRobustness-Melfa-v0"
    assert env["physics_steps"] > 0 and env["ratio"] > 0.0
    assert env["primitives"]["grasp"]["count"] == 1
    # what is not physics is a positive share of each tick, and less than the whole step
    tick_wall = 20 / env["env_steps_per_s"]  # a tick is 20 physics steps; one repeat's rate
    assert 0.0 < 1e-6 * env["python_us_per_tick"] < tick_wall
    assert env["python_us_per_tick_at_goal"] > 0.0
    # raw mj_step replayed the env's own physics bitwise: both sides of the ratio did the same work
    assert env["replay_exact"] is True and env["deterministic"] is True
    for key in ("cpu", "cores", "python", "mujoco", "date", "commit", "dirty", "command"):
        assert key in result["machine"]
    # which build of Python ran: its file (a venv's link resolved) and its build date
    assert result["machine"]["interpreter"].startswith(
        os.path.realpath(sys.executable) + ", built "
    )
    assert result["machine"]["numerics"]["outcome"]  # the kernels the figures came from
    assert "GraspRobustness-Melfa-v0" in md.read_text()


def test_the_recorders_own_time_is_left_out_of_the_env_side():
    import gymnasium as gym

    from mp_gym.bench import SNAPSHOT_EVERY, _episode, _RawReplay

    class SlowRecorder(_RawReplay):
        """Reports 10 s of its own per tick: what the env side would pay if it were counted."""

        def __call__(self, plant) -> None:
            super().__call__(plant)
            self.hook_wall += 10.0

    env = gym.make("GraspRobustness-Melfa-v0")
    u = env.unwrapped
    raw = SlowRecorder(u.model, SNAPSHOT_EVERY, u.robot.physics_steps_per_tick)
    records = _episode(env, 0, raw)
    env.close()
    assert records and raw.exact
    for _, steps, wall, physics in records:
        assert physics > 0.0  # MuJoCo's step timer counted the step's physics
        ticks = steps // u.robot.physics_steps_per_tick
        # the step's wall time less 10 s per tick: below zero by nearly all of it (a step
        # itself takes well under 10 s)
        assert wall < -10.0 * (ticks - 1)


def test_bad_arguments_are_refused_before_any_env_runs(tmp_path, capsys):
    """Each bad argument is named with what would be right, before the first env is benched (a
    run takes minutes, and used to end in an internal error, its figures lost)."""
    not_bench = tmp_path / "sec5.json"
    not_bench.write_text('{"experiments": {}}')
    broken = tmp_path / "broken.json"
    broken.write_text("{")
    (tmp_path / "a_file").write_text("")
    cases = [
        (["--repeats", "0"], "--repeats must be at least 1, got 0"),
        (["--repeats", "-1"], "--repeats must be at least 1, got -1"),
        (["--experiment", "nosuch"], "unknown experiment 'nosuch'; valid: grasp-robustness"),
        (["--experiment", "grasp-robustness", "--trials", "0"], "--trials must be at least 1"),
        (["--json", str(tmp_path / "a_file" / "b.json")], "which is a file"),
        (["--json", str(tmp_path / "b.txt")], "unknown file type '.txt'"),
        (["--md", str(tmp_path)], "unknown file type"),
        (["--before", str(tmp_path / "missing.json")], "cannot read it"),
        (["--before", str(broken)], "not JSON"),
        (["--before", str(not_bench)], "not a bench result"),
    ]
    for extra, message in cases:
        out = tmp_path / "bench.json"
        argv = ["bench", "--env", "GraspRobustness-Melfa-v0", "--experiment", "", "--json"]
        argv += [str(out), "--md", "", *extra]
        assert main(argv) == 2, extra
        err = capsys.readouterr().err
        assert message in err, (extra, err)
        assert "steps/s" not in err  # no env ran (it prints its ratio and steps/s)
        assert not out.exists()


def test_before_is_read_before_the_new_result_replaces_it(tmp_path):
    """``--before`` may name the very file ``--json`` overwrites: the comparison is with the
    earlier run, not with itself."""
    out, md = tmp_path / "bench.json", tmp_path / "BENCHMARKS.md"
    earlier = {"envs": [{"env_id": "GraspRobustness-Melfa-v0", "ratio": 0.123}]}
    out.write_text(json.dumps(earlier))
    argv = ["bench", "--env", "GraspRobustness-Melfa-v0", "--repeats", "1", "--experiment", ""]
    argv += ["--in-process", "--json", str(out), "--md", str(md), "--before", str(out)]
    assert main(argv) == 0
    row = next(line for line in md.read_text().splitlines() if "GraspRobustness-Melfa" in line)
    assert "| 0.12 |" in row
