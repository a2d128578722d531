"""Capture what the C++ parsers print, at the file-descriptor level.

urdfdom (behind ``pin.buildModelFromXML`` and ``pin.buildGeomFromUrdfString``) reports
through console_bridge, which writes straight to file descriptor 2: Python's
``sys.stderr`` never sees it and cannot silence it. :func:`native_stderr` points
descriptor 2 at a temporary file for the duration of a call and hands back what was
written, so that the loader can turn what matters into an error message or a warning and
nothing reaches the user's terminal. Every place the toolkit lets Pinocchio read XML runs
inside it.

Descriptor 2 is process-wide: output of other threads during the call is captured too. No
Python logging or warning may be emitted inside the block (it would be captured as well);
the loader emits them after the block closes.
"""

from __future__ import annotations

import ctypes
import os
import re
import sys
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

#: A console_bridge source-location line (``at line 262 in …/model.cpp``), noise for users.
_LOCATION = re.compile(r"^\s*at line \d+ in ")
#: The level prefix console_bridge puts on a message (``Error:   …``).
_LEVEL = re.compile(r"^\s*(Error|Warning|Info|Debug):\s*")
#: Descriptor 2 is process-wide: one redirection at a time (threads loading models at once
#: would otherwise save and restore each other's redirections and lose the real stderr).
_REDIRECTING = threading.RLock()


@dataclass
class CapturedStderr:
    """What native code wrote to file descriptor 2 inside :func:`native_stderr`.

    Attributes:
        text: The raw bytes, decoded as UTF-8 (undecodable bytes replaced); filled in
            when the block exits.
    """

    text: str = field(default="")

    @property
    def messages(self) -> list[str]:
        """The messages, one per entry, without console_bridge's level and location lines."""
        messages = []
        for line in self.text.splitlines():
            if not line.strip() or _LOCATION.match(line):
                continue
            messages.append(_LEVEL.sub("", line).strip())
        return messages


def _flush_c_streams() -> None:
    """Flush C stdio buffers, so that buffered native output lands inside the capture."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # pragma: no cover - no C library to flush
        pass


@contextmanager
def native_stderr() -> Iterator[CapturedStderr]:
    """Redirect file descriptor 2 to a temporary file; yield what was written to it.

    The captured text is available on the yielded record once the block has exited (also
    when it exits with an exception). When descriptor 2 cannot be duplicated (it is
    closed), nothing is redirected and the record stays empty.
    """
    captured = CapturedStderr()
    with _REDIRECTING:
        try:
            sys.stderr.flush()
        except (OSError, ValueError, AttributeError):  # a closed or missing sys.stderr
            pass
        try:
            saved = os.dup(2)
        except OSError:
            yield captured
            return
        with tempfile.TemporaryFile() as sink:
            try:
                os.dup2(sink.fileno(), 2)
                yield captured
            finally:
                _flush_c_streams()
                os.dup2(saved, 2)
                os.close(saved)
                sink.seek(0)
                captured.text = sink.read().decode("utf-8", errors="replace")
