"""Moved to :mod:`toolkit.bench.hqp` (this path warns, for one release)."""

from toolkit.deprecations import alias_moved_module

_moved = alias_moved_module(__spec__.name)

if __name__ == "__main__":  # python -m toolkit.solver.hqp_bench
    raise SystemExit(_moved.main())
