"""Kinematics and dynamics of a state: Pinocchio behind one caching object."""

from toolkit.kinematics.configuration import Configuration

__all__ = ["Configuration"]
