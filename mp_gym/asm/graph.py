"""Graph checks of an ASM (Sec. 3.1 allows any directed graph, loops included).

- Every state is reachable from the first, counting the default transitions the translator adds
  (timeout and hardware_failure to the first failure state), so a failure state used only as
  that safety net is fine.
- From every state a terminal state is reachable through the explicit transitions: a plan must have
  a way to end other than by timing out.
"""

from __future__ import annotations

from mp_gym.asm.model import ASM
from mp_gym.errors import ASMError


def _reachable(starts: set[str], edges: dict[str, set[str]]) -> set[str]:
    seen, todo = set(starts), list(starts)
    while todo:
        for nxt in edges.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def graph_problems(asm: ASM) -> list[ASMError]:
    forward: dict[str, set[str]] = {}
    backward: dict[str, set[str]] = {}
    for t in asm.transitions:
        forward.setdefault(t.origin, set()).add(t.destination)
        backward.setdefault(t.destination, set()).add(t.origin)
    problems = []
    if not any(s.terminal for s in asm.states):
        problems.append(
            ASMError(
                'no terminal state: add a <state type="success"/> (and one of type "failure")',
                line=asm.initial.line,
                element="statemachine",
            )
        )
        return problems
    failure = next((s.name for s in asm.states if s.type == "failure"), None)
    with_defaults = {name: set(targets) for name, targets in forward.items()}
    if failure is not None:
        for state in asm.states:
            if not state.terminal:
                with_defaults.setdefault(state.name, set()).add(failure)
    from_start = _reachable({asm.initial.name}, with_defaults)
    to_terminal = _reachable({s.name for s in asm.states if s.terminal}, backward)
    for state in asm.states:
        if state.name not in from_start:
            problems.append(
                ASMError(
                    f"state '{state.name}' is unreachable from the first state "
                    f"'{asm.initial.name}'",
                    line=state.line,
                    element="state",
                )
            )
        elif state.name not in to_terminal:
            problems.append(
                ASMError(
                    "no terminal state (success or failure) is reachable from state "
                    f"'{state.name}'",
                    line=state.line,
                    element="state",
                )
            )
    return problems
