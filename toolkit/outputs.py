"""What the toolkit may write into a folder or file a user names, and how: nothing lost.

The rule: **the toolkit never deletes or overwrites a file it did not write.**

Folders (``run``'s output folder, each run of ``demo``) — :class:`OutputFolder`:

- A folder is *ours* when it holds the marker file :data:`MARKER`, which lists every file
  the toolkit wrote there with its size and SHA-256. A missing or empty folder may be used;
  a folder holding anything else is refused with one line, before any simulation.
- An earlier output of ours is replaced only with ``force``, and then only the files on its
  list, each only if it is still byte-identical to what we wrote (a file changed since is
  refused). Files a user added to our folder are never touched.
- Outputs are written into a hidden staging folder inside the target
  (``.planar-toolkit-staging-*``) and committed under an exclusive lock on the target, so
  the folder holds a complete run or none: two runs into one folder are serialised, the
  second replaces the first whole (``force``) or fails with one line. The commit writes its
  intent (the new marker) into the staging folder first, so a run killed mid-commit is
  completed by the next run; a staging folder whose run died before committing is removed
  by the next run (a staging folder is live while its process holds a lock on it).
- Nothing is removed with ``rmtree``: only files on our lists, our own staging folders'
  files, and the folders we created, when they are empty.
- An existing folder keeps its permissions; folders we create get the usual
  ``0777 & ~umask``.

Single files (``view --out FILE``, ``demo``'s ``REPORT.md``) — :class:`OutputFile`: the
file carries its own mark, a last line ``<!-- written by planar-priority-toolkit; sha256
…: HEX -->`` over the bytes above it. A missing or empty file may be written; our own
unchanged file is replaced only with ``force`` (its permissions are kept); any other file,
a symbolic link or a non-regular file is refused.

Locks are ``flock`` locks (Linux, macOS).
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import hashlib
import json
import logging
import os
import re
import secrets
import stat
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Literal

from toolkit.errors import OutputError
from toolkit.io_utils import write_bytes_atomic

logger = logging.getLogger(__name__)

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


# --- small helpers ------------------------------------------------------------------


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def is_plain_name(name: str) -> bool:
    """Whether ``name`` is one file name the toolkit may list (no path, not ours)."""
    return (
        bool(_PLAIN.match(name))
        and name not in (".", "..", MARKER, _STAGING_TAG)
        and not name.startswith(STAGING_PREFIX)
    )


def _lstat(path: Path) -> os.stat_result | None:
    try:
        return path.lstat()
    except FileNotFoundError:
        return None


@contextlib.contextmanager
def _locked(folder: Path) -> Iterator[None]:
    """Hold an exclusive ``flock`` on ``folder`` (serialises the toolkit's commits)."""
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _check_parents(path: Path) -> None:
    """Refuse a path whose nearest existing ancestor is not a folder."""
    parent = path.parent
    while _lstat(parent) is None and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        kind = "a file" if parent.is_file() else "not a folder"
        raise OutputError(f"cannot create {path}: {parent} is {kind}", path)


def _make_folders(folder: Path) -> list[Path]:
    """Create ``folder`` and its missing parents; return those created, outermost first."""
    missing = []
    current = folder
    while _lstat(current) is None:
        missing.append(current)
        current = current.parent
    created = []
    for path in reversed(missing):
        try:
            os.mkdir(path)
        except FileExistsError:
            continue  # made by a concurrent run meanwhile: not ours
        created.append(path)
    return created


def _remove_empty(folders: list[Path]) -> None:
    """Remove the folders we created, innermost first, where they are still empty."""
    for path in reversed(folders):
        try:
            os.rmdir(path)
        except OSError:
            return


# --- markers ------------------------------------------------------------------------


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


# --- the state of a folder ------------------------------------------------------------


@dataclass(frozen=True)
class FolderState:
    """What a folder holds, as far as the toolkit is concerned.

    Attributes:
        kind: ``"missing"``, ``"empty"`` (nothing but our staging folders), ``"ours"`` (a
            valid marker) or ``"foreign"`` (anything else).
        files: The files our marker lists (``"ours"`` only).
        others: Entries that are not ours (the user's), sorted.
        reason: Why a ``"foreign"`` folder is not ours.
        what: What our marker says the output is (``"ours"`` only).
    """

    kind: Literal["missing", "empty", "ours", "foreign"]
    files: dict[str, OwnedFile]
    others: tuple[str, ...]
    reason: str = ""
    what: str = ""


def _is_staging(folder: Path, name: str) -> bool:
    """Whether ``folder/name`` is a staging folder of ours.

    It is when named so and tagged inside, or empty (killed between creation and tag).
    """
    if not name.startswith(STAGING_PREFIX):
        return False
    path = folder / name
    info = _lstat(path)
    if info is None or not stat.S_ISDIR(info.st_mode):
        return False
    tag = _lstat(path / _STAGING_TAG)
    return (tag is not None and stat.S_ISREG(tag.st_mode)) or not os.listdir(path)


def inspect_folder(folder: Path) -> FolderState:
    """Read what ``folder`` holds (nothing is changed)."""
    info = _lstat(folder)
    if info is None:
        return FolderState("missing", {}, ())
    if not stat.S_ISDIR(info.st_mode):
        return FolderState("foreign", {}, (), "it is not a folder")
    entries = os.listdir(folder)
    others = sorted(e for e in entries if e != MARKER and not _is_staging(folder, e))
    if MARKER not in entries:
        if others:
            return FolderState(
                "foreign", {}, tuple(others), "it holds files the toolkit did not write"
            )
        return FolderState("empty", {}, ())
    marker = _read_marker(folder / MARKER)
    if isinstance(marker, str):
        return FolderState("foreign", {}, tuple(others), marker)
    files, what = marker
    return FolderState("ours", files, tuple(e for e in others if e not in files), what=what)


def _shown(names: Iterable[str], most: int = 3) -> str:
    names = list(names)
    shown = ", ".join(names[:most])
    return shown + (f" and {len(names) - most} more" if len(names) > most else "")


def check_folder(
    folder: Path, force: bool, names: Iterable[str] = (), concurrent: bool = False
) -> FolderState:
    """The state of ``folder``, or :class:`OutputError` if outputs ``names`` may not go there.

    Args:
        folder: The output folder.
        force: Whether an earlier output of ours may be replaced.
        names: The files about to be written.
        concurrent: The check at commit time (another run may have committed meanwhile).

    Raises:
        OutputError: A folder that is not ours and not empty; ours without ``force``; a
            file of ours changed since we wrote it; a user's file where an output goes.
    """
    state = inspect_folder(folder)
    if state.kind in ("missing", "empty"):
        return state
    if state.kind == "foreign":
        listed = f" ({_shown(state.others)})" if state.others else ""
        raise OutputError(
            f"{folder} is not the toolkit's output folder: {state.reason}{listed}; nothing was "
            "written (choose a new or empty folder with --out)",
            folder,
        )
    if not force:
        held = (
            f"received the {state.what} of another process while this one ran"
            if concurrent
            else f"holds an earlier {state.what} of the toolkit"
        )
        raise OutputError(
            f"{folder} {held}; pass --force to replace its files (only those: files you "
            "added stay), or choose another --out",
            folder,
        )
    for name, owned in state.files.items():
        if _unchanged(folder / name, owned) is False:
            raise OutputError(
                f"{folder / name} was changed after the toolkit wrote it; nothing was written "
                "(move it away, or choose another --out)",
                folder,
            )
    clash = sorted(set(names) & set(state.others))
    if clash:
        raise OutputError(
            f"{folder / clash[0]} is not the toolkit's file and an output of that name goes "
            "there; nothing was written (move it away, or choose another --out)",
            folder,
        )
    return state


# --- staging folders ------------------------------------------------------------------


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


def recover(folder: Path) -> None:
    """Finish or remove the stale staging folders of killed runs in ``folder``.

    Call with ``folder``'s lock held. A stale staging folder with its intent written is
    committed (the run was killed mid-commit); one without is removed.
    """
    for entry in sorted(os.listdir(folder)):
        staging = folder / entry
        if not _is_staging(folder, entry) or not _is_stale(staging):
            continue
        if (staging / MARKER).is_file():
            state = inspect_folder(folder)
            logger.info("completing the commit of a killed run in %s", folder)
            _apply(staging, folder, state.files if state.kind == "ours" else {})
        else:
            logger.info("removing the staging folder of a killed run: %s", staging)
            _discard_staging(staging)


# --- output folders ---------------------------------------------------------------------


class OutputFolder:
    """Write one output into a folder, whole or not at all, and only where we may.

    ``with OutputFolder(folder, force, names) as out:`` checks the folder (see
    :func:`check_folder`), creating it when missing, and gives a staging folder
    (``out.staging``) to write every output file into; :meth:`commit` moves them into place.
    Leaving the block without committing removes the staging folder and the folders it
    created (when empty).

    Args:
        folder: The output folder (resolved; created when missing).
        force: Whether an earlier output of ours may be replaced.
        names: The files the output will have, checked before anything is written.
        what: What the output is, for the marker and messages (``"run"``).
    """

    def __init__(
        self, folder: str | Path, force: bool = False, names: Iterable[str] = (), what: str = "run"
    ) -> None:
        self.folder = Path(folder).resolve()
        self.force = force
        self.names = tuple(names)
        self.what = what
        self.committed = False
        self._created: list[Path] = []
        self._staging: Path | None = None
        self._fd: int | None = None

    @property
    def staging(self) -> Path:
        """The staging folder to write the outputs into."""
        if self._staging is None:
            raise RuntimeError("OutputFolder is used outside its with block")
        return self._staging

    def __enter__(self) -> OutputFolder:
        _check_parents(self.folder)
        if self.folder.exists() and not self.folder.is_dir():
            raise OutputError(f"{self.folder} exists and is not a folder", self.folder)
        self._created = _make_folders(self.folder)
        try:
            with _locked(self.folder):
                recover(self.folder)
                check_folder(self.folder, self.force, self.names)
                self._staging = _staging_name(self.folder)  # known before it exists
                self._fd = _writable_staging(self._staging)
        except BaseException:
            self._abandon()
            raise
        return self

    def _abandon(self) -> None:
        """Remove our staging folder (however far its creation got) and created folders."""
        if self._staging is not None and _lstat(self._staging) is not None:
            _discard_staging(self._staging)
        _remove_empty(self._created)

    def commit(self) -> list[str]:
        """Move the staged files into the folder, with the marker listing them.

        Returns:
            The names of the files written, sorted.

        Raises:
            OutputError: Something that is not a plain file was staged, or the folder
                changed meanwhile so that this output may not go there (see
                :func:`check_folder` with ``concurrent=True``).
        """
        staging = self.staging
        names = sorted(e for e in os.listdir(staging) if e != _STAGING_TAG)
        for name in names:
            info = _lstat(staging / name)
            if not is_plain_name(name) or info is None or not stat.S_ISREG(info.st_mode):
                raise OutputError(f"{staging / name}: an output must be a plain file", staging)
        new = {name: _owned(staging / name) for name in names}
        with _locked(self.folder):
            state = check_folder(self.folder, self.force, names, concurrent=True)
            write_bytes_atomic(staging / MARKER, _marker_bytes(new, self.what))  # the intent
            try:
                _apply(staging, self.folder, state.files)
            except OutputError:
                (staging / MARKER).unlink()  # nothing was changed: withdraw the intent
                raise
            except BaseException:
                _apply(staging, self.folder, state.files)  # interrupted: finish the commit
                raise
            finally:
                self.committed = _lstat(staging) is None
        return names

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        try:
            if self._staging is not None and _lstat(self._staging) is not None:
                _discard_staging(self._staging)
            if not self.committed:
                _remove_empty(self._created)
        finally:
            if self._fd is not None:
                os.close(self._fd)
                self._fd = None


# --- single files ---------------------------------------------------------------------------


def marked(data: bytes) -> bytes:
    """``data`` with our mark appended: a last line (an HTML/Markdown comment) over its digest."""
    if not data.endswith(b"\n"):
        data += b"\n"
    digest = hashlib.sha256(data).hexdigest()
    return data + f"<!-- written by {WRITER}; sha256 of the bytes above: {digest} -->\n".encode()


def _is_marked(path: Path, info: os.stat_result) -> bool:
    if info.st_size > _MARKED_MAX_BYTES:
        return False
    data = path.read_bytes()
    cut = data.rfind(b"<!-- written by ")
    match = _MARK.match(data, cut) if cut >= 0 else None
    return match is not None and hashlib.sha256(data[:cut]).hexdigest() == match.group(1).decode()


def check_file(path: Path, force: bool) -> os.stat_result | None:
    """The ``lstat`` of a file we may write (None: it is missing), or :class:`OutputError`.

    Raises:
        OutputError: A symbolic link, not a regular file, a file the toolkit did not write
            (or changed since), or our own file without ``force``.
    """
    _check_parents(path)
    info = _lstat(path)
    if info is None or (stat.S_ISREG(info.st_mode) and info.st_size == 0):
        return info
    if stat.S_ISLNK(info.st_mode) or not stat.S_ISREG(info.st_mode):
        kind = "a symbolic link" if stat.S_ISLNK(info.st_mode) else "not a regular file"
        raise OutputError(f"{path} is {kind}; nothing was written (choose another --out)", path)
    if not _is_marked(path, info):
        raise OutputError(
            f"{path} exists and the toolkit did not write it (or it was changed since); nothing "
            "was written (choose another --out)",
            path,
        )
    if not force:
        raise OutputError(
            f"{path} holds an earlier output of the toolkit; pass --force to replace it", path
        )
    return info


class OutputFile:
    """Write one file whole or not at all, marked as ours, only where we may.

    ``with OutputFile(path, force) as out:`` checks the file (see :func:`check_file`);
    write it at ``out.staging`` (in a staging folder beside it); :meth:`commit` marks it and
    moves it into place. A replaced file's permissions are kept.
    """

    def __init__(self, path: str | Path, force: bool = False) -> None:
        path = Path(path)
        self.path = path.parent.resolve() / path.name
        self.force = force
        self._folder: OutputFolder | None = None

    @property
    def staging(self) -> Path:
        """Where to write the file before :meth:`commit`."""
        if self._folder is None:
            raise RuntimeError("OutputFile is used outside its with block")
        return self._folder.staging / self.path.name

    def __enter__(self) -> OutputFile:
        if not is_plain_name(self.path.name):
            raise OutputError(f"{self.path}: not a file name the toolkit may write", self.path)
        check_file(self.path, self.force)
        self._folder = _ParentFolder(self.path.parent)
        self._folder.__enter__()
        return self

    def commit(self) -> Path:
        """Mark the staged file and move it into place (under the folder's lock)."""
        staged = self.staging
        if not staged.is_file():
            raise OutputError(f"{self.path}: nothing was staged", self.path)
        write_bytes_atomic(staged, marked(staged.read_bytes()))
        with _locked(self.path.parent):
            info = check_file(self.path, self.force)
            if info is not None:
                os.chmod(staged, stat.S_IMODE(info.st_mode))
            os.replace(staged, self.path)
        return self.path

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        if self._folder is not None:
            self._folder.__exit__(kind, error, trace)


class _ParentFolder(OutputFolder):
    """The folder a single file goes into: any folder (not owned), created when missing."""

    def __init__(self, folder: Path) -> None:
        super().__init__(folder, force=True, what="file")

    def __enter__(self) -> OutputFolder:
        _check_parents(self.folder)
        self._created = _make_folders(self.folder)
        try:
            with _locked(self.folder):
                recover(self.folder)
                self._staging = _staging_name(self.folder)
                self._fd = _writable_staging(self._staging)
        except BaseException:
            self._abandon()
            raise
        return self


def write_file(path: str | Path, data: bytes, force: bool = False) -> Path:
    """Write ``data`` (marked) to ``path`` by the single-file rule; see :class:`OutputFile`."""
    with OutputFile(path, force) as out:
        write_bytes_atomic(out.staging, data)
        return out.commit()


__all__ = [
    "MARKER",
    "STAGING_PREFIX",
    "WRITER",
    "FolderState",
    "OutputFile",
    "OutputFolder",
    "OwnedFile",
    "check_file",
    "check_folder",
    "inspect_folder",
    "is_plain_name",
    "marked",
    "recover",
    "write_file",
]
