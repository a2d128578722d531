"""Readers of one value of a scenario table: each checks its type and range and names its key.

Each takes the table, the key and ``where`` (the table's name in messages, ``"[sim]"``) and
raises :class:`~toolkit.scenarios.records.ScenarioError` naming ``where.key``.
"""

from __future__ import annotations

import math
from typing import Any

from toolkit.scenarios.records import ScenarioError
from toolkit.scenarios.schema_keys import MAX_SAMPLES, TIME_RANGE


def refuse_unknown(table: dict[str, Any], allowed: set[str], where: str) -> None:
    """Refuse a key of ``table`` not in ``allowed``, listing the valid ones.

    Raises:
        ScenarioError: The first unknown key, in sorted order.
    """
    extra = sorted(set(table) - allowed)
    if extra:
        raise ScenarioError(
            f"{where}: unknown key '{extra[0]}'; valid keys: {', '.join(sorted(allowed))}"
        )


def read_number(
    table: dict[str, Any],
    key: str,
    where: str,
    positive: bool = False,
    default: float | None = None,
) -> float:
    """A finite number, > 0 when ``positive``, else >= 0; ``default`` when absent.

    Raises:
        ScenarioError: Missing without a default, not a finite number, or out of range.
    """
    if key not in table:
        if default is None:
            raise ScenarioError(f"{where}.{key} is missing")
        return default
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(f"{where}.{key} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ScenarioError(f"{where}.{key} must be positive, got {value!r}")
    if not positive and value < 0:
        raise ScenarioError(f"{where}.{key} must be >= 0, got {value!r}")
    return float(value)


def read_time(table: dict[str, Any], key: str, where: str, default: float | None = None) -> float:
    """A duration or step [time unit]: a positive number within :data:`TIME_RANGE`.

    Raises:
        ScenarioError: As :func:`read_number`, or outside :data:`TIME_RANGE`.
    """
    value = read_number(table, key, where, True, default)
    low, high = TIME_RANGE
    if not low <= value <= high:
        raise ScenarioError(f"{where}.{key} = {value!r} is outside [{low:g}, {high:g}]")
    return value


def read_count(table: dict[str, Any], key: str, where: str, default: int) -> int:
    """A whole number of samples in [1, :data:`MAX_SAMPLES`]; ``default`` when absent.

    Raises:
        ScenarioError: Not a whole number (a bool is not), or out of range.
    """
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_SAMPLES:
        raise ScenarioError(
            f"{where}.{key} must be a whole number in [1, {MAX_SAMPLES}], got {value!r}"
        )
    return value


def read_numbers(
    table: dict[str, Any], key: str, where: str, length: int | None = None
) -> tuple[float, ...]:
    """A list of finite numbers, of ``length`` entries when given.

    Raises:
        ScenarioError: Missing, not a list of finite numbers, or of another length.
    """
    value = table.get(key)
    if not isinstance(value, list) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value
    ):
        raise ScenarioError(f"{where}.{key} must be a list of finite numbers, got {value!r}")
    if length is not None and len(value) != length:
        raise ScenarioError(f"{where}.{key} has {len(value)} values, expected {length}")
    return tuple(float(v) for v in value)


def read_text(table: dict[str, Any], key: str, where: str, default: str | None = None) -> str:
    """A string; ``default`` when absent.

    Raises:
        ScenarioError: Missing without a default, or not a string.
    """
    value = table.get(key, default)
    if not isinstance(value, str):
        raise ScenarioError(f"{where}.{key} must be a string, got {value!r}")
    return value


def read_choice(
    table: dict[str, Any], key: str, where: str, options: tuple[str, ...], default: str
) -> str:
    """One of ``options``; ``default`` when absent.

    Raises:
        ScenarioError: Not a string, or not one of ``options`` (which the message lists).
    """
    value = read_text(table, key, where, default)
    if value not in options:
        raise ScenarioError(f"{where}.{key} is {value!r}; valid: {', '.join(options)}")
    return value


def read_table(data: dict[str, Any], key: str, required: bool = True) -> dict[str, Any]:
    """The table ``[key]`` of the file; an empty one when absent and not ``required``.

    Raises:
        ScenarioError: Missing though required, or not a table.
    """
    value = data.get(key, None if required else {})
    if not isinstance(value, dict):
        raise ScenarioError(f"[{key}] is {'missing' if value is None else 'not a table'}")
    return value
