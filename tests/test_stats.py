"""The experiments' intervals (mp_gym.experiments.stats): Wilson score intervals against published
values, the percentile bootstrap against a plain reimplementation, and the comparisons."""

import numpy as np
import pytest

from mp_gym.experiments.stats import (
    bootstrap_mean,
    bootstrap_ratio,
    fmt,
    lowest,
    rounded,
    wilson,
)


@pytest.mark.parametrize(
    ("successes", "n", "expected"),
    [
        # Newcombe (1998), Stat. Med. 17:857, Table I, method 3 (Wilson score, no correction)
        (81, 263, (0.2553, 0.3662)),
        (15, 148, (0.0624, 0.1605)),
        (0, 20, (0.0, 0.1611)),
        (1, 29, (0.0061, 0.1718)),
        # the naive grasp's 79 of 100 (README, Table 4)
        (79, 100, (0.7002, 0.8583)),
        (0, 10, (0.0, 0.2775)),
        (10, 10, (0.7225, 1.0)),
    ],
)
def test_wilson_matches_published_values(successes, n, expected):
    lo, hi = wilson(successes, n)
    assert lo == pytest.approx(expected[0], abs=1e-4)
    assert hi == pytest.approx(expected[1], abs=1e-4)


def test_wilson_edges():
    assert wilson(0, 10)[0] == 0.0  # exactly, not -1e-17
    assert wilson(10, 10)[1] == 1.0
    assert wilson(0, 0) == (0.0, 1.0)  # no trials: nothing known
    for s, n in ((-1, 10), (11, 10), (1, -1)):
        with pytest.raises(ValueError):
            wilson(s, n)
    # a wider z, a wider interval
    assert wilson(5, 10, z=2.576)[0] < wilson(5, 10)[0]


def test_wilson_contains_the_rate_and_stays_in_the_unit_interval():
    for n in range(1, 31):
        for s in range(n + 1):
            lo, hi = wilson(s, n)
            assert 0.0 <= lo <= s / n <= hi <= 1.0
            assert hi - lo > 0.0


def test_bootstrap_ratio_is_the_plain_percentile_bootstrap():
    attempts = np.array([47, 12, 9, 30, 5, 7, 22, 14, 8, 19], dtype=float)
    removed = np.array([5, 5, 4, 5, 5, 3, 5, 5, 5, 5], dtype=float)
    index = np.random.default_rng(0).integers(0, len(attempts), size=(10_000, len(attempts)))
    ratios = attempts[index].sum(axis=1) / removed[index].sum(axis=1)
    expected = np.percentile(ratios, [2.5, 97.5])
    got = bootstrap_ratio(attempts, removed)
    assert got == pytest.approx(tuple(expected))
    assert got == bootstrap_ratio(attempts, removed)  # a fixed generator: the same every time
    point = attempts.sum() / removed.sum()
    assert got[0] < point < got[1]
    assert bootstrap_ratio(attempts, removed, seed=1) != got  # the seed is the generator's


def test_bootstrap_ratio_in_chunks_draws_the_same_stream():
    values = np.arange(300, dtype=float)
    whole = bootstrap_ratio(values, np.ones(300), resamples=1000)
    index = np.random.default_rng(0).integers(0, 300, size=(1000, 300))
    assert whole == pytest.approx(tuple(np.percentile(values[index].mean(axis=1), [2.5, 97.5])))


def test_bootstrap_edges():
    assert bootstrap_ratio([], []) is None
    assert bootstrap_ratio([3, 4], [0, 0]) is None  # nothing removed: no ratio
    assert bootstrap_ratio([2, 2, 2], [1, 1, 1]) == (2.0, 2.0)  # no spread, no width
    with pytest.raises(ValueError):
        bootstrap_ratio([1, 2], [1])
    lo, hi = bootstrap_ratio([5, 1], [0, 1])  # resamples without a denominator are left out
    assert 1.0 <= lo <= hi <= 6.0
    assert bootstrap_mean([1.0, 2.0, 3.0, 4.0]) == bootstrap_ratio([1, 2, 3, 4], [1, 1, 1, 1])
    assert bootstrap_mean([]) is None


def test_formatting():
    assert fmt([2.1, 3.04]) == "[2.1, 3.0]"
    assert fmt((0.7002, 0.8583), 0, scale=100.0) == "[70, 86]"
    assert fmt(None) == "[?]"
    assert rounded((0.70019, 0.85834)) == [0.7, 0.858]
    assert rounded(None) is None


def test_lowest_claims_only_what_the_intervals_support():
    means = {"random_blind": 17.4, "blind_exploration": 4.2, "vision": 2.6}
    apart = {"random_blind": (12.0, 23.0), "blind_exploration": (3.2, 5.5), "vision": (2.1, 3.0)}
    assert lowest(means, apart, "vision") == ("disjoint", [])
    close = dict(apart, blind_exploration=(2.9, 5.5))
    assert lowest(means, close, "vision") == ("overlap", ["blind_exploration"])
    unknown = dict(apart, vision=None)
    assert lowest(means, unknown, "vision") == ("overlap", ["random_blind", "blind_exploration"])
    assert lowest(dict(means, vision=4.2), apart, "vision") == (
        "not lowest",
        ["blind_exploration"],
    )
    assert lowest(dict(means, vision=None), apart, "vision")[0] == "not lowest"
    # a strategy that removed nothing (no mean) is not lower
    assert lowest(dict(means, random_blind=float("nan")), apart, "vision")[0] == "disjoint"
