"""mp-gym: the manipulation-primitives paradigm (Felip et al.) as a Python library.

The rooms, bottom up; each imports only from those above it (``tests/test_layers.py`` holds the
table and checks it):

- ground: :mod:`~mp_gym.errors`, :mod:`~mp_gym.paths`, :mod:`~mp_gym.seeding` (named random
  streams, ``MPGYM_PERTURB``), :mod:`~mp_gym.geometry` (the roll convention, approach
  directions), :mod:`~mp_gym.provenance`;
- abstract, free of MuJoCo: :mod:`~mp_gym.vocabulary` (primitives, events, parameters),
  :mod:`~mp_gym.asm` (abstract state machines in XML), :mod:`~mp_gym.execution` (the FSM runtime
  and traces), :mod:`~mp_gym.translation` (the translator and the factory protocol);
- physical: :mod:`~mp_gym.robot` (arm, hand, sensors, plant), :mod:`~mp_gym.world` (composition
  and reset sampling), :mod:`~mp_gym.controllers` (reactive controllers),
  :mod:`~mp_gym.faults`, :mod:`~mp_gym.perception`, :mod:`~mp_gym.recording`,
  :mod:`~mp_gym.video`;
- :mod:`~mp_gym.embodiments` (Tombatossals, Melfa: name maps and factory tables);
- :mod:`~mp_gym.session` (a robot in a world, its reset), then :mod:`~mp_gym.envs` (Gymnasium);
- on the envs: :mod:`~mp_gym.strategies` (box emptying), :mod:`~mp_gym.wrappers`,
  :mod:`~mp_gym.rollout` (:func:`run_asm`);
- front doors: :mod:`~mp_gym.experiments`, :mod:`~mp_gym.bench`, :mod:`~mp_gym.draw`,
  :mod:`~mp_gym.reference` (``docs/observations.md``), :mod:`~mp_gym.cli`.

``import mp_gym`` reads and checks ASMs and registers the envs without importing MuJoCo.
"""

# First of all, before anything imports NumPy: the CPU-chosen kernels pinned (mp_gym/numerics.py)
from mp_gym.numerics import pin as _pin_numerics

_pin_numerics()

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
