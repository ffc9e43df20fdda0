"""Analysis of runs: time series (run_series), metrics, the report; `analyze` is the
command (analysis.command, not imported here so that `python -m` runs it cleanly)."""

from recording_pkg.analysis.metrics import run_metrics
from recording_pkg.analysis.run_series import RunSeries, load_run_series

__all__ = ["RunSeries", "load_run_series", "run_metrics"]
