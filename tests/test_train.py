"""baselines/train.py smoke runs (flat PPO and the hybrid PPO) and the hybrid distribution."""

import json
import pickle
import sys
from pathlib import Path

import numpy as np
import pytest

BASELINES = Path(__file__).resolve().parents[1] / "baselines"
sys.path.insert(0, str(BASELINES))

ENV = "GraspRobustness-Tombatossals-v0"


@pytest.mark.parametrize("algo", ["ppo", "hybrid_ppo"])
def test_a_smoke_run_trains_and_writes_a_model(tmp_path, algo):
    import train

    out = tmp_path / algo
    run = train.main(
        [
            "--env", ENV, "--algo", algo, "--timesteps", "64", "--seed", "0",
            "--out", str(out), "--hyper", json.dumps({"n_steps": 32, "n_epochs": 1}),
            "--env-kwargs", json.dumps({"approach_error": [0.05, 15]}),
            *(["--tensorboard"] if algo == "ppo" else ["--action-frame", "estimate"]),
        ]
    )  # fmt: skip
    assert run["timesteps"] >= 64  # two rollouts: PPO updated the policy in between
    # what the run saw, recorded: the robot's senses (no object pose), the paper's error
    assert run["observation_mode"] == "blind" and run["cloned"] is False
    frame = "workspace" if algo == "ppo" else "estimate"
    setup = {"observation_mode": "blind", "approach_error": [0.05, 15]}
    assert run["action_frame"] == frame
    assert run["env_kwargs"] == (setup if algo == "ppo" else {**setup, "action_frame": frame})
    assert run["seed"] == 0 and run["wall_s"] > 0 and "commit" in run
    for name in ("model.zip", "vecnormalize.pkl", "episodes.csv", "run.json"):
        assert (out / name).is_file(), name
    if algo == "ppo":  # the train extra's tensorboard wrote its event file
        assert list((out / "tb").rglob("events.out.tfevents.*"))
    model = train.load_model(algo, out / "model.zip")
    assert model.num_timesteps == run["timesteps"]


@pytest.mark.slow
def test_evaluate_runs_all_three_policies(tmp_path):
    import evaluate
    import train

    out = tmp_path / "run"
    train.main(["--env", ENV, "--algo", "hybrid_ppo", "--timesteps", "64", "--out", str(out),
                "--hyper", json.dumps({"n_steps": 64, "n_epochs": 1})])  # fmt: skip
    entry = evaluate.main(["--model", str(out), "--episodes", "2", "--workers", "1",
                           "--results", str(tmp_path / "learning.json")])  # fmt: skip
    assert set(entry["eval"]) == {"trained", "random", "scripted"}
    assert entry["eval"]["scripted"]["success_rate"] == 1.0
    # measured on the env the model was trained on, and recorded so
    assert entry["env_kwargs"] == {"observation_mode": "blind"} and entry["cloned"] is False
    assert json.loads((tmp_path / "learning.json").read_text())["runs"][0]["env"] == ENV


def test_behaviour_cloning_copies_the_planner(tmp_path):
    """A few planner episodes cloned: the policy's most likely actions are the planner's (the
    primitive sequence of GraspRobustness: move, grasp, transport) and its likelihood rose."""
    import torch as th
    import train

    out = tmp_path / "bc"
    run = train.main(
        [
            "--env", ENV, "--algo", "hybrid_ppo", "--timesteps", "64", "--seed", "0",
            "--out", str(out), "--hyper", json.dumps({"n_steps": 64, "n_epochs": 1}),
            "--bc-episodes", "4", "--bc-epochs", "60",
        ]
    )  # fmt: skip
    bc = run["behaviour_cloning"]
    assert run["cloned"] is True
    assert bc["samples"] == 12 and bc["planner_success_rate"] > 0.5
    demos = train.planner_demonstrations(ENV, 2, 100_000, 0.95)
    model = train.load_model("hybrid_ppo", out / "model.zip")
    with open(out / "vecnormalize.pkl", "rb") as f:
        norm = pickle.load(f)
    obs = norm.normalize_obs(
        {"observation": demos["observation"], "action_mask": demos["action_mask"]}
    )
    with th.no_grad():
        batch = {k: th.as_tensor(np.asarray(v, np.float32)) for k, v in obs.items()}
        chosen = model.policy.get_distribution(batch).mode()
    np.testing.assert_array_equal(chosen[:, 0].numpy(), demos["actions"][:, 0])


def test_the_box_task_env_senses_no_object_poses_and_carries_the_vision_proposal():
    import gymnasium as gym
    import train

    from mp_gym.wrappers import VisionProposal

    env = train.task_env("BoxEmpty-Tombatossals-v0")
    blind = gym.make("BoxEmpty-Tombatossals-v0", observation_mode="blind")
    n = blind.observation_space.shape[0] + len(VisionProposal.FEATURES)
    obs, info = env.reset(seed=0)
    assert obs.shape == (n,) and "removed" in info
    env.close()
    blind.close()


def test_learning_results_keep_runs_of_other_env_setups_apart(tmp_path):
    import evaluate

    results = tmp_path / "learning.json"
    run = {"env": ENV, "algo": "hybrid_ppo", "seed": 0, "cloned": False}
    blind = {"observation_mode": "blind"}
    evaluate.merge(results, {**run, "env_kwargs": blind, "eval": 1})
    evaluate.merge(results, {**run, "env_kwargs": {**blind, "action_frame": "estimate"}})
    evaluate.merge(results, {**run, "env_kwargs": blind, "eval": 2})  # replaces the first
    evaluate.merge(results, {**run, "env_kwargs": blind, "n_envs": 2, "eval": 3})  # 2 processes
    runs = json.loads(results.read_text())["runs"]
    assert len(runs) == 3 and {r.get("eval") for r in runs} == {2, 3, None}


def test_every_task_env_senses_no_object_pose_unless_asked():
    import gymnasium as gym
    import train

    env = train.task_env(ENV)
    blind = gym.make(ENV, observation_mode="blind")
    state = train.task_env(ENV, observation_mode="state")  # privileged, asked for by name
    assert env.observation_space == blind.observation_space
    assert state.observation_space.shape[0] > blind.observation_space.shape[0]
    for e in (env, blind, state):
        e.close()


def test_planner_demonstrations_split_over_workers_are_the_serial_ones():
    import train

    serial = train.planner_demonstrations(ENV, 3, 100_000, 0.95)
    split = train.planner_demonstrations(ENV, 3, 100_000, 0.95, workers=2)

    # the seeds are split 0, 2 | 1: the same rows in another order
    def rows(demos):
        return sorted(map(tuple, np.c_[demos["observation"], demos["actions"]].round(5)))

    assert len(serial["actions"]) == len(split["actions"])
    assert rows(serial) == rows(split)


@pytest.mark.parametrize("script", ["train.py", "evaluate.py"])
def test_a_bad_env_id_is_a_usage_error_not_a_traceback(script):
    import subprocess

    argv = ["--env", "BoxEmpty-Tomba-v0", "--algo", "ppo", "--timesteps", "1", "--out", "/tmp/x"]
    result = subprocess.run(
        [sys.executable, str(BASELINES / script), *argv[: 2 if script == "evaluate.py" else 8]],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "did you mean 'BoxEmpty-Tombatossals-v0'" in result.stderr


@pytest.mark.parametrize(
    ("extra", "says"),
    [
        (["--env-kwargs", "{approach_error: 1}"], "is not JSON"),
        (["--env-kwargs", "[0.05, 15]"], "expected a JSON object"),
        (["--bc-episodes", "2"], "only with --algo hybrid_ppo"),
        (["--algo", "hybrid_ppo", "--bc-episodes", "2", "--action-frame", "estimate"], "workspace"),
    ],
)
def test_bad_training_options_are_usage_errors_that_say_why(capsys, extra, says):
    import train

    argv = ["--env", ENV, "--algo", "ppo", "--timesteps", "1", "--out", "/tmp/x", *extra]
    with pytest.raises(SystemExit) as exit_:
        train.parse_args(argv)
    assert exit_.value.code == 2 and says in capsys.readouterr().err


def running(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie (Linux /proc)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def descendants(pid: int) -> set[int]:
    """The running processes under ``pid`` (Linux /proc)."""
    parents: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[0] != "Z":
            parents.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, todo = set(), [pid]
    while todo:
        for child in parents.get(todo.pop(), []):
            found.add(child)
            todo.append(child)
    return found


def pool_workers(pid: int) -> set[int]:
    """The processes ``pid`` spawned itself (the demonstrations' pool; the SubprocVecEnv's
    workers are the forkserver's children)."""
    found = set()
    for child in descendants(pid):
        try:  # a process may end between the listing and the read
            cmdline = Path(f"/proc/{child}/cmdline").read_bytes()
            parent = Path(f"/proc/{child}/stat").read_text().rsplit(")", 1)[1].split()[1]
        except OSError:
            continue
        if b"spawn_main" in cmdline and parent == str(pid):
            found.add(child)
    return found


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("phase", ["demonstrations", "learning"])
def test_a_run_stopped_by_sigterm_stops_its_workers_and_saves_what_it_learnt(tmp_path, phase):
    import signal
    import subprocess
    import time

    out = tmp_path / "run"
    # the planner's demonstrations take minutes; PPO's learning runs on for 10^6 steps
    args = (
        ["--algo", "hybrid_ppo", "--bc-episodes", "400"]
        if phase == "demonstrations"
        else ["--algo", "ppo", "--hyper", json.dumps({"n_steps": 8, "n_epochs": 1})]
    )
    proc = subprocess.Popen(
        [sys.executable, str(BASELINES / "train.py"), "--env", "GraspRobustness-Melfa-v0",
         "--timesteps", "1000000", "--n-envs", "2", "--out", str(out), *args],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 300
        while not (
            len(pool_workers(proc.pid)) == 2
            if phase == "demonstrations"
            else (out / "episodes.csv").is_file()
        ):
            assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
            assert time.monotonic() < deadline, f"no {phase} after 300 s"
            time.sleep(0.2)
        workers = descendants(proc.pid)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=120) == 128 + signal.SIGTERM
    finally:
        proc.kill()
    deadline = time.monotonic() + 30
    while (left := {p for p in workers if running(p)}) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not left, f"workers {sorted(left)} still running after the run stopped"
    if phase == "learning":
        assert (out / "model.zip").is_file() and (out / "vecnormalize.pkl").is_file()
