"""The command line, one module per command."""

from toolkit.cli.main import main

__all__ = ["main"]
