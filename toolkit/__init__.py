"""Redundancy resolution of planar serial manipulators by task priority.

Public API (see the README for a tour):

- :func:`load` — any planar URDF into a :class:`PlanarModel`;
- :func:`load_preset` — one of the thesis's arms;
- :class:`Configuration` — kinematics and dynamics of one state, computed once;
- :mod:`toolkit.dynamics` — the thesis's trace-based Euler–Lagrange reference;
- :class:`ToolkitError` and its subclasses in :mod:`toolkit.errors`.
"""

from __future__ import annotations

import numpy.typing as npt

from toolkit.description import PRESETS, ArmSpec, arm_urdf_string, planar_arm, preset
from toolkit.errors import ToolkitError
from toolkit.kinematics import Configuration
from toolkit.model import MissingGeometryWarning, PlanarModel, load

__version__ = "0.1.0"


def load_preset(name: str, gravity: npt.ArrayLike | None = None) -> PlanarModel:
    """Load a thesis arm (``arm3``, ``arm3s``, ``arm4``, ``arm6``, ``arm7``) from its spec."""
    return load(arm_urdf_string(preset(name)), gravity=gravity)


def load_spec(spec: ArmSpec, gravity: npt.ArrayLike | None = None) -> PlanarModel:
    """Load an arm built with :func:`planar_arm` (any number of links)."""
    return load(arm_urdf_string(spec), gravity=gravity)


__all__ = [
    "PRESETS",
    "ArmSpec",
    "Configuration",
    "MissingGeometryWarning",
    "PlanarModel",
    "ToolkitError",
    "load",
    "load_preset",
    "load_spec",
    "planar_arm",
    "preset",
]
