"""How sure an experiment's numbers are: Wilson score intervals for success rates, percentile
bootstrap intervals for means and ratios over runs, and the comparisons they support.

Every interval is deterministic: the bootstrap draws from a :class:`numpy.random.Generator` with
a fixed seed, so the same results give the same JSON.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

Z95 = 1.96
#: Resamples of every bootstrap interval, and the seed of their generator.
RESAMPLES = 10_000
BOOTSTRAP_SEED = 0


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of the success rate ``successes / n`` (Wilson 1927; without
    continuity correction, as in Newcombe 1998, method 3).

    It stays inside [0, 1] and is not empty at 0 or ``n`` successes (0/10: [0, 0.278]).
    With no trials nothing is known: ``(0.0, 1.0)``.
    """
    s, n = int(successes), int(n)
    if n < 0 or not 0 <= s <= n:
        raise ValueError(f"wilson: need 0 <= successes <= n, got {s} of {n}")
    if n == 0:
        return 0.0, 1.0
    p = s / n
    z2 = z * z
    denominator = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denominator
    half = z * math.sqrt(p * (1.0 - p) / n + z2 / (4 * n * n)) / denominator
    lo = 0.0 if s == 0 else max(0.0, centre - half)
    hi = 1.0 if s == n else min(1.0, centre + half)
    return lo, hi


def bootstrap_ratio(
    numerators: Sequence[float],
    denominators: Sequence[float],
    *,
    resamples: int = RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
    level: float = 0.95,
) -> tuple[float, float] | None:
    """Percentile bootstrap interval of ``sum(numerators) / sum(denominators)`` over units.

    The units (e.g. runs, each with its attempts and its objects removed) are resampled with
    replacement ``resamples`` times and the ratio recomputed; the interval is the central
    ``level`` of those ratios. Resamples whose denominator is 0 are left out; ``None`` when
    there are no units or no resample has a denominator.
    """
    num = np.asarray(numerators, dtype=float)
    den = np.asarray(denominators, dtype=float)
    if num.shape != den.shape or num.ndim != 1:
        raise ValueError("bootstrap_ratio: numerators and denominators must be 1-D, same length")
    n = len(num)
    if n == 0 or resamples < 1:
        return None
    rng = np.random.default_rng(seed)
    ratios = []
    chunk = max(1, min(resamples, 2_000_000 // n))  # bound the index matrix's memory
    done = 0
    while done < resamples:
        size = min(chunk, resamples - done)
        index = rng.integers(0, n, size=(size, n))
        top, bottom = num[index].sum(axis=1), den[index].sum(axis=1)
        keep = bottom > 0
        ratios.append(top[keep] / bottom[keep])
        done += size
    values = np.concatenate(ratios)
    if values.size == 0:
        return None
    tail = 100.0 * (1.0 - level) / 2.0
    lo, hi = np.percentile(values, [tail, 100.0 - tail])
    return float(lo), float(hi)


def bootstrap_mean(
    values: Sequence[float],
    *,
    resamples: int = RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
    level: float = 0.95,
) -> tuple[float, float] | None:
    """Percentile bootstrap interval of the mean of ``values`` (``None`` when empty)."""
    return bootstrap_ratio(
        values, np.ones(len(values)), resamples=resamples, seed=seed, level=level
    )


def rounded(interval: Sequence[float] | None, digits: int = 3) -> list[float] | None:
    """An interval as a JSON list, rounded (``None`` stays ``None``)."""
    if interval is None:
        return None
    return [round(float(v), digits) for v in interval]


def fmt(interval: Sequence[float] | None, digits: int = 1, scale: float = 1.0) -> str:
    """``[lo, hi]`` for text: ``fmt([2.1, 3.04])`` is ``"[2.1, 3.0]"``; ``"[?]"`` when unknown."""
    if interval is None:
        return "[?]"
    lo, hi = (float(v) * scale for v in interval)
    return f"[{lo:.{digits}f}, {hi:.{digits}f}]"


def lowest(
    means: Mapping[str, float | None],
    intervals: Mapping[str, Sequence[float] | None],
    name: str,
) -> tuple[str, list[str]]:
    """Whether ``name`` has the lowest mean, and whether its interval supports it.

    Returns ``(verdict, others)``: ``"disjoint"`` when ``name``'s upper bound lies below every
    other's lower bound, ``"overlap"`` when its mean is lowest but its interval overlaps those
    of ``others`` (or an interval is unknown), ``"not lowest"`` when another mean is as low or
    lower (``others``: those).
    """
    mine = means.get(name)
    rest = [o for o in means if o != name]
    if not _known(mine):
        return "not lowest", rest
    beaten = [o for o in rest if _known(means[o]) and not means[o] > mine]  # type: ignore[operator]
    if beaten:
        return "not lowest", beaten
    own = intervals.get(name)
    overlapping = [
        o
        for o in rest
        if own is None or intervals.get(o) is None or not own[1] < intervals[o][0]  # type: ignore[index]
    ]
    return ("overlap", overlapping) if overlapping else ("disjoint", [])


def _known(value) -> bool:
    return value is not None and not math.isnan(float(value))
