"""Arrays where they enter the library: float64, native byte order, C-contiguous, checked.

Every public function and class of the package that takes an array of numbers converts it
here, once, where it comes in (:func:`floats`, :func:`vector`, :func:`matrix`), so that
everything below — numpy, Pinocchio, coal, the QP libraries and the fused control step of
:mod:`toolkit.compiled.fused`, which read buffers in place — sees the same array whatever
the caller gave:

- **dtype float64.** Floats of any width and integers are converted (exactly, for the
  values they can hold); booleans, complex numbers, strings, objects, datetimes and
  records are refused with an :class:`~toolkit.errors.InputError` naming the argument (a
  cast would drop an imaginary part or parse a string), and so is a masked array with a
  masked entry (its masked values are not data);
- **native byte order.** An array in the other byte order (what ``np.load``, HDF5 and
  MATLAB files give, ``>f8`` on a little-endian machine) is converted, never read as if
  it were native;
- **C-contiguous and aligned**, whatever the strides (a Fortran-order array, a
  negative-stride view, an unaligned buffer): copied only when it is not already;
- **a private copy** where the array is kept (``copy=True``): what the caller does to its
  own array afterwards changes nothing here; kept arrays are read-only where the library
  hands them out again (``writeable=False``);
- **finite** where the argument must be (``finite=True``);
- **the right shape**, with a message that says what was given and what is expected.

An array that is already all of this (:func:`is_normal`) is returned as it is, unless a
copy is asked for: the check costs a few attribute reads, so the per-step paths use it too.

The module stands on the bottom layer beside :mod:`toolkit.errors`, so it names no error
class itself: each caller passes the one its entry point raises (``error=InputError``,
``error=ConfigurationError``), always a subclass of
:class:`~toolkit.errors.InputError`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

#: The one dtype every array of numbers has inside the library: float64, native byte order.
FLOAT = np.dtype(np.float64)

#: dtype kinds converted to float64: floating point, signed and unsigned integers.
_NUMERIC_KINDS = frozenset("fiu")

#: The dtype of integer indices inside the library: numpy's index type, native byte order.
INDEX = np.dtype(np.intp)

#: What each refused dtype kind is, for messages.
_KIND_NAMES = {
    "b": "booleans",
    "c": "complex numbers",
    "O": "Python objects",
    "U": "strings",
    "S": "bytes",
    "V": "records",
    "M": "datetimes",
    "m": "time differences",
}

#: Longest ``repr`` of a refused value quoted in a message [characters].
_QUOTE = 80

#: A shape to check: one entry per axis, ``None`` where any size is allowed.
Shape = Sequence[int | None]


def is_normal(array: object) -> bool:
    """Whether ``array`` is already what :func:`floats` returns (no conversion needed).

    A plain ``np.ndarray`` (not a subclass) of float64 in native byte order, C-contiguous
    and aligned.

    Args:
        array: Anything.

    Returns:
        True when it may be used as it is.
    """
    if type(array) is not np.ndarray or array.dtype != FLOAT:
        return False
    flags = array.flags
    return flags.c_contiguous and flags.aligned


def _quoted(values: object) -> str:
    """A short ``repr`` of ``values`` for a message."""
    text = repr(values)
    if isinstance(values, np.ma.MaskedArray):
        text = f"{values} (dtype {values.dtype})"
    elif isinstance(values, np.ndarray):
        text = f"{np.array2string(values, threshold=8, edgeitems=3)} (dtype {values.dtype})"
    return text if len(text) <= _QUOTE else text[: _QUOTE - 3] + "..."


def _numeric(values: object, what: str, error: type[ValueError], expected: str) -> np.ndarray:
    """``values`` as an ndarray of a numeric kind, not yet converted; refused otherwise."""
    if isinstance(values, np.ma.MaskedArray):
        if np.ma.is_masked(values):
            raise error(
                f"{what} must be {expected}, got a masked array with masked entries "
                f"({_quoted(values)}); fill them or drop them first"
            )
        values = values.data
    if isinstance(values, np.ndarray):
        array = values
    else:
        try:
            array = np.asarray(values)
        except (TypeError, ValueError, OverflowError) as problem:
            reason = str(problem).split(". ")[0]  # numpy's first sentence says enough
            raise error(
                f"{what} must be {expected}, got {_quoted(values)} (not a regular array: {reason})"
            ) from None
    kind = array.dtype.kind
    if kind not in _NUMERIC_KINDS:
        raise error(
            f"{what} must be {expected}, got {_KIND_NAMES.get(kind, array.dtype.name)}: "
            f"{_quoted(values)}"
        )
    return array


def floats(
    values: npt.ArrayLike,
    what: str,
    *,
    shape: Shape | None = None,
    finite: bool = False,
    copy: bool = False,
    writeable: bool = True,
    error: type[ValueError],
    expected: str = "real numbers",
) -> np.ndarray:
    """``values`` as a float64 array in native byte order, C-contiguous (module docstring).

    Args:
        values: An array, a (nested) list or tuple, a number; any numeric dtype, any byte
            order and layout.
        what: The argument's name in messages (``"q"``, ``"level 'tip' A"``).
        shape: The shape it must have, ``None`` for any size of an axis; default any.
        finite: Refuse NaN and ±inf.
        copy: Always a new array (one the library keeps: the caller's later changes to its
            own do not reach it); otherwise ``values`` itself when :func:`is_normal`.
        writeable: False: the returned array is read-only (only with ``copy``, or when the
            array is new anyway; a caller's array is never made read-only).
        error: What to raise: the :class:`~toolkit.errors.InputError` subclass of the
            entry point (this module, beside :mod:`toolkit.errors`, names none itself).
        expected: What the argument must be, in messages (``"3 numbers"``).

    Returns:
        The array, float64, native byte order, C-contiguous and aligned.

    Raises:
        ``error``: Values that are not real numbers (booleans, complex,
            strings, objects, a ragged list, masked entries), the wrong shape, or a
            non-finite entry where ``finite``.
    """
    if is_normal(values):
        array: np.ndarray = values  # type: ignore[assignment]
        if shape is None and not finite and not copy:
            return array  # the per-step case: nothing to do
        fresh = False
    else:
        given = _numeric(values, what, error, expected)
        array = np.asarray(given, dtype=FLOAT, order="C")  # a copy where numpy must
        if not array.flags.aligned:
            array = array.copy()
        # New memory only when numpy converted or copied: an array made from a list, a
        # buffer or a masked array's data may still be the caller's memory (conservative).
        fresh = array is not given and not np.may_share_memory(array, given)
    if shape is not None:
        _check_shape(array, shape, what, error)
    if finite and not _all_finite(array):
        raise error(f"{what} has non-finite entries: {_quoted(array)}")
    if copy and not fresh:
        array = array.copy()
        fresh = True
    if not writeable and fresh:
        array.setflags(write=False)
    return array


def vector(
    values: npt.ArrayLike,
    what: str,
    size: int | None = None,
    *,
    finite: bool = False,
    copy: bool = False,
    writeable: bool = True,
    error: type[ValueError],
    expected: str | None = None,
) -> np.ndarray:
    """``values`` flattened to a float64 vector (:func:`floats`), of ``size`` entries if given.

    Any shape with ``size`` entries is flattened in C order (a (1, n) row, an (n, 1)
    column, a number for ``size`` 1).

    Raises:
        ``error``: As :func:`floats`; another number of entries
            (``"q has 3 entries, expected 4"``).
    """
    if (
        is_normal(values)
        and values.ndim == 1  # type: ignore[union-attr]
        and (size is None or values.size == size)  # type: ignore[union-attr]
        and not finite
        and not copy
    ):
        return values  # type: ignore[return-value]
    wanted = expected or (f"{size} numbers" if size is not None else "real numbers")
    array = floats(values, what, error=error, expected=wanted)
    if array.ndim != 1:
        array = array.reshape(-1)
    if size is not None and array.size != size:
        raise error(f"{what} has {array.size} entries, expected {size}")
    return floats(array, what, finite=finite, copy=copy, writeable=writeable, error=error)


def matrix(
    values: npt.ArrayLike,
    what: str,
    rows: int | None = None,
    columns: int | None = None,
    *,
    finite: bool = False,
    copy: bool = False,
    writeable: bool = True,
    error: type[ValueError],
    expected: str = "a matrix of real numbers",
) -> np.ndarray:
    """``values`` as a 2-D float64 array (:func:`floats`) of ``rows`` × ``columns`` if given.

    Raises:
        ``error``: As :func:`floats`; not 2-D or another shape
            (``"G has shape (3,), expected (rows, 4)"``).
    """
    if (
        is_normal(values)
        and values.ndim == 2  # type: ignore[union-attr]
        and (rows is None or values.shape[0] == rows)  # type: ignore[union-attr]
        and (columns is None or values.shape[1] == columns)  # type: ignore[union-attr]
        and not finite
        and not copy
    ):
        return values  # type: ignore[return-value]
    return floats(
        values,
        what,
        shape=(rows, columns),
        finite=finite,
        copy=copy,
        writeable=writeable,
        error=error,
        expected=expected,
    )


def indices(
    values: npt.ArrayLike,
    what: str,
    *,
    error: type[ValueError],
    expected: str = "whole numbers (indices)",
) -> np.ndarray:
    """``values`` flattened to a vector of integer indices (``np.intp``, native byte order).

    Integers of any width and byte order are converted; floats only where every entry is a
    whole number; booleans (a mask is not a list of indices), complex numbers, strings and
    objects are refused.

    Raises:
        ``error``: Values that are not whole numbers.
    """
    given = _numeric(values, what, error, expected)
    if given.dtype.kind == "f":
        if not (np.isfinite(given).all() and (given == np.round(given)).all()):
            raise error(f"{what} must be {expected}, got {_quoted(values)}")
    array = np.asarray(given, dtype=INDEX, order="C").reshape(-1)
    if not array.flags.aligned:
        array = array.copy()
    return array


def _check_shape(array: np.ndarray, shape: Shape, what: str, error: type[ValueError]) -> None:
    """Raise ``error`` unless ``array`` has ``shape`` (``None`` entries match any size)."""
    if array.ndim == len(shape):
        for have, want in zip(array.shape, shape, strict=True):
            if want is not None and have != want:
                break
        else:
            return
    wanted = ", ".join("any" if want is None else str(want) for want in shape)
    if len(shape) == 1:
        wanted += ","
    raise error(f"{what} has shape {array.shape}, expected ({wanted})")


def _all_finite(array: np.ndarray) -> bool:
    """Whether every entry is finite (a finite sum says so, unless the sum overflowed)."""
    if not array.size:
        return True
    total: Any = array.sum()
    return bool(np.isfinite(total)) or bool(np.isfinite(array).all())
