"""One output written into a folder, whole or not at all, and only where the toolkit may."""

from __future__ import annotations

import os
import stat
from collections.abc import Iterable
from pathlib import Path
from types import TracebackType

from toolkit.errors import OutputError
from toolkit.io_utils import write_bytes_atomic
from toolkit.outputs.files import _check_parents, _locked, _lstat, _make_folders, _remove_empty
from toolkit.outputs.markers import _STAGING_TAG, MARKER, _marker_bytes, _owned, is_plain_name
from toolkit.outputs.ownership import check_folder
from toolkit.outputs.staging import (
    _apply,
    _discard_staging,
    _staging_name,
    _writable_staging,
    recover,
)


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
        own: Sub-folders the caller manages by rules of its own (a sweep's ``.sweep`` and
            ``runs``): real folders of those names are not the user's files.
    """

    def __init__(
        self,
        folder: str | Path,
        force: bool = False,
        names: Iterable[str] = (),
        what: str = "run",
        own: Iterable[str] = (),
    ) -> None:
        self.folder = Path(folder).resolve()
        self.force = force
        self.names = tuple(names)
        self.what = what
        self.own = tuple(own)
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
                recover(self.folder, self.own)
                check_folder(self.folder, self.force, self.names, own=self.own)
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
            state = check_folder(self.folder, self.force, names, concurrent=True, own=self.own)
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
