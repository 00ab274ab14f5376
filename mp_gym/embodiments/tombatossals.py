"""Tombatossals (UJI humanoid torso, paper Sec. 5): PA10-like 7-DOF arm, Barrett-like hand with
tactile fingertips, JR3-like wrist F/T, Kinect-like head depth camera.

The model is ``envs/assets/tombatossals/scene.xml``; see its README for the dimensions.
"""

from __future__ import annotations

import math
from types import MappingProxyType

import numpy as np

from mp_gym.controllers.grasp import NaiveGrasp
from mp_gym.controllers.robust_grasp import RobustGrasp
from mp_gym.embodiments.base import (
    BaseFactory,
    build_place,
    build_release,
    build_slide,
    build_transport,
    grasp_kwargs,
)
from mp_gym.errors import ParameterError, choices
from mp_gym.robot.spec import FingerSpec, RobotSpec
from mp_gym.vocabulary import Preshape, Primitive

_SPREAD_SPHERICAL = math.radians(60.0)
#: Timeout (s) of a grasp state run by the robust grasp when the state sets none: the reactive
#: grasp re-centres and retries (up to 4 times, each from the height where it began), so it gets
#: more time than the naive grasp's one attempt (``DEFAULT_TIMEOUTS``: 10 s). Its own time budget
#: (``RobustGrasp.time_budget``) is set 1 s below, so it ends before the state times out.
ROBUST_GRASP_TIMEOUT = 25.0
_HOOK = 1.3  # proximal flexion (rad) of the hook preshape: fingers bent into a hook


def _finger(name: str) -> FingerSpec:
    # touch sites 0-3: the 2 x 2 grid of the inner fingertip pad (the grasping surface, which
    # stops the finger on contact); 4-5: the pad over the tip (senses the support, does not stop)
    return FingerSpec(
        name=name,
        actuator=f"hand_act_{name}",
        joints=(f"hand_{name}_proximal", f"hand_{name}_distal"),
        touch_sensors=tuple(f"touch_{name}_{i}" for i in range(6)),
        grasp_sensors=tuple(f"touch_{name}_{i}" for i in range(4)),
    )


def _shape(spread: float, flex: float) -> dict[str, float]:
    return {
        "hand_act_spread": spread,
        "hand_act_f1": flex,
        "hand_act_f2": flex,
        "hand_act_thumb": flex,
    }


SPEC = RobotSpec(
    name="tombatossals",
    scene_xml="tombatossals/scene.xml",
    arm_joints=tuple(f"arm_joint{i}" for i in range(1, 8)),
    arm_actuators=tuple(f"arm_act{i}" for i in range(1, 8)),
    tcp_site="tcp",
    wrist_site="wrist",
    force_sensor="wrist_force",
    torque_sensor="wrist_torque",
    # the thumb last: the hand's aperture is measured from it to the other two
    fingers=(_finger("f1"), _finger("f2"), _finger("thumb")),
    hand_kind="three_finger",
    preshapes={
        Preshape.OPEN: _shape(0.0, 0.0),
        Preshape.PARALLEL: _shape(0.0, 0.0),
        Preshape.CYLINDRICAL: _shape(0.0, 0.0),
        Preshape.SPHERICAL: _shape(_SPREAD_SPHERICAL, 0.0),
        Preshape.HOOK: _shape(0.0, _HOOK),
    },
    depth_camera="head_depth",
    capabilities=frozenset({"wrist_ft", "tactile", "depth_camera", "slide", "three_finger"}),
    home_key="home",
)


# -- the factory: Table 3 of the paper ------------------------------------------------------------


class Factory(BaseFactory):
    """Tombatossals' factory (Table 3): robust grasp with F/T and tactile; the transport controller
    for move, push and transport; place and slide with F/T; release.

    Args:
        robot: the robot to execute on (``None``: translate only).
        grasp_controller: ``"robust"`` (Sec. 4.1) or ``"naive"`` (Sec. 5.1's baseline).
        grasp_retries: how often the robust grasp tries again after a miss or a finger off the
            object (``RobustGrasp.max_retries``); ``None``: the controller's own (4).
    """

    embodiment = SPEC.name
    capabilities = SPEC.capabilities
    sides = (("thumb",), ("f1", "f2"))
    requires = MappingProxyType({Primitive.SLIDE: "wrist_ft", Primitive.PLACE: "wrist_ft"})

    OPTIONS = ("grasp_controller", "grasp_retries")

    def __init__(
        self, robot=None, *, grasp_controller: str = "robust", grasp_retries: int | None = None
    ) -> None:
        super().__init__(robot)
        if grasp_controller not in ("robust", "naive"):
            raise ParameterError(choices(grasp_controller, ["robust", "naive"], "grasp controller"))
        if grasp_retries is not None and (
            isinstance(grasp_retries, bool)
            or not isinstance(grasp_retries, int | np.integer)
            or grasp_retries < 0
        ):
            raise ParameterError(
                f"grasp_retries = {grasp_retries!r}: expected a whole number >= 0, or None for "
                "the robust grasp's own"
            )
        self.grasp_controller = grasp_controller
        self.grasp_retries = None if grasp_retries is None else int(grasp_retries)

    def _build_table(self):
        transport = lambda kind: lambda s: build_transport(self.robot, s, kind)  # noqa: E731
        grasp = "robust_grasp" if self.grasp_controller == "robust" else "naive_grasp"
        return {
            Primitive.MOVE: ("transport", transport("transport")),
            # the straight, spread-free fingers make the hand a paddle
            Primitive.PUSH: (
                "transport",
                lambda s: build_transport(self.robot, s, "transport", Preshape.PARALLEL),
            ),
            Primitive.TRANSPORT: ("transport", transport("transport")),
            Primitive.PLACE: ("place", lambda s: build_place(self.robot, s)),
            Primitive.SLIDE: ("slide", lambda s: build_slide(self.robot, s)),
            # late-bound: a ``_grasp`` wrapped once the table is built (the grasp tests do) is used
            Primitive.GRASP: (grasp, lambda s: self._grasp(s)),
            Primitive.RELEASE: ("release", lambda s: build_release(self.robot, s)),
        }

    def default_timeout(self, state):
        if state.primitive is Primitive.GRASP and self.grasp_controller == "robust":
            return ROBUST_GRASP_TIMEOUT
        return super().default_timeout(state)

    def _grasp(self, state):
        kwargs = grasp_kwargs(state, Preshape.CYLINDRICAL)
        if self.grasp_controller == "naive":
            return NaiveGrasp(self.robot, **kwargs)
        timeout = state.params.get("timeout") or ROBUST_GRASP_TIMEOUT
        if self.grasp_retries is not None:
            kwargs["max_retries"] = self.grasp_retries
        return RobustGrasp(
            self.robot, detector=self.detector, time_budget=max(1.0, timeout - 1.0), **kwargs
        )
