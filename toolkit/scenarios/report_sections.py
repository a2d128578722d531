"""Moved to :mod:`toolkit.demo`: each name warns, for one release (:mod:`toolkit.deprecations`)."""

from toolkit.deprecations import moved_names_getattr

__getattr__ = moved_names_getattr(__name__)
