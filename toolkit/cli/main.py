"""``python -m toolkit <command>``: the command line.

A :class:`~toolkit.errors.ToolkitError` (or a bad argument) becomes one line on stderr
and exit status 2; a traceback means a bug.
"""

from __future__ import annotations

import argparse
import logging
import sys
import warnings
from collections.abc import Sequence

from toolkit.cli import (  # one module per command
    bench_cmd,
    demo_cmd,
    inspect_cmd,
    list_cmd,
    run_cmd,
    sweep_cmd,
    urdf_cmd,
    validate_cmd,
    view_cmd,
)
from toolkit.errors import ToolkitError

#: Exit status of a failure the toolkit reports (bad input, bad file).
EXIT_FAILURE = 2

COMMANDS = (
    bench_cmd,
    demo_cmd,
    inspect_cmd,
    list_cmd,
    run_cmd,
    sweep_cmd,
    urdf_cmd,
    validate_cmd,
    view_cmd,
)


class _OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, not usage plus message."""

    def error(self, message: str) -> None:  # type: ignore[override]
        """Print one line and exit with :data:`EXIT_FAILURE`."""
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(EXIT_FAILURE)


def _parser() -> argparse.ArgumentParser:
    parser = _OneLineParser(
        prog="python -m toolkit",
        description="Task-priority redundancy resolution of planar serial manipulators.",
    )
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_OneLineParser)
    for module in COMMANDS:
        module.add_parser(commands)
    return parser


def _warning_line(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: object = None,
    line: str | None = None,
) -> None:
    sys.stderr.write(f"warning: {message}\n")


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; return its exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.ERROR, format="%(levelname)s: %(message)s"
    )
    warnings.showwarning = _warning_line
    try:
        return int(args.run(args) or 0)
    except ToolkitError as error:
        sys.stderr.write(f"error: {error}\n")
        return EXIT_FAILURE
    except OSError as error:  # an output path that cannot be written
        where = f": {error.filename}" if error.filename else ""
        sys.stderr.write(f"error: {error.strerror or error}{where}\n")
        return EXIT_FAILURE
    except KeyboardInterrupt:
        sys.stderr.write("error: interrupted\n")
        return 130
    except BrokenPipeError:
        return 0
