"""Draw an ASM as a graph (the paper's Fig. 1): ``mp-gym draw FILE.xml [--trace T.json] -o OUT``.

States are drawn by primitive type (a colour and a shape per type), terminal states as double
outlines (success green, failure red), the first state marked by an entry arrow. Transitions are
labelled with their events (``a + b``: all must hold). The translator's default ``timeout`` and
``hardware_failure`` transitions (to the first failure state, where a state lists none, Sec. 3.1)
are drawn dashed, one edge per state labelled with the defaults it gets.

With a trace (the JSON of ``mp-gym run --json``) the path taken is highlighted: visited states
and fired transitions thick and red, each visit numbered with the event that ended it and its
simulated duration.

Outputs: ``.svg`` / ``.png`` through Graphviz ``dot`` (``apt-get install graphviz``), ``.dot``
(the Graphviz source), ``.md`` / ``.mmd`` (Mermaid, which GitHub renders; needs nothing).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from mp_gym.asm.model import ASM
from mp_gym.errors import MpGymError
from mp_gym.recording import TYPE_COLOURS
from mp_gym.vocabulary import Event

#: Graphviz and Mermaid shape per state type (Mermaid: opening and closing brackets).
SHAPES = {
    "move": ("box", "[", "]"),
    "transport": ("parallelogram", "[/", "/]"),
    "place": ("invtrapezium", "[\\", "/]"),
    "push": ("cds", ">", "]"),
    "slide": ("hexagon", "{{", "}}"),
    "grasp": ("ellipse", "([", "])"),
    "release": ("octagon", "[[", "]]"),
    "success": ("doublecircle", "(((", ")))"),
    "failure": ("doubleoctagon", "(((", ")))"),
}
HIGHLIGHT = "#d62728"
DEFAULT_EVENTS = (Event.HARDWARE_FAILURE, Event.TIMEOUT)  # the translator's order
FORMATS = (".svg", ".png", ".pdf", ".dot", ".md", ".mmd")


@dataclass
class Edge:
    origin: str
    destination: str
    label: str
    default: bool = False  # added by the translator
    events: tuple[str, ...] = ()
    taken: int = 0  # times fired in the trace


@dataclass
class Visit:
    index: int  # 1-based position in the trace
    event: str | None
    duration: float
    detail: str = ""


@dataclass
class Graph:
    """The drawing's content, format-independent."""

    asm: ASM
    edges: list[Edge]
    visits: dict[str, list[Visit]] = field(default_factory=dict)
    final: str | None = None
    outcome: str | None = None


def default_edges(asm: ASM) -> list[Edge]:
    """The translator's defaults (:func:`mp_gym.translation.translate`, rule 2): for every
    primitive state, ``hardware_failure`` and ``timeout`` to the first failure state unless
    the state lists that event in one of its transitions."""
    failure = next((s.name for s in asm.states if s.type == "failure"), None)
    if failure is None:
        return []
    edges = []
    for state in asm.states:
        if state.terminal:
            continue
        listed = {e for t in asm.transitions_from(state.name) for e in t.events}
        events = tuple(e.value for e in DEFAULT_EVENTS if e not in listed)
        if events:
            edges.append(Edge(state.name, failure, " / ".join(events), True, events))
    return edges


def build_graph(asm: ASM, trace: dict | None = None, *, defaults: bool = True) -> Graph:
    edges = [
        Edge(t.origin, t.destination, " + ".join(e.value for e in t.events), False,
             tuple(e.value for e in t.events))
        for t in asm.transitions
    ]  # fmt: skip
    if defaults:
        edges += default_edges(asm)
    graph = Graph(asm, edges)
    if trace is not None:
        _apply_trace(graph, trace)
    return graph


def load_trace(path: str | os.PathLike) -> dict:
    """A trace written by ``mp-gym run --json`` (an :class:`MpGymError` if it is not one)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise MpGymError(f"{path}: cannot read the trace: {exc}") from None
    try:
        trace = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MpGymError(f"{path}: not JSON (expected mp-gym run --json output): {exc}") from None
    if not isinstance(trace, dict) or not isinstance(trace.get("steps"), list):
        raise MpGymError(f"{path}: not a trace of mp-gym run --json (no 'steps' list)")
    for i, step in enumerate(trace["steps"]):
        if not isinstance(step, dict) or not isinstance(step.get("state"), str):
            raise MpGymError(f"{path}: step {i + 1} of the trace has no 'state'")
    return trace


def _apply_trace(graph: Graph, trace: dict) -> None:
    asm = graph.asm
    names = {s.name for s in asm.states}
    if trace.get("outcome") == "error":
        error = trace.get("error") or {}
        raise MpGymError(
            f"the trace is of a run that never started ({error.get('kind', '?')} error: "
            f"{error.get('message', '')}): nothing to highlight"
        )
    if trace.get("asm") not in (None, asm.name):
        raise MpGymError(f"the trace is of ASM '{trace['asm']}', not of '{asm.name}'")
    for i, step in enumerate(trace["steps"], 1):
        state, nxt, event = step["state"], step.get("next"), step.get("event")
        for name in (state, nxt):
            if name is not None and name not in names:
                raise MpGymError(f"trace step {i}: state '{name}' is not in ASM '{asm.name}'")
        try:
            duration = float(step.get("sim_time") or 0.0)
        except (TypeError, ValueError):
            raise MpGymError(f"trace step {i}: sim_time is not a number") from None
        graph.visits.setdefault(state, []).append(
            Visit(i, event, duration, str(step.get("detail") or ""))
        )
        if nxt is not None:
            edge = _fired_edge(graph.edges, state, nxt, event, step.get("events") or [])
            if edge is not None:
                edge.taken += 1
    graph.final = trace.get("final_state")
    graph.outcome = trace.get("outcome")


def _fired_edge(edges, origin, destination, event, held) -> Edge | None:
    """The transition that fired: the first (document order, explicit before default) from
    ``origin`` to ``destination`` whose first event is ``event`` and whose events all held."""
    candidates = [
        e
        for e in edges
        if e.origin == origin
        and e.destination == destination
        and (event in e.events if e.default else e.events[:1] == (event,))
    ]
    for edge in candidates:
        if edge.default or all(ev in held for ev in edge.events):
            return edge
    return candidates[0] if candidates else None


def _visit_lines(visits: list[Visit], limit: int = 4) -> list[str]:
    lines = []
    for v in visits[:limit]:
        what = v.event or "no transition"
        lines.append(f"#{v.index} {what}, {v.duration:.2f} s")
    if len(visits) > limit:
        total = sum(v.duration for v in visits)
        lines.append(f"... {len(visits)} visits, {total:.2f} s")
    return lines


def _node_lines(graph: Graph, name: str) -> list[str]:
    state = graph.asm.state(name)
    lines = [name, f"({state.type})"] if state.type != name else [name]
    lines += _visit_lines(graph.visits.get(name, []))
    if graph.final == name and graph.outcome:
        lines.append(f"reached: {graph.outcome}")
    return lines


def _is_highlighted(graph: Graph, name: str) -> bool:
    return name in graph.visits or graph.final == name


# -- Graphviz --------------------------------------------------------------------------------------


def _dot_quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(graph: Graph) -> str:
    """The Graphviz source of the drawing."""
    asm = graph.asm
    ids = {s.name: f"s{i}" for i, s in enumerate(asm.states)}
    out = [
        f"digraph {_dot_quote(asm.name)} {{",
        "  rankdir=TB; nodesep=0.35; ranksep=0.45;",
        f"  label={_dot_quote(_caption(graph))}; labelloc=t; fontname=Helvetica; fontsize=14;",
        '  node [fontname=Helvetica, fontsize=11, style=filled, penwidth=1.2, color="#444444"];',
        '  edge [fontname=Helvetica, fontsize=9, color="#444444"];',
        '  init [shape=point, width=0.12, color=black, label=""];',
    ]
    for state in asm.states:
        shape = SHAPES[state.type][0]
        attrs = {
            "label": "\n".join(_node_lines(graph, state.name)),
            "shape": shape,
            "fillcolor": TYPE_COLOURS[state.type],
        }
        if _is_highlighted(graph, state.name):
            attrs.update(color=HIGHLIGHT, penwidth="3")
        elif graph.visits:  # not visited: the type's colour faded, dark text still legible
            attrs.update(fillcolor=_faded(TYPE_COLOURS[state.type]), fontcolor="#555555")
            attrs.update(color="#999999")
        out.append(f"  {ids[state.name]} [{_dot_attrs(attrs)}];")
    out.append(f"  init -> {ids[asm.initial.name]};")
    for edge in graph.edges:
        attrs = {"label": edge.label + (f" (x{edge.taken})" if edge.taken > 1 else "")}
        if edge.default:
            attrs.update(style="dashed", color="#888888", fontcolor="#888888", constraint="false")
        if edge.taken:
            attrs.update(color=HIGHLIGHT, fontcolor=HIGHLIGHT, penwidth="2.6")
        out.append(f"  {ids[edge.origin]} -> {ids[edge.destination]} [{_dot_attrs(attrs)}];")
    out.append(_dot_legend(asm))
    out.append("}")
    return "\n".join(out) + "\n"


def _faded(colour: str, keep: float = 0.35) -> str:
    """``colour`` (``#rrggbb``) mixed with white, ``keep`` of it left."""
    rgb = [int(colour[i : i + 2], 16) for i in (1, 3, 5)]
    return "#" + "".join(f"{round(255 - keep * (255 - c)):02x}" for c in rgb)


def _dot_attrs(attrs: dict[str, str]) -> str:
    return ", ".join(f"{k}={_dot_quote(str(v))}" for k, v in attrs.items())


def _dot_legend(asm: ASM) -> str:
    used = list(dict.fromkeys(s.type for s in asm.states))
    rows = "".join(
        f'<TR><TD BGCOLOR="{TYPE_COLOURS[t]}">{t}</TD><TD>{SHAPES[t][0]}</TD></TR>' for t in used
    )
    note = '<TR><TD COLSPAN="2">a + b: all events hold<BR/>dashed: default (translator)</TD></TR>'
    return (
        '  subgraph cluster_legend { label=""; style=invis;\n'
        '    legend [shape=plaintext, style="", fontsize=9, label=<<TABLE BORDER="0" '
        f'CELLBORDER="1" CELLSPACING="0" CELLPADDING="3">{rows}{note}</TABLE>>]; }}'
    )


def _caption(graph: Graph) -> str:
    caption = f"ASM '{graph.asm.name}'"
    if graph.visits:
        total = sum(v.duration for vs in graph.visits.values() for v in vs)
        steps = sum(len(vs) for vs in graph.visits.values())
        caption += f": {graph.outcome} after {steps} states, {total:.2f} s simulated"
    return caption


def dot_available() -> bool:
    return shutil.which("dot") is not None


def render_dot(source: str, fmt: str, out: Path) -> None:
    dot = shutil.which("dot")
    if dot is None:
        raise MpGymError(
            f"{out}: Graphviz 'dot' is not installed (apt-get install graphviz); "
            "write .md (Mermaid) or .dot instead"
        )
    try:
        done = subprocess.run(
            [dot, f"-T{fmt}", "-o", str(out)],
            input=source.encode(),
            capture_output=True,
            timeout=60,
            check=False,
        )
    except subprocess.TimeoutExpired:
        raise MpGymError(f"{out}: Graphviz 'dot' took longer than 60 s") from None
    if done.returncode != 0:
        raise MpGymError(f"{out}: Graphviz 'dot' failed: {done.stderr.decode(errors='replace')}")


# -- Mermaid ---------------------------------------------------------------------------------------


def _mermaid_text(text: str) -> str:
    return (
        text.replace("#", "#35;")
        .replace('"', "#quot;")
        .replace("<", "#lt;")
        .replace(">", "#gt;")
        .replace("|", "#124;")
        .replace("\n", "<br/>")
    )


def to_mermaid(graph: Graph) -> str:
    """The Mermaid ``flowchart`` of the drawing (without the Markdown fence)."""
    asm = graph.asm
    ids = {s.name: f"s{i}" for i, s in enumerate(asm.states)}
    out = ["flowchart TD", '  init(("start")) --> ' + ids[asm.initial.name]]
    for state in asm.states:
        _, open_, close = SHAPES[state.type]
        label = _mermaid_text("\n".join(_node_lines(graph, state.name)))
        out.append(f'  {ids[state.name]}{open_}"{label}"{close}')
    highlighted, dashed = [], []
    for k, edge in enumerate(graph.edges, start=1):  # link 0 is the entry arrow
        label = _mermaid_text(edge.label + (f" (x{edge.taken})" if edge.taken > 1 else ""))
        arrow = "-.->" if edge.default else ("==>" if edge.taken else "-->")
        out.append(f'  {ids[edge.origin]} {arrow}|"{label}"| {ids[edge.destination]}')
        (highlighted if edge.taken else dashed if edge.default else []).append(str(k))
    for kind in dict.fromkeys(s.type for s in asm.states):
        extra = ",stroke-width:3px" if kind in ("success", "failure") else ""
        out.append(f"  classDef {kind} fill:{TYPE_COLOURS[kind]},stroke:#444444{extra}")
        members = ",".join(ids[s.name] for s in asm.states if s.type == kind)
        out.append(f"  class {members} {kind}")
    out.append("  style init fill:#000000,stroke:#000000,color:#ffffff")
    for state in asm.states:
        if _is_highlighted(graph, state.name):
            out.append(f"  style {ids[state.name]} stroke:{HIGHLIGHT},stroke-width:4px")
    if dashed:
        out.append(f"  linkStyle {','.join(dashed)} stroke:#888888,color:#888888")
    if highlighted:
        out.append(f"  linkStyle {','.join(highlighted)} stroke:{HIGHLIGHT},stroke-width:3px")
    return "\n".join(out) + "\n"


def to_markdown(graph: Graph) -> str:
    """A Markdown page: the Mermaid chart, a legend and, with a trace, the path as a table."""
    asm = graph.asm
    lines = [f"# {_caption(graph)}", "", "```mermaid", to_mermaid(graph).rstrip(), "```", ""]
    used = list(dict.fromkeys(s.type for s in asm.states))
    lines.append(
        "Shapes by state type: "
        + ", ".join(f"{t} `{SHAPES[t][1]} {SHAPES[t][2]}`" for t in used)
        + ". `a + b`: all events must hold; dashed: the translator's default transitions "
        "(timeout / hardware_failure to the first failure state)."
    )
    if graph.visits:
        steps = sorted(
            ((v.index, name, v) for name, vs in graph.visits.items() for v in vs),
            key=lambda x: x[0],
        )
        lines += [
            "",
            "| # | state | type | event | duration (s) | detail |",
            "|---|---|---|---|---|---|",
        ]
        for index, name, v in steps:
            cells = [str(index), name, asm.state(name).type, v.event or "-", f"{v.duration:.2f}",
                     v.detail]  # fmt: skip
            lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        lines += ["", f"Outcome: **{graph.outcome}**, final state `{graph.final}`."]
    return "\n".join(lines) + "\n"


# -- entry point -----------------------------------------------------------------------------------


def draw(
    asm: ASM | str | os.PathLike,
    out: str | os.PathLike | None = None,
    *,
    trace: dict | str | os.PathLike | None = None,
    defaults: bool = True,
) -> str:
    """Draw ``asm`` (an ASM or a file, loaded and checked as ``mp-gym check`` does) into ``out``,
    whose suffix picks the format (:data:`FORMATS`); with no ``out``, return the Markdown.
    Returns the text written (for svg/png/pdf, the Graphviz source)."""
    if not isinstance(asm, ASM):
        from mp_gym.asm import load_asm

        asm = load_asm(asm)
    if trace is not None and not isinstance(trace, dict):
        trace = load_trace(trace)
    graph = build_graph(asm, trace, defaults=defaults)
    if out is None:
        return to_markdown(graph)
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise MpGymError(
            f"{out}: unknown output format '{suffix or '(none)'}'; valid: {', '.join(FORMATS)}"
        )
    if suffix in (".md", ".mmd"):
        text = to_markdown(graph) if suffix == ".md" else to_mermaid(graph)
        out.write_text(text, encoding="utf-8")
        return text
    source = to_dot(graph)
    if suffix == ".dot":
        out.write_text(source, encoding="utf-8")
    else:
        render_dot(source, suffix[1:], out)
    return source
