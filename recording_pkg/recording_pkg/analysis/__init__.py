"""Analysis of runs: time series (run_series), metrics, the report and the `analyze` command."""

from recording_pkg.analysis.command import analyze
from recording_pkg.analysis.metrics import run_metrics
from recording_pkg.analysis.run_series import RunSeries, load_run_series

__all__ = ["RunSeries", "analyze", "load_run_series", "run_metrics"]
