"""Moved to :mod:`toolkit.bench.sweep` (this path warns, for one release)."""

from toolkit.deprecations import alias_moved_module

_moved = alias_moved_module(__spec__.name)
