"""The marker of a folder the toolkit owns: which files it wrote, with size and SHA-256."""

from __future__ import annotations

import json
import re
import stat
from dataclasses import dataclass
from pathlib import Path

from toolkit.outputs.files import _lstat, _sha256

#: Who writes the outputs (in markers and marks).
WRITER = "planar-priority-toolkit"
#: The marker file of a folder the toolkit owns.
MARKER = ".planar-toolkit-output.json"
#: Name prefix of the toolkit's hidden staging folders.
STAGING_PREFIX = ".planar-toolkit-staging-"
#: A file inside every staging folder, saying it is the toolkit's.
_STAGING_TAG = ".planar-toolkit-staging"
#: Version of the marker's format.
_FORMAT = 1
#: Largest marker file read [bytes].
_MARKER_MAX_BYTES = 1 << 20
#: Largest single file checked for our mark [bytes].
_MARKED_MAX_BYTES = 1 << 30
_MARK = re.compile(
    rb"<!-- written by " + re.escape(WRITER.encode()) + rb"; sha256 of the bytes above: "
    rb"([0-9a-f]{64}) -->\n\Z"
)
#: Names listed in a marker: one plain path component.
_PLAIN = re.compile(r"^[^/\\\x00]{1,255}$")


def is_plain_name(name: str) -> bool:
    """Whether ``name`` is one file name the toolkit may list (no path, not ours)."""
    return (
        bool(_PLAIN.match(name))
        and name not in (".", "..", MARKER, _STAGING_TAG)
        and not name.startswith(STAGING_PREFIX)
    )


@dataclass(frozen=True)
class OwnedFile:
    """A file the toolkit wrote: its SHA-256 and size [bytes]."""

    sha256: str
    size: int


def _owned(path: Path) -> OwnedFile:
    return OwnedFile(_sha256(path), path.stat().st_size)


def _marker_bytes(files: dict[str, OwnedFile], what: str) -> bytes:
    data = {
        "written_by": WRITER,
        "format": _FORMAT,
        "what": what,
        "files": {name: {"sha256": f.sha256, "size": f.size} for name, f in sorted(files.items())},
    }
    return (json.dumps(data, indent=2) + "\n").encode("utf-8")


def _read_marker(path: Path) -> tuple[dict[str, OwnedFile], str] | str:
    """The files a marker lists and what it describes, or why it is not a valid marker."""
    info = _lstat(path)
    if info is None or not stat.S_ISREG(info.st_mode) or info.st_size > _MARKER_MAX_BYTES:
        return "its marker is not a regular file of a valid size"
    try:
        data = json.loads(path.read_bytes())
    except (OSError, UnicodeDecodeError, ValueError):
        return "its marker is not valid JSON"
    if not (
        isinstance(data, dict)
        and data.get("written_by") == WRITER
        and data.get("format") == _FORMAT
        and isinstance(data.get("files"), dict)
    ):
        return "its marker is not one the toolkit wrote"
    files: dict[str, OwnedFile] = {}
    for name, entry in data["files"].items():
        if not (
            isinstance(name, str)
            and is_plain_name(name)
            and isinstance(entry, dict)
            and isinstance(entry.get("sha256"), str)
            and re.fullmatch(r"[0-9a-f]{64}", entry["sha256"])
            and isinstance(entry.get("size"), int)
            and not isinstance(entry.get("size"), bool)
            and entry["size"] >= 0
        ):
            return "its marker lists an entry that is not a plain file name with a digest"
        files[name] = OwnedFile(entry["sha256"], entry["size"])
    what = data.get("what")
    return files, what if isinstance(what, str) else "output"


def _unchanged(path: Path, owned: OwnedFile) -> bool | None:
    """Whether the file at ``path`` is what we wrote (None: it is gone)."""
    info = _lstat(path)
    if info is None:
        return None
    return (
        stat.S_ISREG(info.st_mode) and info.st_size == owned.size and _sha256(path) == owned.sha256
    )
