"""Analyses of an arm: manipulability maxima."""

from toolkit.analysis.manipulability import (
    ManipulabilityMaximum,
    maximum_manipulability,
    maximum_manipulability_at,
)

__all__ = ["ManipulabilityMaximum", "maximum_manipulability", "maximum_manipulability_at"]
