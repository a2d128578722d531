"""The per-state cache of :class:`~toolkit.kinematics.Configuration`: its property and its inputs.

A quantity of the state is a :class:`state_property`, computed on first use and dropped
by :meth:`Configuration.update <toolkit.kinematics.Configuration.update>`, which clears
every name :func:`state_property_names` lists.
"""

from __future__ import annotations

import math
from functools import cached_property
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from toolkit.errors import ConfigurationError

_T = TypeVar("_T")


class state_property(cached_property[_T]):  # noqa: N801 (a decorator, like its base)
    """``functools.cached_property`` without its lock (Python 3.11 takes one per access).

    A Configuration is read from one thread, and :meth:`Configuration.update` clears these.
    """

    def __get__(self, instance, owner=None):
        if instance is None:
            return self
        cache = instance.__dict__
        name = self.attrname
        if name in cache:
            return cache[name]
        value = cache[name] = self.func(instance)
        return value


def state_property_names(cls: type) -> frozenset[str]:
    """The names of the cached properties a class defines (what an update clears).

    Args:
        cls: The class, e.g. :class:`~toolkit.kinematics.Configuration`.

    Returns:
        Every attribute of ``cls`` that is a ``cached_property`` (a :class:`state_property`).
    """
    return frozenset(
        name for name, value in vars(cls).items() if isinstance(value, cached_property)
    )


def state_vector(values: npt.ArrayLike | None, n: int, what: str) -> np.ndarray:
    """A read-only float vector of n finite entries; zeros for ``None``.

    Args:
        values: q or q̇, one entry per joint [rad or m, rad/s or m/s].
        n: Number of joints.
        what: Its name in messages (``"q"``).

    Returns:
        A new read-only ``(n,)`` array.

    Raises:
        ConfigurationError: Another number of entries, or a non-finite one.
    """
    if values is None:
        return np.zeros(n)
    array = np.array(values, dtype=float).reshape(-1)
    if array.shape != (n,):
        raise ConfigurationError(f"{what} has {array.size} entries, expected {n} (one per joint)")
    # A finite sum means finite entries (a sum of finite values overflows only past 1e308).
    if not (math.isfinite(array.sum()) or np.isfinite(array).all()):
        raise ConfigurationError(f"{what} has non-finite entries: {array.tolist()}")
    array.setflags(write=False)
    return array
