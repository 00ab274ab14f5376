"""Abstract state machines: the model, the safe XML reader and writer, the schema."""

from mp_gym.asm.model import ASM, EnvItem, ParameterDecl, Position, State, Transition
from mp_gym.asm.parser import parse_asm as load_asm
from mp_gym.asm.writer import write_asm

__all__ = [
    "ASM",
    "EnvItem",
    "ParameterDecl",
    "Position",
    "State",
    "Transition",
    "load_asm",
    "write_asm",
]
