"""Seeds and random streams: one named stream per random consumer, and ``MPGYM_PERTURB``.

Every random consumer of a run draws from a stream of its own, derived from the run's seed and
the consumer's name (:func:`stream`), so that drawing from one (a test reading a sensor from
outside, a fault injector) never shifts what another draws (the next reset's task sampling).
The names in use:

==================  ==============================================================  =========
name                consumer                                                        perturbed
==================  ==============================================================  =========
(the env's own)     task sampling at reset: Gymnasium's ``env.np_random``           no
``approach``        the approach-error draw of the grasp-robustness task            no
``robot``           the robot's own generator (``run_asm`` spawns its faults here)  no
``faults``          which faults an episode gets (joint, actuator)                  no
``noise.ft``        wrist force/torque noise                                        yes
``noise.tactile``   fingertip touch noise                                           yes
``noise.depth``     depth camera noise                                              yes
``noise.faults``    a fault's per-reading draws (dropouts, extra noise)             yes
``perturb.pose``    the ``MPGYM_PERTURB`` jitter of the free objects at reset       yes
``strategy.*``      a box-emptying strategy's choices                               no
==================  ==============================================================  =========

A stream is ``SeedSequence(entropy, spawn_key=(*parent_spawn_key, crc32(name)))`` over the run's
seed sequence: stable across processes and machines (``zlib.crc32``, never ``hash()``), and
independent of how much any other stream has drawn.

``MPGYM_PERTURB=N`` (a non-negative integer) moves every run onto a nearby trajectory, as another
CPU's rounding would: at every world reset the free objects are jittered by about
:data:`POSE_JITTER` (uniform in x and y, z kept so that nothing starts penetrating, a yaw of at
most :data:`YAW_JITTER`), and every *perturbed* stream (the ``noise.*`` and ``perturb.*`` names)
is reseeded from the run's seed mixed with N. The task itself (object poses, approach errors,
faults, a strategy's choices) stays that of the seed. Unset or empty: no jitter and the seed's
own streams, one deterministic run per seed.

No MuJoCo here: the module is used by the robot, the session and the envs alike.
"""

from __future__ import annotations

import os
import zlib

import numpy as np

from mp_gym.errors import MpGymError

#: The environment variable that selects a perturbation.
ENV_VAR = "MPGYM_PERTURB"
#: Name prefixes of the streams that ``MPGYM_PERTURB`` reseeds.
PERTURBED_PREFIXES = ("noise.", "perturb.")
#: Half-width (m) of the uniform x / y jitter of a free object's initial pose.
POSE_JITTER = 1e-4
#: Half-width (rad) of the uniform yaw jitter of a free object's initial pose.
YAW_JITTER = 1e-3
#: Mixed into the entropy of a perturbed stream (before N), so that N never equals a plain seed.
_PERTURB_TAG = zlib.crc32(ENV_VAR.encode("ascii"))

Seed = int | np.random.SeedSequence | np.random.Generator | None


class PerturbationError(MpGymError, ValueError):
    """``MPGYM_PERTURB`` holds something other than a non-negative integer."""


def perturbation() -> int | None:
    """The perturbation N from ``MPGYM_PERTURB``; None when it is unset or empty.

    Raises:
        PerturbationError: the variable holds anything but a non-negative decimal integer.
    """
    raw = os.environ.get(ENV_VAR)
    if raw is None or not raw.strip():
        return None
    text = raw.strip()
    if not (text.isascii() and text.isdigit()):
        raise PerturbationError(
            f"{ENV_VAR}={raw!r}: must be a non-negative integer (e.g. {ENV_VAR}=7), "
            "or unset / empty for no perturbation"
        )
    return int(text)


def seed_sequence(seed: Seed) -> np.random.SeedSequence:
    """The seed sequence a stream derives from.

    ``seed``: a non-negative int, a ``SeedSequence`` (returned as is), a ``Generator`` (its bit
    generator's seed sequence; the generator is not drawn from) or None (fresh entropy).
    """
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if isinstance(seed, np.random.Generator):
        seq = getattr(seed.bit_generator, "seed_seq", None)
        if isinstance(seq, np.random.SeedSequence):
            return seq
        # no seed sequence (a generator built from a raw state): its state, not advanced
        return np.random.SeedSequence(zlib.crc32(repr(seed.bit_generator.state).encode()))
    if seed is None:
        return np.random.SeedSequence()
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise MpGymError(f"a seed must be a non-negative integer, got {seed!r}")
    return np.random.SeedSequence(int(seed))


def stream_key(name: str) -> int:
    """The stable 32-bit key of a stream name (``zlib.crc32`` of its UTF-8 bytes)."""
    return zlib.crc32(name.encode("utf-8"))


def is_perturbed(name: str) -> bool:
    """Whether ``MPGYM_PERTURB`` reseeds the stream ``name``."""
    return name.startswith(PERTURBED_PREFIXES)


def stream(seed: Seed, name: str, *, perturb: int | bool | None = True) -> np.random.Generator:
    """The independent generator named ``name`` of the run seeded by ``seed``.

    ``perturb``: True (default) reads ``MPGYM_PERTURB`` for a perturbed name (see the module's
    table); an int uses that N; None or False never perturbs.
    """
    base = seed_sequence(seed)
    n = perturbation() if perturb is True else (None if perturb is False else perturb)
    entropy = base.entropy
    if n is not None and is_perturbed(name):
        if n < 0:
            raise PerturbationError(f"{ENV_VAR}: must be a non-negative integer, got {n}")
        head = list(entropy) if isinstance(entropy, list | tuple | np.ndarray) else [entropy]
        entropy = [*(int(e) for e in head), _PERTURB_TAG, int(n)]
    child = np.random.SeedSequence(
        entropy, spawn_key=(*base.spawn_key, stream_key(name)), pool_size=base.pool_size
    )
    return np.random.Generator(np.random.PCG64(child))


def jitter_pose(pos, quat, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A free object's pose moved by the ``MPGYM_PERTURB`` jitter: x and y uniform within
    :data:`POSE_JITTER`, z kept, turned about the world z axis by at most :data:`YAW_JITTER`.
    ``quat`` is MuJoCo's (w, x, y, z)."""
    dx, dy = rng.uniform(-POSE_JITTER, POSE_JITTER, 2)
    dyaw = float(rng.uniform(-YAW_JITTER, YAW_JITTER))
    p = np.array(pos, dtype=float)
    p[0] += dx
    p[1] += dy
    w1, x1, y1, z1 = np.cos(dyaw / 2), 0.0, 0.0, np.sin(dyaw / 2)
    w2, x2, y2, z2 = (float(v) for v in quat)
    q = np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )
    return p, q / np.linalg.norm(q)


__all__ = [
    "ENV_VAR",
    "POSE_JITTER",
    "YAW_JITTER",
    "PerturbationError",
    "is_perturbed",
    "jitter_pose",
    "perturbation",
    "seed_sequence",
    "stream",
    "stream_key",
]
