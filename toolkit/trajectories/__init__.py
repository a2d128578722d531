"""Desired tip trajectories."""

from toolkit.trajectories.straight_line import StraightLine, straight_line

__all__ = ["StraightLine", "straight_line"]
