"""The per-state cache of :class:`~toolkit.kinematics.Configuration`: its property and its inputs.

A quantity of the state is a :class:`state_property`, computed on first use and dropped
by :meth:`Configuration.update <toolkit.kinematics.Configuration.update>`, which clears
every name :func:`state_property_names` lists.
"""

from __future__ import annotations

from functools import cached_property
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from toolkit import arrays
from toolkit.errors import ConfigurationError

_T = TypeVar("_T")

#: Largest |q_i| [rad or m] and |q̇_i| [rad/s or m/s] of a state (the URDF's largest length,
#: :data:`~toolkit.model.xml_numbers.MAX_LENGTH`): with the URDF's largest masses and
#: lengths every entry of M(q) and c(q, q̇) stays finite (about 1e36 at most).
MAX_STATE = 1.0e6


#: The instance attribute (a list) where a :class:`state_property` notes each name it
#: computed, so that an update drops those and no others.
COMPUTED = "_computed_state_properties"


class state_property(cached_property[_T]):  # noqa: N801 (a decorator, like its base)
    """``functools.cached_property`` without its lock (Python 3.11 takes one per access).

    A Configuration is read from one thread, and :meth:`Configuration.update` clears these:
    each computed name is noted in the instance's :data:`COMPUTED` list when it has one.
    """

    def __get__(self, instance, owner=None):
        if instance is None:
            return self
        cache = instance.__dict__
        name = self.attrname
        if name in cache:
            return cache[name]
        value = cache[name] = self.func(instance)
        computed = cache.get(COMPUTED)
        if computed is not None:
            computed.append(name)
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

    Any dtype of real numbers, byte order and layout is converted by
    :func:`toolkit.arrays.vector`: the same values give the same state.

    Args:
        values: q or q̇, one entry per joint [rad or m, rad/s or m/s].
        n: Number of joints.
        what: Its name in messages (``"q"``).

    Returns:
        A new read-only ``(n,)`` float64 array in native byte order.

    Raises:
        ConfigurationError: Another number of entries, not real numbers (complex, strings,
            booleans, objects), a non-finite one, or one larger than :data:`MAX_STATE` in
            magnitude.
    """
    if values is None:
        return np.zeros(n)
    array = arrays.vector(
        values, what, copy=True, error=ConfigurationError, expected=f"{n} numbers"
    )
    if array.shape != (n,):
        raise ConfigurationError(f"{what} has {array.size} entries, expected {n} (one per joint)")
    top = float(np.max(np.abs(array))) if n else 0.0
    if not top <= MAX_STATE:  # NaN compares false
        if not np.isfinite(array).all():
            raise ConfigurationError(f"{what} has non-finite entries: {array.tolist()}")
        raise ConfigurationError(
            f"{what} has an entry of magnitude {top:.6g}; each must be within "
            f"±{MAX_STATE:g} (rad or m, per second for velocities)"
        )
    array.setflags(write=False)
    return array
