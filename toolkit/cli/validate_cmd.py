"""``validate``: the dynamics against the values printed in chapter 3 of the thesis."""

from __future__ import annotations

import argparse
import json


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register the command."""
    parser = commands.add_parser(
        "validate", help="compare M and c with eqs. 3.73-3.84 of the thesis"
    )
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the comparison table (or JSON). Exit 0: a verdict is a result, not a failure."""
    from toolkit.validation.thesis_check import compare_all, format_table

    rows = compare_all()
    if args.json:
        print(json.dumps([row.as_dict() for row in rows], indent=2))
    else:
        print(format_table(rows))
    return 0
