"""mp-gym: the manipulation-primitives paradigm (Felip et al.) as a Python library.

Layers, abstract to physical: :mod:`mp_gym.vocabulary` (primitives, events), :mod:`mp_gym.asm`
(abstract state machines in XML), :mod:`mp_gym.execution` (the FSM runtime and traces),
:mod:`mp_gym.translation` (translator and factory protocol), :mod:`mp_gym.robot` (MuJoCo robot
interfaces), :mod:`mp_gym.controllers` (reactive controllers), :mod:`mp_gym.embodiments`
(Tombatossals, Melfa), :mod:`mp_gym.envs` (Gymnasium environments).
"""

from mp_gym import embodiments
from mp_gym.asm import ASM, load_asm
from mp_gym.errors import (
    ASMError,
    BindingError,
    MpGymError,
    ParameterError,
    TranslationError,
    UnknownNameError,
)
from mp_gym.rollout import run_asm
from mp_gym.vocabulary import PRIMITIVES, Event, Movement, Preshape, Primitive

__version__ = "0.1.0"

# Registers BoxEmpty-*, GraspRobustness-*, PushPick-* (string entry points: no MuJoCo import yet).
from mp_gym.envs.registration import register_envs as _register_envs

_register_envs()

__all__ = [
    "ASM",
    "PRIMITIVES",
    "ASMError",
    "BindingError",
    "Event",
    "Movement",
    "MpGymError",
    "ParameterError",
    "Preshape",
    "Primitive",
    "TranslationError",
    "UnknownNameError",
    "embodiments",
    "load_asm",
    "run_asm",
]
