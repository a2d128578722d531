"""Watched attributes: one generation number that changes when any of them is set.

A cache of constants read off objects (the fused step's plan, :mod:`toolkit.simulation.fused_plan`)
stays valid while :func:`generation` is what it was when the constants were read. A class
derives from :class:`Watched` and names the public attributes whose values such a cache
reads (``_watched``); setting one of them, on any object of any watched class, moves the
generation on, so the next use reads the constants again. Setting another attribute, or an
attribute of an unwatched class, costs the one comparison of :meth:`Watched.__setattr__`.

What is not an attribute assignment is not seen: an array changed in place (the package
makes the arrays it keeps read-only where they are constants).
"""

from __future__ import annotations

from typing import ClassVar

_generation = [0]


def generation() -> int:
    """The number of watched assignments so far (in this process)."""
    return _generation[0]


class Watched:
    """A class some of whose public attributes are read into caches (see the module)."""

    #: The attributes whose assignment moves the generation on.
    _watched: ClassVar[frozenset[str]] = frozenset()

    def __setattr__(self, name: str, value: object) -> None:
        """Set the attribute; move the generation on if it is watched."""
        if name in self._watched:
            _generation[0] += 1
        object.__setattr__(self, name, value)
