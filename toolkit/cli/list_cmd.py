"""``list``: the shipped scenarios (the thesis's figures and the hyper-redundant chains)."""

from __future__ import annotations

import argparse

from toolkit.scenarios.registry import hyper_names, load_scenario, shipped_names


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register the command."""
    parser = commands.add_parser("list", help="list the shipped scenarios")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print one line per scenario: the thesis's figures, then the hyper-redundant chains."""
    for name in shipped_names():
        scenario = load_scenario(name)
        print(f"{name:<10} Fig. {scenario.figure:<7} {scenario.description}")
    for name in hyper_names():
        print(f"{name:<36} {load_scenario(name).description}")
    return 0
