"""toolkit.watched: setting a watched attribute moves the generation on, and nothing else does."""

from __future__ import annotations

from toolkit.watched import Watched, generation


class _Thing(Watched):
    _watched = frozenset({"gain"})

    def __init__(self) -> None:
        self.gain = 1.0
        self.other = 0.0


def test_a_watched_assignment_moves_the_generation_on() -> None:
    thing = _Thing()
    before = generation()
    thing.gain = 2.0
    assert generation() == before + 1 and thing.gain == 2.0
    thing.other = 5.0  # not watched
    thing._private = 1  # nor this
    assert generation() == before + 1 and thing.other == 5.0


def test_construction_counts_its_watched_assignments() -> None:
    before = generation()
    _Thing()
    assert generation() == before + 1
