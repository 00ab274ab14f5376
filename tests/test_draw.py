"""``mp-gym draw``: every library ASM in every output format, traces, defaults, errors."""

from __future__ import annotations

import json

import pytest

from mp_gym import draw as draw_module
from mp_gym.asm import load_asm
from mp_gym.cli import main
from mp_gym.draw import build_graph, default_edges, dot_available, draw, to_mermaid
from mp_gym.paths import library_asms

FORMATS = [".md", ".mmd", ".dot", ".svg", ".png"]
NEEDS_DOT = {".svg", ".png"}


@pytest.mark.parametrize("suffix", FORMATS)
@pytest.mark.parametrize("path", library_asms(), ids=lambda p: p.stem)
def test_every_library_asm_in_every_format(path, suffix, tmp_path):
    if suffix in NEEDS_DOT and not dot_available():
        pytest.skip("Graphviz 'dot' is not installed")
    out = tmp_path / f"{path.stem}{suffix}"
    assert main(["draw", str(path), "-o", str(out)]) == 0
    data = out.read_bytes()
    asm = load_asm(path)
    if suffix == ".png":
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        return
    text = data.decode()
    if suffix == ".svg":
        assert "<svg" in text
    if suffix == ".md":
        assert "```mermaid\nflowchart TD" in text
    for state in asm.states:  # every state is drawn, by name
        assert state.name in text


@pytest.mark.parametrize("path", library_asms(), ids=lambda p: p.stem)
def test_default_edges_are_those_the_translator_adds(path):
    from mp_gym import embodiments
    from mp_gym.translation import translate

    asm = load_asm(path)
    fsm = translate(asm, embodiments.factory("tombatossals"))
    added = {
        (name, t.destination, t.events[0].value)
        for name, state in fsm.states.items()
        for t in state.transitions
        if t.default
    }
    drawn = {(e.origin, e.destination, ev) for e in default_edges(asm) for ev in e.events}
    assert drawn == added and added  # every library ASM gets some
    mermaid = to_mermaid(build_graph(asm))
    assert mermaid.count("-.->") == len(default_edges(asm))  # dashed, one per state
    assert mermaid.count(" -->|") == len(asm.transitions)
    assert "-.->" not in to_mermaid(build_graph(asm, defaults=False))


def _trace(asm_name: str, steps: list[tuple[str, str | None, str | None, float]], outcome: str):
    return {
        "asm": asm_name,
        "embodiment": "tombatossals",
        "outcome": outcome,
        "final_state": steps[-1][2] if steps[-1][2] else steps[-1][0],
        "steps": [
            {"state": s, "event": e, "next": n, "sim_time": t, "events": [e] if e else []}
            for s, e, n, t in steps
        ],
    }


def test_trace_highlights_the_path_with_events_and_durations(tmp_path):
    path = next(p for p in library_asms() if p.stem == "pick_and_place")
    steps = [
        ("approach", "success", "pregrasp", 0.77),
        ("pregrasp", "success", "grasp", 0.65),
        ("grasp", "grasp_lost", "fail_end", 4.2),  # no grasp_stable: the second transition
    ]
    trace = tmp_path / "t.json"
    trace.write_text(json.dumps(_trace("pick_and_place", steps, "failure")))
    out = tmp_path / "t.md"
    assert main(["draw", str(path), "--trace", str(trace), "-o", str(out)]) == 0
    text = out.read_text()
    assert "#35;3 grasp_lost, 4.20 s" in text  # the visit, its event and duration
    assert "reached: failure" in text
    assert text.count("==>") == 3  # the three fired transitions, thick
    assert '==>|"grasp_lost"| s8' in text  # grasp -> fail_end, not the grasp_stable one
    assert "| 3 | grasp | grasp | grasp_lost | 4.20 |" in text  # the path table
    dot = draw(path, tmp_path / "t.dot", trace=str(trace))
    assert dot.count('penwidth="2.6"') == 3


def test_trace_of_a_real_run_and_a_timeout_default(tmp_path, capsys):
    path = next(p for p in library_asms() if p.stem == "grasp_lift")
    assert main(["run", str(path), "--embodiment", "tombatossals", "--json"]) in (0, 1)
    trace = json.loads(capsys.readouterr().out)
    text = draw(path, trace=trace)
    for step in trace["steps"]:
        assert f"{step['event']}, {step['sim_time']:.2f} s" in text
    # a timeout taken through the translator's default edge is highlighted on that edge
    timeout = _trace("grasp_lift", [("approach", "timeout", "fail_end", 10.0)], "failure")
    mermaid = draw(path, tmp_path / "x.mmd", trace=timeout)
    assert '-.->|"hardware_failure / timeout"| s5' in mermaid
    dashed_taken = [line for line in mermaid.splitlines() if line.startswith("  linkStyle")]
    assert any("#d62728" in line for line in dashed_taken)


def test_invalid_file_draws_nothing_and_reports_as_check(tmp_path, capsys):
    bad = tmp_path / "bad.xml"
    bad.write_text('<statemachine name="x">\n  <state name="a" type="mov"/>\n</statemachine>\n')
    assert main(["check", str(bad)]) == 2
    expected = capsys.readouterr().err
    out = tmp_path / "bad.svg"
    assert main(["draw", str(bad), "-o", str(out)]) == 2
    assert capsys.readouterr().err == expected
    assert f"{bad}:2: state: unknown state type 'mov'" in expected
    assert not out.exists()


def test_bad_traces_and_outputs_are_reported(tmp_path, capsys):
    path = str(library_asms()[0])
    junk = tmp_path / "junk.json"
    junk.write_text("{not json")
    assert main(["draw", path, "--trace", str(junk), "-o", str(tmp_path / "a.md")]) == 2
    assert "not JSON" in capsys.readouterr().err
    other = tmp_path / "other.json"
    other.write_text(json.dumps(_trace("someone_else", [("x", "success", "y", 1.0)], "success")))
    assert main(["draw", path, "--trace", str(other), "-o", str(tmp_path / "b.md")]) == 2
    assert "not of" in capsys.readouterr().err
    assert main(["draw", path, "-o", str(tmp_path / "c.jpg")]) == 2
    assert "unknown output format '.jpg'" in capsys.readouterr().err
    assert not any((tmp_path / n).exists() for n in ("a.md", "b.md", "c.jpg"))


def test_without_dot_svg_says_what_to_do_and_md_still_works(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(draw_module.shutil, "which", lambda _: None)
    path = str(library_asms()[0])
    assert main(["draw", path, "-o", str(tmp_path / "a.svg")]) == 2
    assert "apt-get install graphviz" in capsys.readouterr().err
    assert main(["draw", path]) == 0  # Mermaid Markdown on stdout
    assert capsys.readouterr().out.startswith("# ASM ")


def test_labels_are_escaped(tmp_path):
    xml = """<statemachine name="odd">
      <state name='say "hi" #1 |x| &lt;b&gt;' type="move">
        <path><position>0 0 0.3</position></path><movement>free</movement>
      </state>
      <state name="end" type="success"/>
      <transition origin='say "hi" #1 |x| &lt;b&gt;' destination="end"><success/></transition>
    </statemachine>"""
    mermaid = to_mermaid(build_graph(load_asm(xml)))
    assert 's0["say #quot;hi#quot; #35;1 #124;x#124; #lt;b#gt;<br/>(move)"]' in mermaid
    dot = draw_module.to_dot(build_graph(load_asm(xml)))
    assert 'label="say \\"hi\\" #1 |x| <b>\\n(move)"' in dot
    if dot_available():
        draw(load_asm(xml), tmp_path / "odd.svg")


def test_an_unvisited_state_keeps_legible_text_on_its_faded_colour(tmp_path):
    from mp_gym.recording import TYPE_COLOURS

    path = next(p for p in library_asms() if p.stem == "pick_and_place")
    steps = [("approach", "success", "pregrasp", 0.77)]
    trace = tmp_path / "t.json"
    trace.write_text(json.dumps(_trace("pick_and_place", steps, "failure")))
    dot = draw(path, tmp_path / "t.dot", trace=str(trace))
    fail = next(line for line in dot.splitlines() if 'label="fail_end' in line)
    red = TYPE_COLOURS["failure"]
    assert f'fillcolor="{red}"' not in fail and 'fontcolor="#555555"' in fail
    r, g, b = (int(_fill(fail)[i : i + 2], 16) for i in (1, 3, 5))
    assert min(r, g, b) > 150  # pale: the dark grey text stands out (not grey on red)


def _fill(line: str) -> str:
    return line.split('fillcolor="')[1][:7]


def test_a_narrow_phase_label_is_wrapped_upright_not_clipped():
    from mp_gym.recording import _span_label

    wide = _span_label("alignment", 0.3, 7)
    assert wide == {"s": "alignment", "rotation": 0, "fontsize": 7}
    narrow = _span_label("force_adaptation", 0.02, 7)
    assert narrow["rotation"] == 90 and narrow["s"].split() == ["force_", "adaptation"]
    assert narrow["fontsize"] < 7
