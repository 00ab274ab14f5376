"""Wrappers for learners: the primitive action as one Box (RAPS-style, for Stable-Baselines3's
PPO and SAC) or as MultiDiscrete bins with an action mask (for sb3-contrib's MaskablePPO), the
action's pose relative to the task's perception estimate, and the vision strategy's grasp
proposal appended to a BoxEmpty observation.

Every wrapper records its constructor arguments (:class:`gymnasium.utils.RecordConstructorArgs`),
so that ``env.spec`` names it and ``gym.make(env.spec)`` and Gymnasium's ``check_env`` rebuild
the wrapped env.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from mp_gym.envs.spaces import (
    MOVEMENT_LIST,
    PRESHAPE_LIST,
    PRIMITIVE_LIST,
    box_entry,
    real_array,
    tilt_to_normalised,
    to_normalised,
    yaw_to_normalised,
)
from mp_gym.errors import ParameterError, choices
from mp_gym.geometry import env_yaw_deg
from mp_gym.perception import point_cloud
from mp_gym.seeding import stream
from mp_gym.strategies import VIEW_POSE, Outcome, Vision, grasped_by, lifted_by


class FlattenPrimitiveAction(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """The Dict primitive action as one ``Box(-1, 1, (21,), float32)``.

    Layout: 7 primitive logits | position (3) | yaw (1) | tilt (2) | 3 movement logits |
    5 preshape logits. Discrete parts are chosen by the argmax of their logits, as RAPS (Dalal et
    al. 2021) encodes its hybrid action; the continuous parts pass through.
    """

    SLICES: ClassVar[dict[str, slice]] = {
        "primitive": slice(0, 7),
        "position": slice(7, 10),
        "yaw": slice(10, 11),
        "tilt": slice(11, 13),
        "movement": slice(13, 16),
        "preshape": slice(16, 21),
    }

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.ActionWrapper.__init__(self, env)
        assert len(PRIMITIVE_LIST) == 7 and len(MOVEMENT_LIST) == 3 and len(PRESHAPE_LIST) == 5
        self.action_space = spaces.Box(-1.0, 1.0, (21,), np.float32)

    def action(self, action):
        # a ValueError naming the Box for a wrong shape, dtype (str, bool, complex) or NaN / inf
        array = real_array(action, (21,), "action", self.action_space)
        s = self.SLICES
        return {
            "primitive": int(np.argmax(array[s["primitive"]])),
            "position": array[s["position"]].astype(np.float32),
            "yaw": array[s["yaw"]].astype(np.float32),
            "tilt": array[s["tilt"]].astype(np.float32),
            "movement": int(np.argmax(array[s["movement"]])),
            "preshape": int(np.argmax(array[s["preshape"]])),
        }

    def action_masks(self) -> np.ndarray:
        return self.env.unwrapped.action_masks()


class DiscretePrimitiveAction(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """The Dict primitive action as ``MultiDiscrete([7, p, p, p, a, a, a, 3, 5])``, the action
    space sb3-contrib's ``MaskablePPO`` takes (it takes no Box, so not
    :class:`FlattenPrimitiveAction`; a masked hybrid action is sb3-contrib issue #65).

    Layout: primitive | position bins (3 axes, ``position_bins`` each) | yaw bin | tilt bins (2,
    ``angle_bins`` each) | movement | preshape. The bins are evenly spaced over the normalised
    range [-1, 1] (:mod:`mp_gym.envs.spaces`). :meth:`action_masks` is MaskablePPO's concatenated
    mask: the env's primitive mask, then all-valid for the other parts.
    """

    def __init__(self, env: gym.Env, position_bins: int = 11, angle_bins: int = 5) -> None:
        for name, bins in (("position_bins", position_bins), ("angle_bins", angle_bins)):
            if not isinstance(bins, (int, np.integer)) or bins < 2:
                raise ValueError(
                    f"{name} must be an integer >= 2 (the range's two ends), got {bins!r}"
                )
        gym.utils.RecordConstructorArgs.__init__(
            self, position_bins=position_bins, angle_bins=angle_bins
        )
        gym.ActionWrapper.__init__(self, env)
        p, a = int(position_bins), int(angle_bins)
        self._position = np.linspace(-1, 1, p).astype(np.float32)
        self._angle = np.linspace(-1, 1, a).astype(np.float32)
        self.action_space = spaces.MultiDiscrete(
            [len(PRIMITIVE_LIST), p, p, p, a, a, a, len(MOVEMENT_LIST), len(PRESHAPE_LIST)]
        )

    def action(self, action):
        a = np.asarray(action)
        if (
            a.shape != (9,)
            or not np.issubdtype(a.dtype, np.integer)
            or not self.action_space.contains(a.astype(np.int64))
        ):
            raise ValueError(
                f"action must be 9 integers within {self.action_space} "
                "(primitive, 3 position bins, yaw bin, 2 tilt bins, movement, preshape); "
                f"got {np.array2string(np.asarray(action), threshold=12)}"
            )
        return {
            "primitive": int(a[0]),
            "position": self._position[a[1:4]],
            "yaw": self._angle[a[4:5]],
            "tilt": self._angle[a[5:7]],
            "movement": int(a[7]),
            "preshape": int(a[8]),
        }

    def action_masks(self) -> np.ndarray:
        rest = int(self.action_space.nvec[1:].sum())
        return np.concatenate([self.env.unwrapped.action_masks(), np.ones(rest, dtype=bool)])


class EstimateRelativeAction(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """The Dict action's pose relative to the task's perception estimate of the approach
    (``info["approach"]`` of each reset: GraspRobustness's object, PushPick's objects' cluster),
    as RAPS and MAPLE parameterise their primitives relative to what the robot perceives rather
    than to the workspace.

    ``position`` spans ``reach`` metres per axis around where the estimated approach starts (0 is
    the estimate); ``yaw`` and ``tilt`` add to the estimate's, in the action's normalised units,
    clipped to [-1, 1]. The action space is the same Dict: a learner whose initial Gaussian is
    centred on 0 starts where perception points, not at the workspace's centre. The estimate is
    the one the observation carries (``approach_*``), read at reset and kept for the episode.

    ``carry_origin="tray"``: the primitives that move a held object (transport, place) take
    their x-y relative to the tray's centre instead (``info["tray"]``, a fixture the cell knows:
    PushPick), z still relative to the estimate's; the others keep the estimate. PushPick's tray
    lies 23-25 cm from its objects, beyond what a Gaussian of a few cm about the estimate reaches.
    """

    CARRY_ORIGINS: ClassVar[tuple[str, ...]] = ("estimate", "tray")
    #: the primitives whose position the carry origin moves
    CARRIES: ClassVar[frozenset[int]] = frozenset(
        i for i, p in enumerate(PRIMITIVE_LIST) if p.value in ("transport", "place")
    )

    def __init__(self, env: gym.Env, reach: float = 0.2, carry_origin: str = "estimate") -> None:
        gym.utils.RecordConstructorArgs.__init__(self, reach=reach, carry_origin=carry_origin)
        gym.Wrapper.__init__(self, env)
        if not (np.isfinite(reach) and reach > 0.0):
            raise ParameterError(f"EstimateRelativeAction reach = {reach!r}: expected metres > 0")
        if carry_origin not in self.CARRY_ORIGINS:
            raise ParameterError(choices(carry_origin, self.CARRY_ORIGINS, "carry origin"))
        self.reach = float(reach)
        self.carry_origin = carry_origin
        self._origin: tuple[np.ndarray, float, np.ndarray] | None = None
        self._carry: np.ndarray | None = None  # the carries' position origin (tray only)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        approach = info.get("approach")
        if approach is None:
            raise ParameterError(
                f"EstimateRelativeAction needs the task's approach estimate (info['approach']); "
                f"{self.env.spec.id if self.env.spec else self.env} gives none: use it on a "
                "GraspRobustness-* or PushPick-* env"
            )
        self._origin = (
            np.asarray(approach["position"], dtype=float),
            float(yaw_to_normalised(float(approach.get("yaw", 0.0)))),
            tilt_to_normalised(approach["direction"]),
        )
        self._carry = None
        if self.carry_origin == "tray":
            tray = info.get("tray")
            if tray is None:
                raise ParameterError(
                    "EstimateRelativeAction(carry_origin='tray') needs the tray's position "
                    f"(info['tray']); {self.env.spec.id if self.env.spec else self.env} gives "
                    "none: use it on a PushPick-* env, or carry_origin='estimate'"
                )
            self._carry = self._origin[0].copy()
            self._carry[:2] = np.asarray(tray["position"], dtype=float)[:2]
        return obs, info

    def step(self, action):
        return self.env.step(self.absolute(action))

    def _carries(self, primitive) -> bool:
        try:
            return int(np.asarray(primitive).item()) in self.CARRIES
        except (TypeError, ValueError):  # not one index: the env's own check names it
            return False

    def absolute(self, action):
        """The workspace Dict action of a relative one (what the env is stepped with)."""
        if self._origin is None:
            raise gym.error.ResetNeeded("EstimateRelativeAction: call reset() before step()")
        if not isinstance(action, Mapping):
            return action  # the env's own check names what is wrong
        position, yaw, tilt = self._origin
        space = self.action_space
        out = dict(action)
        if self._carry is not None and self._carries(action.get("primitive")):
            position = self._carry
        out["position"] = to_normalised(
            position + self.reach * box_entry(action, "position", (3,), space)
        )
        out["yaw"] = np.clip(yaw + box_entry(action, "yaw", (1,), space), -1.0, 1.0)
        out["tilt"] = np.clip(tilt + box_entry(action, "tilt", (2,), space), -1.0, 1.0)
        return out


class VisionProposal(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """BoxEmpty: the experiments' vision strategy as a perception front end for a learner.

    After every step that leaves the tool centre point at the view pose
    (:data:`mp_gym.strategies.VIEW_POSE`, within 3 cm), the head depth camera's cloud is
    segmented and one grasp proposed (:meth:`mp_gym.strategies.Vision.choose`: a top grasp over a
    segment, or a slide off a wall); the strategy remembers what it sensed of the proposal's
    outcome, as in the experiments: a grasp that did not end stable, or whose lift (a transport
    right after the grasp) did not end held, is a miss there. The proposal is appended to the
    observation (:data:`FEATURES`), in the action's normalised units, so that a policy copies
    numbers rather than converting them; the policy chooses the primitives and their
    parameters. Nothing here reads the simulator's ground truth.

    The wrapped env must have a flat observation (``observation_mode`` ``blind`` or ``state``).
    """

    #: Names of the appended entries: the flags, the proposal (zeros without one), the last two
    #: primitives one-hot (last ``none`` at the episode's start).
    FEATURES: ClassVar[tuple[str, ...]] = (
        "proposal",
        "looks_empty",
        "slide",
        "x",
        "y",
        "z",
        "yaw",
        "slide_x",
        "slide_y",
        "slide_z",
        *(f"last_{p.value}" for p in PRIMITIVE_LIST),
        "last_none",
        *(f"before_{p.value}" for p in PRIMITIVE_LIST),
        "before_none",
    )

    def __init__(self, env: gym.Env, seed: int = 0) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, seed=seed)
        gym.Wrapper.__init__(self, env)
        base = env.observation_space
        if not isinstance(base, spaces.Box) or len(base.shape) != 1:
            raise ValueError(
                f"VisionProposal needs a flat Box observation, got {base}; "
                "valid: observation_mode='blind' or 'state'"
            )
        n = base.shape[0] + len(self.FEATURES)
        self.observation_space = spaces.Box(-np.inf, np.inf, (n,), np.float64)
        self.seed = seed
        self._clear()

    def _clear(self) -> None:
        self.vision = Vision(stream(self.seed, "strategy.vision"))
        self.proposal = None  # the Approach of the last look (mp_gym.strategies.Approach)
        self.looked = False  # the last step ended with a look
        self.looks_empty = False
        self._pending = False  # the proposal's outcome not yet fed back
        self._history: tuple[str | None, str | None] = (None, None)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._clear()
        return self._observe(obs), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._after(info)
        self._history = (info["primitive"], self._history[0])
        return self._observe(obs), reward, terminated, truncated, info

    def _after(self, info: dict) -> None:
        u = self.env.unwrapped
        primitive = info["primitive"]
        self.looked = False
        if primitive == "move":
            tcp = u.robot.arm.tcp_pose()[0]
            if np.linalg.norm(tcp - np.asarray(VIEW_POSE[0])) <= 0.03:
                self.proposal = self.vision.choose(point_cloud(u.robot), u.world.box)
                self.looked, self.looks_empty = True, self.proposal is None
                self._pending = self.proposal is not None
            return
        if not self._pending:
            return
        lifted = None
        if primitive == "grasp" and not grasped_by(u, info):
            lifted = False  # its lift cannot hold (the fingers did not close stable)
        elif primitive == "transport" and self._history[0] == "grasp":
            lifted = lifted_by(info)
        elif primitive == "slide":
            self.vision.feedback(
                self.proposal, Outcome(touched=info["event"] == "success", lifted=False)
            )
            self._pending = False
        if lifted is not None:
            self.vision.feedback(self.proposal, Outcome(touched=True, lifted=lifted))
            self._pending = False

    def features(self) -> np.ndarray:
        """The appended entries (:data:`FEATURES`) now."""
        f = np.zeros(len(self.FEATURES))
        f[1] = self.looks_empty
        a = self.proposal
        if a is not None:
            f[0], f[2] = 1.0, a.mode == "slide"
            f[3:6] = to_normalised(np.asarray(a.position, dtype=float))
            f[6] = yaw_to_normalised(env_yaw_deg(a.yaw))  # the env's yaw, as env_action sends it
            if a.slide_to is not None:
                f[7:10] = to_normalised(np.array([*a.slide_to, a.position[2]], dtype=float))
        n = len(PRIMITIVE_LIST) + 1
        for k, name in enumerate(self._history):
            i = [p.value for p in PRIMITIVE_LIST].index(name) if name else n - 1
            f[10 + k * n + i] = 1.0
        return f

    def _observe(self, obs) -> np.ndarray:
        return np.concatenate([np.asarray(obs, dtype=np.float64), self.features()])
