"""Parsing helpers shared by the commands: number lists and model sources."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from toolkit.description.presets import PRESETS
from toolkit.description.urdf_writer import arm_urdf_string
from toolkit.errors import AmbiguousTipError, InputError
from toolkit.model.loader import load
from toolkit.model.planar_model import PlanarModel


def number_list(
    text: str | None, what: str, count: int, degrees: bool = False, each: str = "one per joint"
) -> np.ndarray:
    """Parse ``"a,b,c"`` into ``count`` finite floats (converted to radians with ``degrees``).

    Raises:
        InputError: When the text is not ``count`` comma-separated finite numbers.
    """
    if text is None:
        return np.zeros(count)
    parts = [p.strip() for p in text.split(",")]
    try:
        values = np.array([float(p) for p in parts])
    except ValueError:
        raise InputError(f"{what} must be comma-separated numbers, got {text!r}") from None
    if values.size != count:
        raise InputError(f"{what} has {values.size} values, expected {count} ({each})")
    if not np.all(np.isfinite(values)):
        raise InputError(f"{what} must be finite, got {text!r}")
    return np.radians(values) if degrees else values


def load_model(
    source: str,
    tip: str | None,
    package_dirs: list[str],
    gravity_world: np.ndarray | None = None,
) -> PlanarModel:
    """Load a URDF path, or a preset name when no such file exists.

    Raises:
        AmbiguousTipError: Several leaf links and no ``--tip`` (the message names the flag).
    """
    try:
        if not Path(source).exists() and source in PRESETS:
            return load(arm_urdf_string(PRESETS[source]), tip=tip, gravity_world=gravity_world)
        return load(source, tip=tip, package_dirs=package_dirs, gravity_world=gravity_world)
    except AmbiguousTipError as error:
        raise AmbiguousTipError(
            error.leaves, error.planar_leaves, error.source, option="--tip LINK"
        ) from None


def finite_or_none(value: float) -> float | None:
    """JSON has no infinity: an unbounded limit is written as null."""
    return float(value) if math.isfinite(value) else None
