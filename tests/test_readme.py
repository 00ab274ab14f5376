"""The README opens with the two set-up commands; CI runs the second one."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_opens_with_two_commands_and_ci_runs_the_test_one():
    lines = (ROOT / "README.md").read_text().splitlines()
    start = lines.index("```bash")
    main_job, test_cmd = lines[start + 1], lines[start + 2]
    assert lines[start + 3] == "```"
    assert main_job.startswith("bash setup.sh && ") and test_cmd.startswith("bash setup.sh && ")
    assert test_cmd in (ROOT / ".ci" / "run").read_text().splitlines()


def _snippets():
    text = (ROOT / "README.md").read_text()
    blocks = text.split("```python\n")[1:]
    return [block.split("```", 1)[0] for block in blocks]


def test_the_learner_and_planner_snippets_run(monkeypatch):
    monkeypatch.chdir(ROOT)
    (learner,) = [s for s in _snippets() if "FlattenPrimitiveAction" in s]
    (planner,) = [s for s in _snippets() if "run_asm" in s]
    scope: dict = {}
    exec(learner, scope)
    assert "event" in scope["info"] and scope["env"].action_space.shape == (21,)
    scope = {}
    exec(planner, scope)
    assert scope["trace"].outcome in ("success", "failure")
    assert scope["trace"].steps[0].controller == "melfa.move"


def test_the_maskable_ppo_snippet_trains(monkeypatch):
    monkeypatch.chdir(ROOT)
    (snippet,) = [s for s in _snippets() if "MaskablePPO" in s]
    scope: dict = {}
    exec(snippet, scope)
    assert scope["model"].num_timesteps == 64
    mask = scope["env"].action_masks()
    assert mask.shape == (int(scope["env"].action_space.nvec.sum()),)
    assert not mask[4]  # Melfa: no slide, masked
