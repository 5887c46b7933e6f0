"""The study's design: who does what (``[study]``), counterbalanced condition orders, the planned trials.

Paper, "Human-Robot Teaming Experiment", Procedure: a within-subjects study in
which every participant does one trial per condition, with the order of the
conditions counterbalanced. Simulated trials are independent (no learning or
fatigue is simulated), so the order is recorded in ``episodes.csv``, not acted
on. Each trial's randomness comes from ``teaming.seeds``, so results do not
depend on the executor or the number of workers.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Sequence
from dataclasses import dataclass

from teaming import scenarios
from teaming.schema import Range, check_fields, param

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_MAX_FULL_PERMUTATION = 4
"""Up to this many conditions every permutation is used; beyond, a balanced Latin square."""
MAX_PARTICIPANTS = 100_000
"""Most participants a study may have (the paper: 26; a sensitivity sweep a few thousand). The
study plans every trial up front and writes a row each, so a larger count is a typo; the seed
scheme (``teaming.seeds``) would allow up to 2**32 - 1."""


@dataclass(frozen=True)
class StudyConfig:
    """Who does what ([study] section): participants, seed, conditions, population."""

    name: str = "gift_wrap"
    """Name of the study, used in the default results folder (letters, digits, ``_.-``)."""
    participants: int = param(26, Range(1, MAX_PARTICIPANTS, "people", "a count", integer=True))
    """Number of simulated participants (paper: N = 26 after exclusions)."""
    seed: int = param(0, Range(0, 2**32 - 1, what="an integer", integer=True))
    """Study seed: every trial's SeedSequence is keyed by (seed, participant, condition)."""
    conditions: tuple[str, ...] = ("fixed", "plan", "policy")
    """Registered scheduler names, one trial per participant and condition."""
    population: str = "default"
    """Named participant population the [human] section starts from."""
    plugins: tuple[str, ...] = ()
    """Modules imported before the conditions are checked, so the schedulers they register can be
    named in ``conditions``: module names on ``sys.path``, or ``.py`` files (a bare name with a
    ``<name>.py`` beside the config file is that file, recorded by its absolute path)."""
    counterbalance: bool = True
    """Rotate condition orders over participants; if false every participant keeps the listed order."""
    scenario: str = "gift_wrap"
    """What a trial is: a registered scenario (``teaming.scenarios``): the gift-wrap teaming
    task ``gift_wrap``, or the shared-control tasks ``teleop_grasping`` and ``teleop_feeding``."""

    def __post_init__(self) -> None:
        check_fields(self)
        if not _NAME.match(self.name):
            raise ValueError(
                f"StudyConfig.name = {self.name!r}: expected letters, digits, '_', '.' or '-', "
                "starting with a letter or digit"
            )
        if not self.conditions:
            raise ValueError("StudyConfig.conditions = []: expected at least one condition")
        for condition in self.conditions:
            if not _NAME.match(condition):
                raise ValueError(
                    f"StudyConfig.conditions = {list(self.conditions)!r}: expected scheduler names, "
                    f"got {condition!r}"
                )
        duplicates = sorted({c for c in self.conditions if self.conditions.count(c) > 1})
        if duplicates:
            raise ValueError(
                f"StudyConfig.conditions = {list(self.conditions)!r}: expected each condition once, "
                f"{duplicates[0]!r} repeats"
            )
        if not self.population:
            raise ValueError("StudyConfig.population = '': expected a population name")
        try:
            scenarios.scenario(self.scenario)
        except ValueError as exc:
            raise ValueError(f"StudyConfig.scenario = {self.scenario!r}: {exc}") from None


# --- counterbalancing -------------------------------------------------------------------------


def balanced_latin_square(k: int) -> list[tuple[int, ...]]:
    """Rows of a Williams balanced Latin square over ``k`` conditions (indices 0..k-1).

    Every condition appears once per position, and every ordered pair of
    conditions is adjacent equally often: ``k`` rows for even ``k``, ``2k`` rows
    (the square and its mirror) for odd ``k`` > 1.
    """
    if k < 1:
        raise ValueError(f"k = {k}: expected at least one condition")
    first = [0]
    low, high = 1, k - 1
    while len(first) < k:
        first.append(low)
        low += 1
        if len(first) < k:
            first.append(high)
            high -= 1
    rows = [tuple((c + r) % k for c in first) for r in range(k)]
    if k % 2 == 1 and k > 1:
        rows += [row[::-1] for row in rows]
    return rows


def counterbalanced_orders(k: int) -> list[tuple[int, ...]]:
    """Orders of ``k`` conditions (indices) handed to participants in turn.

    Up to 4 conditions: all ``k!`` permutations, grouped so that every block of
    ``k`` consecutive orders is a Latin square (each condition once per
    position); the first block(s) are the Williams square, which also balances
    which condition follows which. A study whose size is not a multiple of
    ``k!`` thus stays as balanced over positions as it can be. Beyond 4
    conditions: the rows of the balanced Latin square alone.
    """
    rows = balanced_latin_square(k)
    if k > _MAX_FULL_PERMUTATION:
        return rows
    seen = set(rows)
    for permutation in itertools.permutations(range(k)):
        if permutation not in seen:
            # A permutation followed by every cyclic shift of the labels: a Latin square.
            block = [tuple((c + shift) % k for c in permutation) for shift in range(k)]
            rows += block
            seen.update(block)
    return rows


def condition_orders(conditions: Sequence[str], participants: int,
                     counterbalance: bool = True) -> list[tuple[str, ...]]:
    """The order of conditions of each participant: a list of ``participants`` tuples.

    With ``counterbalance``, participant ``i`` gets order ``i % n`` of the ``n``
    orders of ``counterbalanced_orders``; without, everyone keeps the listed order.
    """
    conditions = tuple(conditions)
    if not counterbalance:
        return [conditions] * participants
    orders = [tuple(conditions[i] for i in row) for row in counterbalanced_orders(len(conditions))]
    return [orders[i % len(orders)] for i in range(participants)]


@dataclass(frozen=True)
class PlannedTrial:
    """One participant doing one condition; ``order`` is its 0-based position in their sequence."""

    participant: int
    condition: str
    order: int

    @property
    def key(self) -> str:
        """``"<participant>-<condition>"``: the stem of the trial's files."""
        return f"{self.participant}-{self.condition}"


def plan_trials(study: StudyConfig) -> list[PlannedTrial]:
    """Every trial of the study, participant by participant, each in their counterbalanced order."""
    orders = condition_orders(study.conditions, study.participants, study.counterbalance)
    return [PlannedTrial(p, condition, position)
            for p, order in enumerate(orders) for position, condition in enumerate(order)]
