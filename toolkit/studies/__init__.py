"""Parameter studies: sweep files, their variants, a Dask engine, the table and figures."""

from toolkit.studies.engine import Progress, SweepOutcome, open_client, run_sweep
from toolkit.studies.evaluate import run_variant
from toolkit.studies.figures import write_figures
from toolkit.studies.spec import (
    Axis,
    SweepError,
    SweepSpec,
    load_sweep,
    parse_sweep,
    shipped_sweeps,
)
from toolkit.studies.table import Journal, read_table
from toolkit.studies.variants import Variant, resolve, scenario_hash

__all__ = [
    "Axis",
    "Journal",
    "Progress",
    "SweepError",
    "SweepOutcome",
    "SweepSpec",
    "Variant",
    "load_sweep",
    "open_client",
    "parse_sweep",
    "read_table",
    "resolve",
    "run_sweep",
    "run_variant",
    "scenario_hash",
    "shipped_sweeps",
    "write_figures",
]
