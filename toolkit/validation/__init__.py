"""Validation of the dynamics against the numbers printed in the thesis."""

from toolkit.validation.thesis_check import Comparison, compare, compare_all, format_table
from toolkit.validation.thesis_values import PRINTED, PrintedValue

__all__ = ["PRINTED", "Comparison", "PrintedValue", "compare", "compare_all", "format_table"]
