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
    snippets = _snippets()
    assert len(snippets) >= 2
    learner, planner = snippets[0], snippets[1]
    scope: dict = {}
    exec(learner, scope)
    assert "event" in scope["info"] and scope["env"].action_space.shape == (21,)
    scope = {}
    exec(planner, scope)
    assert scope["trace"].outcome in ("success", "failure")
    assert scope["trace"].steps[0].controller == "melfa.move"
