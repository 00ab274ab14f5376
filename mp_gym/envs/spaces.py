"""The primitive action space: one abstract primitive with its parameters, as a gymnasium Dict.

=============  ==========================  ==================================================
key            space                       meaning
=============  ==========================  ==================================================
primitive      Discrete(7)                 move, transport, place, push, slide, grasp, release
position       Box(-1, 1, (3,), float32)   target of the tool centre point, normalised to the
                                           workspace (x, y, z) = WORKSPACE_LOW .. WORKSPACE_HIGH
yaw            Box(-1, 1, (1,), float32)   hand rotation about the approach axis, -90 .. 90 deg
tilt           Box(-1, 1, (2,), float32)   approach direction: the top-down approach turned
                                           about world x then y, -30 .. 30 deg each
movement       Discrete(3)                 free, guarded, constrained
preshape       Discrete(5)                 open, parallel, cylindrical, spherical, hook
=============  ==========================  ==================================================

Which keys a primitive reads follows from its declaration in :data:`mp_gym.vocabulary.PRIMITIVES`:
``position`` is the path of move / transport / place / push / slide, ``movement`` their motion type,
``tilt`` their approach direction,
``preshape`` the hand shape of move and grasp; the rest is ignored for that primitive. Omitted keys
take their zero (the first choice, the centre of the range).

``yaw`` turns the hand about its approach axis: for a top-down hand, clockwise seen from above
(:func:`mp_gym.geometry.env_yaw_deg` converts a planner's counter-clockwise roll).

Bad actions never reach MuJoCo. Out-of-range values are clipped: a Box entry to [-1, 1], a
discrete index to [0, n - 1]. A ValueError that names the expected space is raised for a non-finite
value (NaN, inf), a wrong shape, a non-real dtype (bool, complex, str, object, datetime), a
discrete value that is not a whole number (2.0 is read as 2; 2.5 is an error), an unknown key or
an action that is not a mapping.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from gymnasium import spaces

from mp_gym.asm.model import Position, State
from mp_gym.geometry import tilted_approach
from mp_gym.vocabulary import PRIMITIVES, Kind, Movement, Preshape, Primitive

PRIMITIVE_LIST = tuple(Primitive)
MOVEMENT_LIST = tuple(Movement)
PRESHAPE_LIST = tuple(Preshape)
#: The table workspace (world frame, metres) the normalised position spans.
WORKSPACE_LOW = np.array([-0.25, -0.20, 0.0])
WORKSPACE_HIGH = np.array([0.25, 0.20, 0.35])
MAX_YAW_DEG = 90.0
MAX_TILT_DEG = 30.0


def primitive_action_space() -> spaces.Dict:
    return spaces.Dict(
        {
            "primitive": spaces.Discrete(len(PRIMITIVE_LIST)),
            "position": spaces.Box(-1.0, 1.0, (3,), np.float32),
            "yaw": spaces.Box(-1.0, 1.0, (1,), np.float32),
            "tilt": spaces.Box(-1.0, 1.0, (2,), np.float32),
            "movement": spaces.Discrete(len(MOVEMENT_LIST)),
            "preshape": spaces.Discrete(len(PRESHAPE_LIST)),
        }
    )


def to_world(position: np.ndarray) -> np.ndarray:
    """Normalised [-1, 1]^3 -> world coordinates of the workspace."""
    return WORKSPACE_LOW + (np.clip(position, -1.0, 1.0) + 1.0) * 0.5 * (
        WORKSPACE_HIGH - WORKSPACE_LOW
    )


def to_normalised(world: np.ndarray) -> np.ndarray:
    """World coordinates -> normalised [-1, 1]^3 (the inverse of :func:`to_world`)."""
    return (
        2.0 * (np.asarray(world) - WORKSPACE_LOW) / (WORKSPACE_HIGH - WORKSPACE_LOW) - 1.0
    ).astype(np.float32)


def yaw_to_normalised(yaw_deg: float) -> float:
    """The env's yaw (deg) -> the action's normalised yaw, clipped to [-1, 1] (the inverse of
    :func:`decode_action`'s scaling)."""
    return np.clip(yaw_deg / MAX_YAW_DEG, -1.0, 1.0)


def tilt_to_normalised(direction) -> np.ndarray:
    """A unit approach direction -> the action's normalised (tilt_x, tilt_y) whose
    :func:`~mp_gym.geometry.tilted_approach` it is (the inverse: d = (-cos ax sin ay, sin ax,
    -cos ax cos ay)), clipped to [-1, 1]."""
    d = np.asarray(direction, dtype=float)
    ax = np.degrees(np.arcsin(np.clip(d[1], -1.0, 1.0)))
    ay = np.degrees(np.arctan2(-d[0], -d[2]))
    return np.clip(np.array([ax, ay]) / MAX_TILT_DEG, -1.0, 1.0)


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 120 else text[:117] + "..."


def real_array(value, shape: tuple, what: str, space) -> np.ndarray:
    """``value`` as a float64 array of ``shape`` with finite entries; a ValueError naming
    ``space`` for anything else (wrong shape, NaN / inf, bool / complex / str / object dtype)."""
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):  # e.g. a ragged list
        array = np.asarray(None)
    if array.dtype.kind not in "iuf":
        raise ValueError(
            f"{what} = {_short(value)}: expected {shape} real numbers, got dtype "
            f"{array.dtype}; the action space is {space}"
        )
    if array.shape != shape:
        raise ValueError(
            f"{what} = {_short(value)}: expected shape {shape}, got {array.shape}; "
            f"the action space is {space}"
        )
    array = array.astype(np.float64)
    if not np.isfinite(array).all():
        raise ValueError(
            f"{what} = {_short(value)}: expected finite numbers (no NaN or inf); "
            f"the action space is {space}"
        )
    return array


def _discrete(action: Mapping, key: str, n: int, space) -> int:
    value = action.get(key, 0)
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):
        array = np.asarray(None)
    ok = array.size == 1 and array.dtype.kind in "iuf"
    if ok:
        number = array.reshape(()).item()
        ok = math.isfinite(number) and float(number).is_integer()
    if not ok:
        raise ValueError(
            f"action[{key!r}] = {_short(value)}: expected an integer in [0, {n - 1}]; "
            f"the action space is {space}"
        )
    return min(max(int(number), 0), n - 1)


def box_entry(action: Mapping, key: str, shape: tuple, space) -> np.ndarray:
    """``action[key]`` (its zero where omitted) checked by :func:`real_array`, clipped to
    [-1, 1]."""
    value = action.get(key, np.zeros(shape, np.float32))
    return np.clip(real_array(value, shape, f"action[{key!r}]", space), -1.0, 1.0)


def _box_values(action: Mapping, key: str, n: int, space) -> list[float]:
    """:func:`box_entry` as floats: ``action[key]`` checked by :func:`real_array` and clipped to
    [-1, 1] (0.0 where omitted), without the array calls every step would pay for."""
    if key not in action:
        return [0.0] * n
    values = real_array(action[key], (n,), f"action[{key!r}]", space).tolist()
    return [min(max(v, -1.0), 1.0) for v in values]


#: :func:`to_world`'s terms as floats (the same sums in the same order, element by element).
_LOW = tuple(WORKSPACE_LOW.tolist())
_SPAN = tuple((WORKSPACE_HIGH - WORKSPACE_LOW).tolist())


def decode_action(action, space: spaces.Dict) -> tuple[Primitive, dict]:
    """The primitive and its typed parameters (as in an ASM state) from a Dict action."""
    if not isinstance(action, Mapping):
        raise ValueError(
            f"action {action!r}: expected a dict; the action space is {space} "
            "(wrap the env in mp_gym.wrappers.FlattenPrimitiveAction for a Box)"
        )
    unknown = [key for key in action if key not in space.spaces]
    if unknown:
        raise ValueError(
            f"action keys {sorted(map(repr, unknown))} unknown; valid: {sorted(space.spaces)}; "
            f"the action space is {space}"
        )
    primitive = PRIMITIVE_LIST[_discrete(action, "primitive", len(PRIMITIVE_LIST), space)]
    # to_world(box_entry(...)) on floats: bitwise the same (no sum of more than two terms)
    position = tuple(
        low + (v + 1.0) * 0.5 * span
        for low, v, span in zip(_LOW, _box_values(action, "position", 3, space), _SPAN, strict=True)
    )
    yaw = _box_values(action, "yaw", 1, space)[0] * MAX_YAW_DEG
    tilt_x, tilt_y = (v * MAX_TILT_DEG for v in _box_values(action, "tilt", 2, space))
    movement = MOVEMENT_LIST[_discrete(action, "movement", len(MOVEMENT_LIST), space)]
    preshape = PRESHAPE_LIST[_discrete(action, "preshape", len(PRESHAPE_LIST), space)]
    params: dict = {}
    for spec in PRIMITIVES[primitive].params:
        if spec.kind is Kind.PATH:
            params[spec.name] = (Position(xyz=position),)
        elif spec.kind is Kind.MOVEMENT:
            params[spec.name] = movement
        elif spec.kind is Kind.PRESHAPE:
            params[spec.name] = preshape
        elif spec.name == "yaw":
            params[spec.name] = yaw
        elif spec.name == "approach" and (tilt_x != 0.0 or tilt_y != 0.0):
            params[spec.name] = tilted_approach(tilt_x, tilt_y)
    return primitive, params


def action_state(primitive: Primitive, params: dict) -> State:
    return State("action", primitive.value, params)
