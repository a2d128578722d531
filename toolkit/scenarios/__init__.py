"""Scenario files of chapter 5 and users' own: schema, building, running, reporting."""

from toolkit.scenarios.build import RunSetup, build, initial_tip, with_overrides
from toolkit.scenarios.schema import Scenario, ScenarioError, parse_scenario, read_scenario

__all__ = [
    "RunSetup",
    "Scenario",
    "ScenarioError",
    "build",
    "initial_tip",
    "parse_scenario",
    "read_scenario",
    "with_overrides",
]
