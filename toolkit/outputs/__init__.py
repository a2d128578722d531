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

from toolkit.outputs.markers import MARKER, STAGING_PREFIX, WRITER, OwnedFile, is_plain_name
from toolkit.outputs.output_folder import OutputFolder
from toolkit.outputs.ownership import FolderState, check_folder, inspect_folder
from toolkit.outputs.single_file import OutputFile, check_file, marked, write_file
from toolkit.outputs.staging import recover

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
