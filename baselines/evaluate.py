"""Evaluate a trained model, a random policy and the scripted planner on the same seeds.

    python baselines/evaluate.py --model /tmp/runs/gr_hybrid [--episodes 50] [--seed 10000] \\
        [--policies trained random scripted] [--workers 2] [--results RESULTS.json]
    python baselines/evaluate.py --plot RUN_DIR [RUN_DIR ...] [--png CURVE.png]

Episode ``i`` of every policy starts from ``reset(seed=SEED + i)``, so the three see the same
object poses. The trained policy acts deterministically (``--stochastic`` samples instead) through
the same wrappers and the saved VecNormalize statistics as in training; the random policy samples
the Dict action space uniformly with the primitive drawn among the unmasked ones; the scripted
planner is :func:`planners.planner_for`. Success is the task's ``is_success`` (BoxEmpty: every
object rests in the tray within the step limit); ``mean_removed`` counts objects out of the box at
the end.

``--results`` merges the run (settings from ``run.json``, the learning curve binned from
``episodes.csv``, the evaluation) into the JSON file, replacing an entry with the same env, algo
and seed.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import os
import pickle
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import mp_gym.numerics  # noqa: F401  (first: pins the CPU-chosen kernels before NumPy loads)

import numpy as np

from mp_gym.envs.registration import env_id_argument
from mp_gym.provenance import git_state

sys.path.insert(0, str(Path(__file__).resolve().parent))

POLICIES = ("trained", "random", "scripted")
#: Also accepted by --policies: the trained policy sampling its actions.
EXTRA = ("trained_stochastic",)


# -- policies -------------------------------------------------------------------------------------


class Trained:
    """A saved model with its wrappers and observation statistics."""

    def __init__(self, model_dir: Path, stochastic: bool = False) -> None:
        from train import load_model

        self.run = json.loads((model_dir / "run.json").read_text())
        self.algo = self.run["algo"]
        self.model = load_model(self.algo, model_dir / "model.zip")
        with open(model_dir / "vecnormalize.pkl", "rb") as f:
            self.norm = pickle.load(f)
        self.norm.training = False
        self.deterministic = not stochastic

    def make_env(self, env_id: str, env_kwargs: dict):
        from train import task_env, wrap

        return wrap(task_env(env_id, **env_kwargs), self.algo)

    def reset(self, env, info) -> None:
        pass

    def act(self, env, obs, info):
        if isinstance(obs, dict):
            batch = {k: np.asarray(v)[None] for k, v in obs.items()}
        else:
            batch = np.asarray(obs)[None]
        batch = self.norm.normalize_obs(batch)
        kwargs = {}
        if self.algo == "maskable_ppo":
            kwargs["action_masks"] = env.get_wrapper_attr("action_masks")()[None]
        action, _ = self.model.predict(batch, deterministic=self.deterministic, **kwargs)
        return action[0]


class Random:
    """Uniform over the Dict action space, the primitive drawn among the unmasked ones."""

    def make_env(self, env_id: str, env_kwargs: dict):
        from train import task_env

        return task_env(env_id, **env_kwargs)

    def reset(self, env, info) -> None:
        seed = int(self.seed)
        self.rng = np.random.default_rng(seed)
        env.action_space.seed(seed)

    def act(self, env, obs, info):
        action = env.action_space.sample()
        allowed = np.flatnonzero(env.unwrapped.action_masks())
        action["primitive"] = int(self.rng.choice(allowed))
        return action


class Scripted:
    def __init__(self, env_id: str) -> None:
        from planners import planner_for

        self.planner = planner_for(env_id)

    def make_env(self, env_id: str, env_kwargs: dict):
        from train import task_env

        # the planner's actions are workspace Dict actions, whatever frame a learner uses
        setup = {k: v for k, v in env_kwargs.items() if k != "action_frame"}
        return task_env(env_id, **setup)

    def reset(self, env, info) -> None:
        self.planner.reset(env, info)

    def act(self, env, obs, info):
        return self.planner.act(env, obs, info)


def make_policy(name: str, env_id: str, model_dir: Path | None, stochastic: bool):
    if name in ("trained", "trained_stochastic"):
        if model_dir is None:
            raise ValueError("the trained policy needs --model DIR")
        return Trained(model_dir, stochastic or name == "trained_stochastic")
    if name == "random":
        return Random()
    if name == "scripted":
        return Scripted(env_id)
    raise ValueError(f"unknown policy {name!r}; valid: {', '.join(POLICIES + EXTRA)}")


# -- episodes -------------------------------------------------------------------------------------


def run_episodes(
    name: str, env_id: str, model_dir, stochastic: bool, seeds: list[int], env_kwargs: dict
) -> list:
    import torch
    from train import code_hash

    import mp_gym  # noqa: F401  (registers the envs)

    torch.set_num_threads(1)
    version = code_hash()
    policy = make_policy(name, env_id, Path(model_dir) if model_dir else None, stochastic)
    env = policy.make_env(env_id, env_kwargs)
    results = []
    for seed in seeds:
        obs, info = env.reset(seed=seed)
        policy.seed = seed
        policy.reset(env, info)
        ret, steps = 0.0, 0
        while True:
            obs, reward, terminated, truncated, info = env.step(policy.act(env, obs, info))
            ret += float(reward)
            steps += 1
            if terminated or truncated:
                break
        results.append(
            {
                "seed": seed,
                "success": bool(info["is_success"]),
                "removed": int(info["removed"]),
                "steps": steps,
                "return": ret,
                "code_hash": version,
            }
        )
    env.close()
    return results


def evaluate(
    env_id, policies, model_dir, episodes, seed, workers, stochastic, env_kwargs=None
) -> dict:
    """Each policy's episodes on seeds ``seed`` .. ``seed + episodes - 1``, all on the env
    :func:`train.task_env` makes with ``env_kwargs``."""
    seeds = list(range(seed, seed + episodes))
    jobs = []
    chunks = [seeds[i::workers] for i in range(workers) if seeds[i::workers]]
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        for name in policies:
            for chunk in chunks:
                jobs.append(
                    (
                        name,
                        pool.submit(
                            run_episodes,
                            name,
                            env_id,
                            str(model_dir or ""),
                            stochastic,
                            chunk,
                            env_kwargs or {},
                        ),
                    )
                )
        collected: dict[str, list] = {name: [] for name in policies}
        for name, job in jobs:
            collected[name].extend(job.result())
    out = {}
    for name, rows in collected.items():
        rows.sort(key=lambda r: r["seed"])
        out[name] = {
            "success_rate": round(float(np.mean([r["success"] for r in rows])), 4),
            "episodes": len(rows),
            "mean_removed": round(float(np.mean([r["removed"] for r in rows])), 3),
            "mean_steps": round(float(np.mean([r["steps"] for r in rows])), 2),
            "mean_return": round(float(np.mean([r["return"] for r in rows])), 4),
            "seeds": [seeds[0], seeds[-1]],
            "code_hash": sorted({r["code_hash"] for r in rows}),
        }
    return out


# -- the learning curve ---------------------------------------------------------------------------


def read_episodes(run_dir: Path) -> dict[str, np.ndarray]:
    with open(run_dir / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    keys = ("timesteps", "wall_s", "success", "return", "length", "removed")
    return {k: np.array([float(r[k]) for r in rows]) for k in keys}


def curve(run_dir: Path, bins: int = 10) -> list[dict]:
    """Training episodes binned by timesteps: success rate and objects removed per bin."""
    ep = read_episodes(run_dir)
    if len(ep["timesteps"]) == 0:
        return []
    edges = np.linspace(0, ep["timesteps"].max(), bins + 1)
    points = []
    for lo, hi in itertools.pairwise(edges):
        sel = (ep["timesteps"] > lo) & (ep["timesteps"] <= hi)
        if sel.any():
            points.append(
                {
                    "timesteps": int(hi),
                    "episodes": int(sel.sum()),
                    "success_rate": round(float(ep["success"][sel].mean()), 3),
                    "mean_removed": round(float(ep["removed"][sel].mean()), 3),
                }
            )
    return points


def plot(run_dirs: list[Path], png: Path, results: Path | None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def run_name(run: dict) -> str:
        return f"{run['algo']}{'+bc' if run.get('behaviour_cloning') else ''} seed {run['seed']}"

    runs = [(d, json.loads((d / "run.json").read_text())) for d in run_dirs]
    # the evaluations of these runs only (learning.json also holds other runs)
    plotted = {(r["env"], run_name(r), r["timesteps"]) for _, r in runs}
    envs = sorted({r["env"] for _, r in runs})
    known = json.loads(results.read_text())["runs"] if results and results.exists() else []
    fig, axes = plt.subplots(1, len(envs), figsize=(6 * len(envs), 4), squeeze=False)
    for ax, env_id in zip(axes[0], envs, strict=True):
        box = env_id.startswith("BoxEmpty")
        colours: dict[str, str] = {}  # a run's evaluation drawn in the colour of its curve
        for d, run in runs:
            if run["env"] != env_id:
                continue
            ep = read_episodes(d)
            if len(ep["timesteps"]) == 0:
                continue
            y = ep["removed"] if box else ep["success"]
            window = max(1, min(100, len(y) // 5))
            smooth = np.convolve(y, np.ones(window) / window, mode="valid")
            label = f"{run_name(run)} (training episodes, window {window})"
            (line,) = ax.plot(ep["timesteps"][window - 1 :], smooth, label=label)
            colours[run_name(run)] = line.get_color()
        refs = False
        for entry in known:
            if (entry["env"], run_name(entry), entry["timesteps"]) not in plotted or entry[
                "env"
            ] != env_id:
                continue
            evals = entry.get("eval", {})
            key = "mean_removed" if box else "success_rate"
            for name in ("trained", "trained_stochastic"):
                if name in evals:
                    marker = "o" if name == "trained" else "x"
                    label = f"{run_name(entry)} eval, {'mean' if marker == 'o' else 'sampled'}"
                    ax.scatter(
                        [entry["timesteps"]],
                        [evals[name][key]],
                        marker=marker,
                        label=label,
                        color=colours.get(run_name(entry)),
                    )
            for name, style in (("random", ":"), ("scripted", "--")):
                if name in evals and not refs:
                    ax.axhline(evals[name][key], ls=style, color="grey", lw=1, label=f"{name} eval")
            refs = refs or {"random", "scripted"} <= set(evals)
        ax.set_title(env_id)
        ax.set_xlabel("primitive steps")
        ax.set_ylabel("objects removed per episode" if box else "success rate")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=120)


# -- main -----------------------------------------------------------------------------------------


def merge(results: Path, entry: dict) -> None:
    data = json.loads(results.read_text()) if results.exists() else {"runs": []}

    def key(r):  # cloned from the planner, on another env setup or env count: another run
        setup = json.dumps(r.get("env_kwargs"), sort_keys=True)
        return (r["env"], r["algo"], r["seed"], bool(r.get("cloned")), setup, r.get("n_envs"))

    data["runs"] = [r for r in data["runs"] if key(r) != key(entry)]
    data["runs"].append(entry)
    data["runs"].sort(key=lambda r: (r["env"], r["algo"], r["seed"]))
    results.parent.mkdir(parents=True, exist_ok=True)
    results.write_text(json.dumps(data, indent=2) + "\n")


def main(argv=None) -> dict | None:
    from train import json_object

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--model", type=Path, help="a run directory of train.py")
    p.add_argument("--env", type=env_id_argument, help="env id (default: the model's)")
    p.add_argument("--episodes", type=int, default=50)
    p.add_argument("--seed", type=int, default=10_000, help="episode i resets with SEED + i")
    p.add_argument("--policies", nargs="+", default=list(POLICIES), choices=POLICIES + EXTRA)
    p.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    p.add_argument("--stochastic", action="store_true", help="sample the trained policy")
    p.add_argument("--results", type=Path, help="merge into this JSON (learning.json)")
    p.add_argument(
        "--extra-eval",
        type=Path,
        help="a JSON entry written by an earlier evaluate.py --results run (same env, seeds): "
        "its policies' results are added to this run's",
    )
    p.add_argument(
        "--env-kwargs",
        type=json_object,
        default=None,
        help="JSON keyword arguments of gymnasium.make for every policy (default: the trained "
        "run's, else none; observation_mode defaults to train.OBSERVATION_MODE)",
    )
    p.add_argument("--plot", type=Path, nargs="+", help="run directories to plot")
    p.add_argument("--png", type=Path, default=Path("baselines/results/learning_curve.png"))
    args = p.parse_args(argv)
    if args.plot:
        plot(args.plot, args.png, args.results)
        print(f"wrote {args.png}")
        if not args.model:
            return None
    run = json.loads((args.model / "run.json").read_text()) if args.model else {}
    env_id = args.env or run.get("env")
    if env_id is None:
        p.error("--env is needed without --model")
    policies = [n for n in args.policies if not n.startswith("trained") or args.model]
    from train import env_setup

    # a model is measured on the env it was trained on (run.json of older runs lacks the key:
    # they saw the state observation, BoxEmpty's the blind one)
    legacy = {"observation_mode": "blind" if env_id.startswith("BoxEmpty") else "state"}
    trained_on = run.get("env_kwargs", legacy) if args.model else None
    env_kwargs = env_setup(args.env_kwargs if args.env_kwargs is not None else trained_on)
    t0 = time.time()
    ev = evaluate(
        env_id,
        policies,
        args.model,
        args.episodes,
        args.seed,
        args.workers,
        args.stochastic,
        env_kwargs,
    )
    if args.extra_eval:
        for old in json.loads(args.extra_eval.read_text())["runs"]:
            if old["env"] == env_id:
                for name, result in old["eval"].items():
                    ev.setdefault(name, result)
    entry = {
        "env": env_id,
        "algo": run.get("algo", "none"),
        "timesteps": run.get("timesteps", 0),
        "wall_s": run.get("wall_s", 0.0),
        "seed": run.get("seed", 0),
        "commit": run.get("commit"),
        "observation_mode": env_kwargs["observation_mode"],
        "action_frame": env_kwargs.get("action_frame", "workspace"),
        "env_kwargs": env_kwargs,
        "cloned": bool(run.get("behaviour_cloning")),
        "eval_commit": git_state()[0],
        "n_envs": run.get("n_envs"),
        "wall_s_per_1000_steps": run.get("wall_s_per_1000_steps"),
        "stopped_by_wall_budget": run.get("stopped_by_wall_budget"),
        "hyperparameters": run.get("hyperparameters"),
        "trained_on_code_hash": run.get("code_hash"),
        "behaviour_cloning": run.get("behaviour_cloning"),
        "eval": ev,
        "eval_wall_s": round(time.time() - t0, 1),
        "eval_deterministic": not args.stochastic,
        "curve": curve(args.model) if args.model else [],
        "load_avg_1m_at_eval": round(os.getloadavg()[0], 2),
    }
    print(json.dumps({k: entry[k] for k in ("env", "algo", "timesteps", "eval")}, indent=1))
    if args.results:
        merge(args.results, entry)
    return entry


if __name__ == "__main__":
    main()
