"""Scenario files of chapter 5 and users' own: schema, building, running, reporting."""

from toolkit.scenarios.build import RunSetup, build, initial_tip, with_overrides
from toolkit.scenarios.metrics import compute_metrics, verdict
from toolkit.scenarios.registry import load_scenario, shipped_names
from toolkit.scenarios.runner import RunOutcome, run_scenario
from toolkit.scenarios.schema import Scenario, ScenarioError, parse_scenario, read_scenario

__all__ = [
    "RunOutcome",
    "RunSetup",
    "Scenario",
    "ScenarioError",
    "build",
    "compute_metrics",
    "initial_tip",
    "load_scenario",
    "parse_scenario",
    "read_scenario",
    "run_scenario",
    "shipped_names",
    "verdict",
    "with_overrides",
]
