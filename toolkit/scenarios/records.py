"""The checked scenario: the records :mod:`toolkit.scenarios.schema` returns, and its error."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from toolkit.errors import InputError


class ScenarioError(InputError):
    """A scenario file that cannot be used; the message names the key."""


@dataclass(frozen=True)
class ObstacleSpec:
    """One ``[[obstacles]]`` entry, checked."""

    shape: str
    name: str
    active: bool
    center: tuple[float, ...] = (0.0, 0.0)
    size: tuple[float, ...] = (0.0, 0.0)
    angle_deg: float = 0.0
    radius: float = 0.0
    vertices: tuple[tuple[float, ...], ...] = ()


@dataclass(frozen=True)
class Scenario:
    """A checked scenario (see the module docstring and the README for the keys)."""

    name: str
    description: str
    source: str
    figure: str
    claim: str
    expect: str
    expect_hits: tuple[str, ...]
    notes: str
    arm: dict[str, Any]
    trajectory: dict[str, Any]
    obstacles: tuple[ObstacleSpec, ...]
    control: dict[str, Any]
    sim: dict[str, Any]
    printed: dict[str, Any] = field(default_factory=dict)
    printed_control: dict[str, Any] | None = None
    printed_sources: dict[str, str] = field(default_factory=dict)
    printed_without_obstacles: bool = False
    printed_expect: str | None = None
    rationale: str = ""
    variant_of: str = ""

    @property
    def avoids(self) -> bool:
        """Whether obstacles are in the second priority."""
        return "obstacles" in self.control["secondary"]
