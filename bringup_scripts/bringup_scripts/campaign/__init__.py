"""Campaigns: sweeps of the in-process runner over sea states, headings, speeds, vessels,
controllers and seeds, on every core or a Ray cluster, with operability results."""

from bringup_scripts.campaign.campaign_file import Campaign, axis, load_campaign
from bringup_scripts.campaign.cases import Case, campaign_cases, code_version, failed_row, run_case
from bringup_scripts.campaign.engines import LocalEngine, RayEngine, WorkerDied, make_engine
from bringup_scripts.campaign.operability import polar_grid, write_report
from bringup_scripts.campaign.results import ResultStore, read_rows
from bringup_scripts.campaign.sweep import CampaignRun, run_campaign

__all__ = [
    "Campaign",
    "CampaignRun",
    "Case",
    "LocalEngine",
    "RayEngine",
    "ResultStore",
    "WorkerDied",
    "axis",
    "campaign_cases",
    "code_version",
    "failed_row",
    "load_campaign",
    "make_engine",
    "polar_grid",
    "read_rows",
    "run_campaign",
    "run_case",
    "write_report",
]
