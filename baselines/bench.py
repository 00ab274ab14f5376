"""Benchmark the primitive rollouts against raw MuJoCo (issue 8); the same as ``mp-gym bench``.

    python baselines/bench.py [--env ID ...] [--repeats N] [--trials N] [--before OLD.json]

Writes ``baselines/results/bench.json`` and ``baselines/BENCHMARKS.md``.
"""

import sys

from mp_gym.bench import main

if __name__ == "__main__":
    sys.exit(main())
