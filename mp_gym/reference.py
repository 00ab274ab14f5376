"""The observation reference, ``docs/observations.md``, generated from the envs themselves.

Every registered env is built with its defaults and its observation read entry by entry
(:meth:`mp_gym.envs.primitive_env.PrimitiveEnv.observation_entries`), so that the document cannot
drift from the spaces: ``tests/test_reference.py`` compares the two. Regenerate with::

    .venv/bin/python -m mp_gym.reference > docs/observations.md
"""

from __future__ import annotations

import gymnasium as gym

from mp_gym import embodiments
from mp_gym.envs import ENV_IDS
from mp_gym.wrappers import VisionProposal

#: The version history of the observations (Gymnasium's convention: a change of an observation
#: bumps the env's version).
HISTORY = ("v0: the observations below.",)

_HEAD = """# Observations

Generated from the code by `python -m mp_gym.reference` (do not edit by hand; a test compares this
file with the envs). Each env's flat observation is a `Box(-inf, inf, (n,), float64)`:

- `observation_mode="state"` (the default): every entry of the table below. **Privileged**: its
  `object.*` entries are the simulator's ground truth, which no robot senses; for referees,
  ablations and debugging, not for a policy meant to run on a robot;
- `"blind"`: the same without the `object.*` entries: what the robot senses, and what its
  perception gives where the task has it (GraspRobustness's `approach_*` estimate, PushPick's
  `approach_*` and `objects_bounds`). The learners of `baselines/train.py` see this one;
- `"depth"` (robots with a depth camera): `Dict(proprio=<the blind vector>,
  depth=Box(0, 10, (H, W), float32))`, the head camera's depth image in metres.

Frames: "world" is the cell's frame (`envs/assets/CONVENTIONS.md`: origin at the table top's
centre, z up); "tool axes" are the tool centre point's. The one-hot `last_event` names the
abstract event that ended the previous primitive (`none` after a reset).
"""


def _table(entries) -> list[str]:
    lines = ["| index | name | unit | meaning |", "|---|---|---|---|"]
    i = 0
    for e in entries:
        index = str(i) if e.size == 1 else f"{i}-{i + e.size - 1}"
        lines.append(f"| {index} | `{e.name}` | {e.unit} | {e.meaning} |")
        i += e.size
    return lines


def _env_section(env_id: str) -> list[str]:
    env = gym.make(env_id)
    u = env.unwrapped
    entries = u.observation_entries()
    blind = [e for e in entries if not e.name.startswith("object.")]
    state_n, blind_n = sum(e.size for e in entries), sum(e.size for e in blind)
    modes = "state, blind" + (", depth" if u.robot.sensors.has_depth else "")
    if u.robot.sensors.has_depth:
        shape = u.robot.sensors.depth_image().shape
        modes += f" (depth image {shape[0]} x {shape[1]})"
    env.close()
    return [
        f"## {env_id}",
        "",
        f"Modes: {modes}. Sizes: state {state_n}, blind {blind_n} "
        f"(the objects: {', '.join(u._object_names()) or 'none'}).",
        "",
        *_table(entries),
        "",
    ]


def _vision_proposal_section() -> list[str]:
    names = ", ".join(f"`{n}`" for n in VisionProposal.FEATURES)
    return [
        "## Appended by `mp_gym.wrappers.VisionProposal` (BoxEmpty learners)",
        "",
        f"{len(VisionProposal.FEATURES)} entries after the blind (or state) vector, in order: "
        f"{names}. `proposal`, `looks_empty` and `slide` are 0 / 1; `x`, `y`, `z`, `yaw` and "
        "`slide_*` are the proposed grasp (or slide) in the action's normalised units "
        "(`mp_gym/envs/spaces.py`), zeros without a proposal; `last_*` and `before_*` are the "
        "last two primitives, one-hot (`none` at the episode's start).",
        "",
    ]


def markdown() -> str:
    """The whole reference, as ``docs/observations.md`` holds it."""
    lines = [_HEAD]
    # the built-in robots' IDs: a plugin robot's entries are laid out the same way, from its spec
    for env_id in ENV_IDS:
        if gym.spec(env_id).kwargs["embodiment"] in embodiments.BUILTIN:
            lines += _env_section(env_id)
    lines += _vision_proposal_section()
    lines += ["## Version history", "", *(f"- {h}" for h in HISTORY), ""]
    return "\n".join(lines)


if __name__ == "__main__":
    print(markdown(), end="")
