"""Whether a control step may take the fused C++ step, or runs the Python implementation.

The Python implementation (Pinocchio's and coal's Python bindings and numpy) is the one
general implementation of every quantity; the fused step (:mod:`toolkit.compiled.fused`) is
the one compiled unit, held to it. :func:`reference_path` switches the fused step off for a
block (the benchmarks time both side by side with it, the tests compare them), and so does
the environment variable :data:`REFERENCE_VARIABLE` for a whole process.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager

#: Set to ``1`` to run every control step on the Python implementation.
REFERENCE_VARIABLE = "TOOLKIT_REFERENCE_PATH"

#: Depth of nested :func:`reference_path` blocks, and the environment's choice.
_reference_depth = 0
_reference_by_environment = os.environ.get(REFERENCE_VARIABLE, "") == "1"


def reference_active() -> bool:
    """Whether the fused step is off (inside :func:`reference_path`, or by the environment)."""
    return bool(_reference_depth or _reference_by_environment)


@contextmanager
def reference_path() -> Iterator[None]:
    """Run the block on the Python implementation, the fused step off.

    Nestable; not thread-local.
    """
    global _reference_depth
    _reference_depth += 1
    try:
        yield
    finally:
        _reference_depth -= 1
