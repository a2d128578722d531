"""Moved to :mod:`toolkit.bench.peers` (this path warns, for one release)."""

from toolkit.deprecations import alias_moved_module

_moved = alias_moved_module(__spec__.name)
