"""Train a Stable-Baselines3 learner on an mp-gym env: one action = one primitive with parameters.

    python baselines/train.py --env GraspRobustness-Tombatossals-v0 --algo hybrid_ppo \\
        --timesteps 20000 --seed 0 --out /tmp/runs/gr_hybrid [--n-envs 2] [--max-wall-s 1800]

Algorithms and the action each sees:

=============  ================================================================================
ppo, sac       the flat RAPS-style Box(21) of :class:`mp_gym.wrappers.FlattenPrimitiveAction`
               (argmax over logits for the discrete parts)
maskable_ppo   MaskablePPO (sb3-contrib) on a MultiDiscrete discretisation of the Dict action
               (:class:`mp_gym.wrappers.DiscretePrimitiveAction`), the primitive mask applied to
               its first part
hybrid_ppo     PPO with :class:`mp_gym.hybrid_ppo.HybridPolicy` on the Dict action: masked
               categorical over primitives, per-primitive Gaussian / categorical parameters
=============  ================================================================================

Observations are normalised by VecNormalize (its statistics are saved beside the model; rewards
are left as the env gives them). ``--n-envs K`` > 1 runs the envs in SubprocVecEnv workers.
Writes to ``--out``: ``model.zip``, ``vecnormalize.pkl``, ``checkpoints/``, ``episodes.csv`` (one
row per finished training episode: timesteps, success, return, length, removed) and ``run.json``
(the settings, the timesteps done, the wall time). ``--max-wall-s`` stops training early, at the
first rollout end after which one more rollout and its update would not fit (their cost taken as
the time between the last two rollout ends), so a run stays within a wall-time budget on a
shared machine (run.json says so).

``--bc-episodes N`` (hybrid_ppo) warm-starts the policy from the scripted planner
(:func:`planners.planner_for`): N planner episodes are recorded through the same wrappers (split
over ``--n-envs`` processes), the policy is fitted to their actions by maximum likelihood and its
value head to their returns (:func:`behaviour_cloning`), then PPO trains on as usual. Their wall
time counts in the run's.

Every policy sees the env of :func:`task_env`: what the robot senses (``observation_mode``
"blind") and what perception gives, the approach estimate in GraspRobustness's observation,
BoxEmpty's vision proposal (:class:`mp_gym.wrappers.VisionProposal`); never a ground-truth pose
unless ``--env-kwargs '{"observation_mode": "state"}'`` asks for it (privileged). run.json
records ``observation_mode``, ``env_kwargs``, ``cloned``, ``seed``, ``commit`` and ``wall_s``.
"""

from __future__ import annotations

import argparse
import csv
import json
import signal
import sys
import time
from pathlib import Path

import mp_gym.numerics  # noqa: F401  (first: pins the CPU-chosen kernels before NumPy loads)

import gymnasium as gym
import numpy as np

from mp_gym.envs.registration import env_id_argument
from mp_gym.provenance import git_state

sys.path.insert(0, str(Path(__file__).resolve().parent))

ALGOS = ("ppo", "sac", "maskable_ppo", "hybrid_ppo")
ROOT = Path(__file__).resolve().parents[1]


def code_hash() -> str:
    """A short hash of the simulator's source and assets (mp_gym/**/*.py, envs/assets/**/*.xml):
    results that name different hashes ran on different env code (the repository is edited
    while runs go on)."""
    import hashlib

    digest = hashlib.sha256()
    files = sorted([*ROOT.glob("mp_gym/**/*.py"), *ROOT.glob("envs/assets/**/*.xml")])
    for path in files:
        digest.update(str(path.relative_to(ROOT)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


# -- env wrappers ----------------------------------------------------------------------------------


class TaskOutcome(gym.Wrapper):
    """Adds ``info["removed"]`` uniformly across the tasks (``is_success`` is each task's own).

    BoxEmpty's ``removed`` counts the objects no longer in the box; elsewhere it is 1 on success.
    """

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._start = info.get("in_box")
        return obs, self._add(info)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, self._add(info)

    def _add(self, info):
        info = dict(info)
        info["is_success"] = bool(info.get("is_success", False))
        if "in_box" in info:
            info["removed"] = int(self._start - info["in_box"])
        else:
            info["removed"] = int(info["is_success"])
        return info


#: What a learner, and every policy measured against it, observes unless a run asks otherwise:
#: what the robot senses (proprioception, F/T, tactile, the last event) and what perception
#: gives (GraspRobustness's approach estimate, BoxEmpty's vision proposal), never a ground-truth
#: object pose. ``observation_mode="state"`` adds the poses: privileged, for ablations only.
OBSERVATION_MODE = "blind"


#: Where an action's pose is expressed: ``workspace`` (the env's own Dict action),
#: ``estimate`` (relative to the task's perception estimate of the approach,
#: :class:`mp_gym.wrappers.EstimateRelativeAction`; GraspRobustness, PushPick) or
#: ``estimate_tray`` (so, but transport and place relative to the tray; PushPick).
ACTION_FRAMES = ("workspace", "estimate", "estimate_tray")


def task_env(env_id: str, action_frame: str = "workspace", **kwargs) -> gym.Env:
    """The registered env as every policy here sees it (trained, random and scripted), with the
    outcome info (:class:`TaskOutcome`): made with :data:`OBSERVATION_MODE` unless ``kwargs``
    name another; BoxEmpty with the vision strategy's grasp proposal
    (:class:`mp_gym.wrappers.VisionProposal`) appended; the action in ``action_frame``."""
    from mp_gym.wrappers import EstimateRelativeAction, VisionProposal

    if action_frame not in ACTION_FRAMES:
        raise ValueError(f"action_frame {action_frame!r}; valid: {', '.join(ACTION_FRAMES)}")
    env = gym.make(env_id, **{"observation_mode": OBSERVATION_MODE, **kwargs})
    if env_id.startswith("BoxEmpty"):
        env = VisionProposal(env)
    if action_frame == "estimate":
        env = EstimateRelativeAction(env)
    elif action_frame == "estimate_tray":
        env = EstimateRelativeAction(env, carry_origin="tray")
    return TaskOutcome(env)


def json_object(text: str) -> dict:
    """An argparse ``type``: a JSON object (``--env-kwargs``), else a usage error saying so."""
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise argparse.ArgumentTypeError(f"{text!r} is not JSON ({exc.msg})") from None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected a JSON object of keyword arguments, e.g. "
            "'{\"approach_error\": [0.05, 15]}'"
        )
    return value


def env_setup(env_kwargs: dict | None, action_frame: str | None = None) -> dict:
    """A run's :func:`task_env` keyword arguments (gymnasium.make's, and ``action_frame`` where
    not the workspace) with the observation mode made explicit, for its record."""
    setup = {"observation_mode": OBSERVATION_MODE, **(env_kwargs or {})}
    if action_frame not in (None, "workspace"):
        setup["action_frame"] = action_frame
    return setup


def wrap(env: gym.Env, algo: str) -> gym.Env:
    """A :func:`task_env` made ready for ``algo``."""
    from mp_gym.wrappers import DiscretePrimitiveAction, FlattenPrimitiveAction

    if algo in ("ppo", "sac"):
        return FlattenPrimitiveAction(env)
    if algo == "maskable_ppo":
        return DiscretePrimitiveAction(env)
    if algo == "hybrid_ppo":
        from mp_gym.hybrid_ppo import wrap_hybrid

        return wrap_hybrid(env)
    raise ValueError(f"unknown algo {algo!r}; valid: {', '.join(ALGOS)}")


def make_env(env_id: str, algo: str, seed: int, rank: int, env_kwargs: dict | None = None):
    def thunk():
        import torch

        import mp_gym  # noqa: F401  (registers the envs)

        torch.set_num_threads(1)
        env = wrap(task_env(env_id, **(env_kwargs or {})), algo)
        env.reset(seed=seed + 1000 * rank)
        env.action_space.seed(seed + 1000 * rank)
        return env

    return thunk


def make_vec_env(env_id: str, algo: str, seed: int, n_envs: int, env_kwargs=None):
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecMonitor

    thunks = [make_env(env_id, algo, seed, rank, env_kwargs) for rank in range(n_envs)]
    venv = SubprocVecEnv(thunks) if n_envs > 1 else DummyVecEnv(thunks)
    return VecMonitor(venv, info_keywords=("is_success", "removed"))


def normalize(venv, algo: str, training: bool = True):
    from stable_baselines3.common.vec_env import VecNormalize

    keys = ["observation"] if algo == "hybrid_ppo" else None
    return VecNormalize(
        venv, training=training, norm_obs=True, norm_reward=False, clip_obs=10.0, norm_obs_keys=keys
    )


# -- the learners ---------------------------------------------------------------------------------


#: Hyperparameters per algorithm (sized for episodes of a few primitives and ~10-20 steps/s).
_PPO = dict(
    n_steps=128,
    batch_size=64,
    n_epochs=10,
    learning_rate=3e-4,
    gamma=0.95,
    gae_lambda=0.95,
    ent_coef=0.01,
)
HYPERS = {
    "ppo": {**_PPO, "policy_kwargs": dict(net_arch=[128, 128], log_std_init=-2.0)},
    "hybrid_ppo": {**_PPO, "policy_kwargs": dict(net_arch=[128, 128], log_std_init=-2.0)},
    # the masked policy has a categorical head only: no log_std
    "maskable_ppo": {**_PPO, "policy_kwargs": dict(net_arch=[128, 128])},
    "sac": dict(
        learning_starts=500,
        buffer_size=100_000,
        batch_size=256,
        train_freq=1,
        gradient_steps=1,
        gamma=0.95,
        policy_kwargs=dict(net_arch=[128, 128], log_std_init=-2.0),
    ),
}


def build_model(algo: str, venv, seed: int, tensorboard: str | None, overrides: dict):
    hyper = {**HYPERS[algo], **overrides}
    if algo in ("ppo", "hybrid_ppo", "maskable_ppo"):
        # n_steps is per env; a batch must divide the rollout
        hyper["batch_size"] = min(hyper["batch_size"], hyper["n_steps"] * venv.num_envs)
    common = dict(seed=seed, verbose=0, tensorboard_log=tensorboard, device="cpu")
    if algo == "ppo":
        from stable_baselines3 import PPO

        return PPO("MlpPolicy", venv, **common, **hyper)
    if algo == "hybrid_ppo":
        from stable_baselines3 import PPO

        from mp_gym.hybrid_ppo import HybridPolicy

        return PPO(HybridPolicy, venv, **common, **hyper)
    if algo == "maskable_ppo":
        from sb3_contrib import MaskablePPO

        return MaskablePPO("MlpPolicy", venv, **common, **hyper)
    if algo == "sac":
        from stable_baselines3 import SAC

        return SAC("MlpPolicy", venv, **common, **hyper)
    raise ValueError(f"unknown algo {algo!r}; valid: {', '.join(ALGOS)}")


def load_model(algo: str, path):
    """Load a model saved by :func:`main`."""
    if algo in ("ppo", "hybrid_ppo"):
        from stable_baselines3 import PPO

        if algo == "hybrid_ppo":
            import mp_gym.hybrid_ppo  # noqa: F401  (the policy class the zip names)
        return PPO.load(path, device="cpu")
    if algo == "maskable_ppo":
        from sb3_contrib import MaskablePPO

        return MaskablePPO.load(path, device="cpu")
    from stable_baselines3 import SAC

    return SAC.load(path, device="cpu")


# -- a warm start from the scripted planner --------------------------------------------------------


def _planner_episodes(env_id: str, seeds: list[int], gamma: float, env_kwargs=None) -> dict:
    """One worker's share of :func:`planner_demonstrations`."""
    from planners import planner_for

    import mp_gym  # noqa: F401  (registers the envs)
    from mp_gym.hybrid_ppo import HybridActionVector

    env = wrap(task_env(env_id, **(env_kwargs or {})), "hybrid_ppo")
    planner = planner_for(env_id)
    rows = {"observation": [], "action_mask": [], "actions": [], "returns": [], "successes": []}
    for seed in seeds:
        obs, info = env.reset(seed=seed)
        planner.reset(env, info)
        rewards = []
        done = False
        while not done:
            action = HybridActionVector.encode(planner.act(env, obs, info))
            rows["observation"].append(obs["observation"])
            rows["action_mask"].append(obs["action_mask"])
            rows["actions"].append(action)
            obs, reward, terminated, truncated, info = env.step(action)
            rewards.append(float(reward))
            done = terminated or truncated
        rows["successes"].append(bool(info.get("is_success", False)))
        g, back = 0.0, []
        for r in reversed(rewards):
            g = r + gamma * g
            back.append(g)
        rows["returns"].extend(reversed(back))
    env.close()
    return rows


def planner_demonstrations(
    env_id: str, episodes: int, seed: int, gamma: float, workers: int = 1, env_kwargs=None
) -> dict:
    """Run the scripted planner (:func:`planners.planner_for`) through the hybrid wrappers and
    record, per step, the observation dict, the action as the policy stores it and the discounted
    return from that step. Seeds ``seed + i``, split over ``workers`` processes; returns arrays
    and the planner's success rate."""
    from multiprocessing import get_context

    seeds = [seed + i for i in range(episodes)]
    shares = [seeds[k::workers] for k in range(workers) if seeds[k::workers]]
    if len(shares) > 1:
        # a Pool (not a ProcessPoolExecutor, which waits for its running tasks) terminates its
        # workers on leaving the block, also when the run is stopped half-way
        with get_context("spawn").Pool(len(shares)) as pool:
            parts = pool.starmap(
                _planner_episodes, [(env_id, share, gamma, env_kwargs) for share in shares]
            )
    else:
        parts = [_planner_episodes(env_id, seeds, gamma, env_kwargs)]
    merged = {k: [v for part in parts for v in part[k]] for k in parts[0]}
    successes = merged.pop("successes")
    return {
        "observation": np.asarray(merged["observation"], np.float32),
        "action_mask": np.asarray(merged["action_mask"], np.float32),
        "actions": np.asarray(merged["actions"], np.float32),
        "returns": np.asarray(merged["returns"], np.float32),
        "success_rate": float(np.mean(successes)) if successes else 0.0,
    }


def behaviour_cloning(model, venv, demos: dict, *, epochs: int, lr: float = 1e-3) -> dict:
    """Fit the hybrid policy to the planner's actions (maximum likelihood of the stored action
    under the masked hybrid distribution) and its value head to their discounted returns, after
    seeding the observation statistics with the demonstrations' observations (:func:`main` keeps
    them fixed from then on). PPO then goes on from this policy."""
    import torch as th

    venv.obs_rms["observation"].update(demos["observation"].astype(np.float64))
    obs = venv.normalize_obs(
        {"observation": demos["observation"], "action_mask": demos["action_mask"]}
    )
    policy = model.policy
    tensors = {k: th.as_tensor(np.asarray(v, np.float32)) for k, v in obs.items()}
    actions = th.as_tensor(demos["actions"])
    returns = th.as_tensor(demos["returns"])
    optim = th.optim.Adam(policy.parameters(), lr=lr)
    n = len(actions)
    gen = th.Generator().manual_seed(0)
    losses = []
    for _ in range(epochs):
        order = th.randperm(n, generator=gen)
        for start in range(0, n, 64):
            idx = order[start : start + 64]
            batch = {k: v[idx] for k, v in tensors.items()}
            values, log_prob, _ = policy.evaluate_actions(batch, actions[idx])
            loss = -log_prob.mean() + 0.5 * ((values.flatten() - returns[idx]) ** 2).mean()
            optim.zero_grad()
            loss.backward()
            optim.step()
            losses.append(loss.item())
    return {"samples": n, "epochs": epochs, "final_loss": round(float(np.mean(losses[-10:])), 4)}


# -- callbacks ------------------------------------------------------------------------------------


def callbacks(out: Path, total: int, n_envs: int, checkpoint_every: int, max_wall_s: float | None):
    from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback

    class Progress(BaseCallback):
        """A progress bar (tqdm; a text line without it), the episode log and the wall budget."""

        def _on_training_start(self) -> None:
            self.t0 = self.rollout_end = time.time()
            self.stopped_early = False
            self.file = open(out / "episodes.csv", "w", newline="")  # noqa: SIM115
            self.writer = csv.writer(self.file)
            self.writer.writerow(["timesteps", "wall_s", "success", "return", "length", "removed"])
            self.recent: list[float] = []
            try:
                from tqdm import tqdm

                self.bar = tqdm(total=total, unit="step", dynamic_ncols=True)
            except ImportError:
                self.bar = None
            self.last = 0

        def _on_step(self) -> bool:
            if self.stopped_early:  # the first step of the rollout after the wall budget
                return False
            if SIGTERM_DURING_LEARNING["received"]:
                return False
            for info in self.locals.get("infos", []):
                ep = info.get("episode")
                if ep is None:
                    continue
                success = float(info.get("is_success", False))
                self.recent = [*self.recent[-49:], success]
                self.writer.writerow(
                    [
                        self.num_timesteps,
                        round(time.time() - self.t0, 2),
                        int(success),
                        round(float(ep["r"]), 4),
                        int(ep["l"]),
                        int(info.get("removed", 0)),
                    ]
                )
            done = self.num_timesteps - self.last
            self.last = self.num_timesteps
            rate = f"{np.mean(self.recent):.2f}" if self.recent else "-"
            if self.bar is not None:
                self.bar.update(done)
                self.bar.set_postfix_str(f"success(last 50)={rate}", refresh=False)
            elif self.num_timesteps % max(1, 50 * n_envs) < n_envs:
                print(f"{self.num_timesteps}/{total} steps, success(last 50)={rate}", flush=True)
            return True

        def _on_rollout_end(self) -> None:
            self.file.flush()
            if max_wall_s is None:
                return
            now = time.time()
            span = now - self.rollout_end  # the last update and this rollout: one more's cost
            self.rollout_end = now
            # stop where one more would end past the budget: training stays within it (stopping
            # only once past it overran a 60-minute budget by a rollout, 21 s)
            if now - self.t0 + span > max_wall_s:
                self.stopped_early = True

        def _on_training_end(self) -> None:
            self.file.close()
            if self.bar is not None:
                self.bar.close()

    progress = Progress()
    ckpt = CheckpointCallback(
        save_freq=max(1, checkpoint_every // n_envs),
        save_path=str(out / "checkpoints"),
        name_prefix="model",
        save_vecnormalize=True,
    )
    return progress, [progress, ckpt]


# -- main -----------------------------------------------------------------------------------------


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--env", required=True, type=env_id_argument, help="e.g. GraspRobustness-Tombatossals-v0"
    )
    p.add_argument("--algo", required=True, choices=ALGOS)
    p.add_argument("--timesteps", type=int, required=True, help="primitive steps (all envs)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, type=Path, help="directory for the model and logs")
    p.add_argument("--n-envs", type=int, default=1)
    p.add_argument("--tensorboard", action="store_true", help="log to OUT/tb (needs tensorboard)")
    p.add_argument("--checkpoint-every", type=int, default=5000, help="steps between checkpoints")
    p.add_argument("--max-wall-s", type=float, default=None, help="stop after this wall time")
    p.add_argument(
        "--hyper", default="{}", help='JSON overrides of the hyperparameters, e.g. {"n_steps": 64}'
    )
    p.add_argument(
        "--bc-episodes",
        type=int,
        default=0,
        help="hybrid_ppo: first clone the scripted planner from this many episodes (seeds "
        "100000+), then train with PPO; their wall time counts in the run's",
    )
    p.add_argument("--bc-epochs", type=int, default=200, help="passes over the demonstrations")
    p.add_argument(
        "--env-kwargs",
        type=json_object,
        default={},
        help='JSON keyword arguments of gymnasium.make, e.g. {"approach_error": [0.05, 15]}; '
        f'observation_mode defaults to "{OBSERVATION_MODE}" (what the robot senses)',
    )
    p.add_argument(
        "--action-frame",
        choices=ACTION_FRAMES,
        default="workspace",
        help="estimate: the action's pose relative to the task's perception estimate "
        "(mp_gym.wrappers.EstimateRelativeAction; GraspRobustness, PushPick); estimate_tray: "
        "so, but transport and place relative to the tray (PushPick)",
    )
    args = p.parse_args(argv)
    if args.bc_episodes > 0 and args.algo != "hybrid_ppo":
        p.error("--bc-episodes: only with --algo hybrid_ppo")
    if args.bc_episodes > 0 and args.action_frame != "workspace":
        p.error("--bc-episodes: the planner acts in the workspace frame only")
    return args


#: Set by SIGTERM while PPO learns: the training callback stops at the next env step, so that
#: no pipe to a SubprocVecEnv worker is left half-written.
SIGTERM_DURING_LEARNING = {"armed": False, "received": False}


def stop_on_sigterm() -> None:
    """Make SIGTERM (``kill``, a scheduler's time limit) end the run as Ctrl-C does: the model
    learnt so far saved and the workers closed (killed outright, it saved nothing and left the
    planner demonstrations' workers running with no parent). While PPO learns it stops at the
    next env step, else at once; the exit status is 143 either way."""

    def handler(signum, frame):
        if SIGTERM_DURING_LEARNING["armed"]:
            SIGTERM_DURING_LEARNING["received"] = True
        else:
            raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, handler)


def main(argv=None) -> dict:
    import torch

    args = parse_args(argv)
    torch.set_num_threads(1)
    env_kwargs = env_setup(args.env_kwargs, args.action_frame)
    venv = normalize(
        make_vec_env(args.env, args.algo, args.seed, args.n_envs, env_kwargs), args.algo
    )
    try:
        return train_on(args, venv, env_kwargs)
    finally:
        venv.close()  # stops the workers, however the run ends


def train_on(args, venv, env_kwargs: dict) -> dict:
    """The run of :func:`main` on its (normalised) vec env; returns and writes its run.json."""
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    # the code and commit the run starts from (a commit made while it trains is not its code)
    started_on, started_at = code_hash(), git_state()[0]
    overrides = json.loads(args.hyper)
    tb = str(out / "tb") if args.tensorboard else None
    model = build_model(args.algo, venv, args.seed, tb, overrides)
    t0 = time.time()
    bc = None
    if args.bc_episodes > 0:
        gamma = {**HYPERS[args.algo], **overrides}["gamma"]
        demos = planner_demonstrations(
            args.env, args.bc_episodes, 100_000 + args.seed, gamma, args.n_envs, env_kwargs
        )
        bc = behaviour_cloning(model, venv, demos, epochs=args.bc_epochs)
        # the clone was fitted to observations normalised with the demonstrations' statistics:
        # keep them, so that PPO starts from (and stays measured against) the same inputs
        venv.training = False
        bc.update(
            episodes=args.bc_episodes,
            planner_success_rate=round(demos["success_rate"], 3),
            wall_s=round(time.time() - t0, 1),
        )
        print(f"behaviour cloning: {json.dumps(bc)}", flush=True)
    budget = None if args.max_wall_s is None else max(0.0, args.max_wall_s - (time.time() - t0))
    progress, cbs = callbacks(out, args.timesteps, args.n_envs, args.checkpoint_every, budget)
    t_rl = time.time()
    try:
        SIGTERM_DURING_LEARNING["armed"] = True
        model.learn(total_timesteps=args.timesteps, callback=cbs)
    finally:
        SIGTERM_DURING_LEARNING["armed"] = False
        wall, rl_wall = time.time() - t0, time.time() - t_rl
        model.save(out / "model.zip")
        venv.save(str(out / "vecnormalize.pkl"))
    hyper = {**HYPERS[args.algo], **overrides}
    run = {
        "env": args.env,
        "algo": args.algo,
        "timesteps": int(model.num_timesteps),
        "timesteps_requested": args.timesteps,
        "stopped_by_wall_budget": bool(progress.stopped_early),
        "wall_s": round(wall, 1),  # the whole run: demonstrations, cloning and RL
        "wall_s_per_1000_steps": round(1000 * rl_wall / max(1, model.num_timesteps), 1),
        "seed": args.seed,
        "n_envs": args.n_envs,
        "hyperparameters": json.loads(json.dumps(hyper, default=str)),
        "code_hash": started_on,
        "commit": started_at,
        "observation_mode": env_kwargs["observation_mode"],
        "action_frame": args.action_frame,
        "env_kwargs": env_kwargs,
        "cloned": bc is not None,
        "behaviour_cloning": bc,
    }
    (out / "run.json").write_text(json.dumps(run, indent=2) + "\n")
    print(json.dumps(run))
    return run


if __name__ == "__main__":
    stop_on_sigterm()
    main()
    if SIGTERM_DURING_LEARNING["received"]:
        sys.exit(128 + signal.SIGTERM)
