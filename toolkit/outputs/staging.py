"""Staging folders: outputs are written there, then committed into place (or recovered)."""

from __future__ import annotations

import contextlib
import errno
import fcntl
import logging
import os
import secrets
import stat
from collections.abc import Iterable
from pathlib import Path

from toolkit.errors import OutputError
from toolkit.outputs.files import _lstat
from toolkit.outputs.markers import (
    _STAGING_TAG,
    MARKER,
    STAGING_PREFIX,
    WRITER,
    OwnedFile,
    _read_marker,
    _unchanged,
)
from toolkit.outputs.ownership import _is_staging, inspect_folder

logger = logging.getLogger(__name__)


def _staging_name(folder: Path) -> Path:
    """A fresh name for a staging folder inside ``folder``."""
    return folder / f"{STAGING_PREFIX}{os.getpid()}-{secrets.token_hex(6)}"


def _new_staging(staging: Path) -> int:
    """Create the staging folder ``staging``; return the descriptor holding its lock."""
    os.mkdir(staging, 0o700)
    fd = os.open(staging, os.O_RDONLY | os.O_DIRECTORY)
    fcntl.flock(fd, fcntl.LOCK_EX)
    (staging / _STAGING_TAG).write_text(WRITER + "\n", encoding="utf-8")
    return fd


def _writable_staging(staging: Path) -> int:
    """:func:`_new_staging`, with a folder we cannot write into refused in one line."""
    folder = staging.parent
    try:
        return _new_staging(staging)
    except OSError as error:
        raise OutputError(
            f"cannot write into {folder} ({error.strerror or error}); nothing was written",
            folder,
        ) from None


def _discard_staging(staging: Path) -> None:
    """Remove a staging folder of ours: its regular files, then the folder if empty."""
    if not (staging / _STAGING_TAG).is_file():
        with contextlib.suppress(OSError):
            os.rmdir(staging)  # untagged: removed only when empty, else left alone
        return
    for entry in os.listdir(staging):
        path = staging / entry
        info = _lstat(path)
        if entry != _STAGING_TAG and info is not None and stat.S_ISREG(info.st_mode):
            path.unlink()
    (staging / _STAGING_TAG).unlink()
    try:
        os.rmdir(staging)
    except OSError:
        logger.warning("left %s in place: it holds more than the toolkit's files", staging)


def _is_stale(staging: Path) -> bool:
    """Whether no process holds the staging folder's lock (its run died)."""
    try:
        fd = os.open(staging, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as error:
        if error.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            return False
        raise
    finally:
        os.close(fd)
    return True


def _conflicts(
    staging: Path, folder: Path, new: dict[str, OwnedFile], old: dict[str, OwnedFile]
) -> list[str]:
    """Targets that are neither missing, nor ours as listed (old), nor already the new file."""
    return [
        name
        for name, owned in new.items()
        if _lstat(staging / name) is not None
        and _lstat(folder / name) is not None
        and not (name in old and _unchanged(folder / name, old[name]))
        and not _unchanged(folder / name, owned)
    ]


def _apply(staging: Path, folder: Path, old: dict[str, OwnedFile]) -> None:
    """Commit a staging folder whose intent (its marker) is written; idempotent.

    Checks every target first (nothing is changed when one is not ours), then removes our
    old files that the new output does not have, moves every staged file into place, then
    the marker, and removes the staging folder.

    Raises:
        OutputError: A target that is not ours appeared (nothing was changed).
    """
    marker = _read_marker(staging / MARKER)
    if isinstance(marker, str):
        raise OutputError(f"{staging}: {marker}", staging)
    new, _ = marker
    clash = _conflicts(staging, folder, new, old)
    if clash:
        raise OutputError(
            f"{folder / clash[0]} is not the toolkit's file (it appeared or changed while the "
            "output was written); nothing was replaced",
            folder,
        )
    for name, owned in old.items():
        if name not in new and _unchanged(folder / name, owned):
            (folder / name).unlink()
    for name in new:
        if _lstat(staging / name) is not None:  # else moved before an interruption
            os.replace(staging / name, folder / name)
    os.replace(staging / MARKER, folder / MARKER)
    _discard_staging(staging)


def recover(folder: Path, own: Iterable[str] = ()) -> None:
    """Finish or remove the stale staging folders of killed runs in ``folder``.

    Call with ``folder``'s lock held. A stale staging folder with its intent written is
    committed (the run was killed mid-commit); one without is removed. ``own``: sub-folders
    the caller manages (see :func:`~toolkit.outputs.ownership.inspect_folder`).
    """
    for entry in sorted(os.listdir(folder)):
        staging = folder / entry
        if not _is_staging(folder, entry) or not _is_stale(staging):
            continue
        if (staging / MARKER).is_file():
            state = inspect_folder(folder, own)
            logger.info("completing the commit of a killed run in %s", folder)
            _apply(staging, folder, state.files if state.kind == "ours" else {})
        else:
            logger.info("removing the staging folder of a killed run: %s", staging)
            _discard_staging(staging)
