"""The name map that configures the one MuJoCo robot implementation for a concrete robot.

Every fact about a robot's model lives in its MJCF; this map only says which names to read.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from mp_gym.paths import asset_path
from mp_gym.vocabulary import Preshape

#: Seconds per control tick: the Cartesian controllers run at this period over the joint servos,
#: which MuJoCo runs at every physics step. The one default for robots, sessions and envs.
CONTROL_PERIOD = 0.04


@dataclass(frozen=True)
class FingerSpec:
    """One finger (or jaw) of a hand.

    Attributes:
        name: finger name (``f1``, ``f2``, ``thumb``; ``left``, ``right``).
        actuator: name of the actuator that closes it (two jaws may share one).
        joints: names of its joints, proximal first.
        touch_sensors: names of its ``touch`` sensors (pad grid), used for contact and centroid.
        grasp_sensors: the subset of ``touch_sensors`` on its grasping (inner) surface, the ones
            that stop the finger while the hand closes; empty: all of ``touch_sensors``. A pad
            over the fingertip's end then still senses (``finger_forces``, tactile) without
            freezing a finger that rests on the support.
    """

    name: str
    actuator: str
    joints: tuple[str, ...]
    touch_sensors: tuple[str, ...]
    grasp_sensors: tuple[str, ...] = ()


@dataclass(frozen=True)
class RobotSpec:
    """Names and a few controller settings of one robot model.

    Attributes:
        name: embodiment name (``tombatossals``, ``melfa``).
        scene_xml: path of ``scene.xml``: relative to mp-gym's ``envs/assets`` (the built-in
            robots) or absolute (a plugin's own MJCF folder).
        arm_joints / arm_actuators: the arm's hinge joints and their position servos, base first.
        tcp_site / wrist_site: tool centre point and F/T frame.
        force_sensor / torque_sensor: wrist F/T sensor names, ``None`` where absent.
        fingers: the hand's fingers.
        hand_kind: ``"three_finger"`` (stop-on-contact per finger) or ``"parallel_jaw"``
            (one servo whose target lies past the closed stop so the grip force saturates).
        preshapes: abstract preshape -> hand actuator targets (actuator name -> value); an
            alias (``pinch``) was resolved to its preshape by the vocabulary before it gets here.
        depth_camera: name of the depth camera, ``None`` where absent.
        capabilities: what the factories may rely on (``wrist_ft``, ``tactile``, ``depth_camera``,
            ``slide``, ...).
        home_key: keyframe restored on reset.
    """

    name: str
    scene_xml: str
    arm_joints: tuple[str, ...]
    arm_actuators: tuple[str, ...]
    tcp_site: str
    wrist_site: str
    force_sensor: str | None
    torque_sensor: str | None
    fingers: tuple[FingerSpec, ...]
    hand_kind: str
    preshapes: dict[Preshape, dict[str, float]] = field(default_factory=dict)
    depth_camera: str | None = None
    capabilities: frozenset[str] = frozenset()
    home_key: str = "home"

    def scene_path(self) -> Path:
        """The robot's ``scene.xml``: ``scene_xml`` under mp-gym's ``envs/assets`` or absolute."""
        return asset_path(self.scene_xml)
