"""The interface between a box-emptying strategy and the pick and place loop that runs it
(:func:`mp_gym.strategies.loop.empty_box`): the loop asks for the next approach, attempts it and
tells the strategy what the attempt sensed."""

from __future__ import annotations

import numpy as np

from mp_gym.seeding import stream
from mp_gym.strategies.actions import Approach, Arm, Outcome


class Strategy:
    """A box-emptying strategy: proposes approaches from what the robot senses (never the
    simulator's ground truth, but for the random-blind "person") and learns from their outcomes.
    ``name`` is its key in :data:`mp_gym.strategies.STRATEGIES` and its seed stream's."""

    name = ""
    #: How often each of the strategy's robust grasps tries again after a miss or a finger off
    #: the object (the env's ``grasp_retries``, which the experiments' env for the strategy is
    #: made with: :func:`mp_gym.experiments.box_empty.make_env`); None: the grasp's own.
    grasp_retries: int | None = None

    def __init__(self, rng: np.random.Generator | int | np.random.SeedSequence) -> None:
        #: the strategy's own generator: the one given, or the ``strategy.<name>`` stream of a
        #: seed (:mod:`mp_gym.seeding`), never shared with the env's streams
        self.rng = (
            rng if isinstance(rng, np.random.Generator) else stream(rng, f"strategy.{self.name}")
        )
        #: Set when the strategy ends while it still senses something it could not lift (the
        #: blind exploration's ``give_up``): the run ended, the box need not be empty.
        self.gave_up = False

    def next_approach(self, arm: Arm) -> Approach | None:
        """The next approach, or None when the strategy decides the box is empty."""
        raise NotImplementedError

    def feedback(self, approach: Approach, outcome: Outcome) -> None:
        """What the attempt sensed."""
