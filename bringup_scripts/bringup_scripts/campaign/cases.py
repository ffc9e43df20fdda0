"""A campaign's cases: each a merged scenario, its resolved parameters and their key; and
one case run through the in-process runner into its result row.

A case depends on its resolved parameters only (the sea's seed is one of them), so a row
is the same bit for bit wherever and with whatever else it runs.
"""

import copy
import hashlib
import importlib
import json
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import yaml
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS
from controllers_pkg.controller_core import controller_parameters
from recording_pkg.analysis.metrics import (
    SHIP_DOFS,
    effort_limits,
    effort_rms,
    ship_motion_metrics,
    tip_error_metrics,
    torque_metrics,
)
from recording_pkg.analysis.run_series import RunSeries, Series
from recording_pkg.run_file.run_metadata import RECORD_NAME
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
from shipsim_common.errors import ConfigurationError

from bringup_scripts.campaign.campaign_file import CONTROLLER, DURATION, SEA_STATE_OVERRIDDEN, Campaign
from bringup_scripts.inprocess_runner import InProcessGraph, RunResult, node_values

PACKAGES = (
    "shipsim_common",
    "ship_motion_pkg",
    "arm_dynamics_pkg",
    "controllers_pkg",
    "recording_pkg",
    "bringup_scripts",
)
# The parameters every row names, swept or not (the report's axes among them).
PARAMETER_COLUMNS = (
    "controller",
    "vessel",
    "sea_state",
    "significant_wave_height",
    "wave_period",
    "wave_heading",
    "ship_speed",
    "seed",
    "duration",
)
OK, STOPPED, FAILED = "ok", "stopped", "failed"


@lru_cache(maxsize=1)
def code_version() -> str:
    """A digest of the packages' files as imported here (sources and package data; not the
    compiled step, which gives the Python path's bits): any change of code makes new keys."""
    digest = hashlib.sha256()
    for package in PACKAGES:
        folder = Path(importlib.import_module(package).__file__).parent
        for path in sorted(folder.rglob("*")):
            if path.is_file() and "__pycache__" not in path.parts and path.suffix not in (".pyc", ".so"):
                digest.update(f"{package}/{path.relative_to(folder).as_posix()}\0".encode())
                digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


@dataclass(frozen=True)
class Case:
    """Case `index` of a campaign: its axis values, merged scenario, resolved parameters
    ({section: {parameter: value}}) and key; `record`, the MCAP path to write or None."""

    index: int
    values: dict
    scenario: dict
    controller: str
    duration: float
    parameters: dict
    key: str
    record: str | None = None

    @property
    def label(self) -> str:
        return f"case {self.index} ({', '.join(f'{k}={v}' for k, v in self.values.items())})"


def merged_scenario(campaign: Campaign, values: dict) -> dict:
    """The base scenario with the axis `values` set in their sections."""
    scenario = copy.deepcopy(campaign.base)
    for name, value in values.items():
        axis = campaign.axes[name]
        if name == CONTROLLER:
            scenario.setdefault("simulator", {})["active_controller"] = value
        elif axis.section is not None:
            scenario.setdefault(axis.section, {})[axis.parameter] = value
    return scenario


def resolved_parameters(scenario: dict, controller: str) -> dict:
    """{section: parameters} as the sea_state, simulator and controller nodes resolve them."""
    return {
        "sea_state": node_values(scenario, "sea_state", SEA_STATE_PARAMETERS),
        "simulator": node_values(scenario, "simulator", SIMULATOR_PARAMETERS),
        controller: node_values(scenario, controller, controller_parameters(controller)),
    }


def case_key(parameters: dict, duration: float) -> str:
    """The key of a case's results: its resolved parameters, duration and the code version."""
    text = json.dumps(
        {"parameters": parameters, "duration": duration, "code": code_version()}, sort_keys=True
    )
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def campaign_cases(campaign: Campaign, record_folder: Path | None = None) -> list[Case]:
    """Every case of `campaign` resolved and keyed; ConfigurationError (one line, naming the
    case and the parameter) for one that no node would accept, before anything runs."""
    cases, first = [], {}
    for index, values in enumerate(campaign.points):
        scenario = merged_scenario(campaign, values)
        duration = values.get(DURATION, campaign.duration)
        try:
            if duration is None:
                duration = float(scenario.get("simulator", {}).get("duration") or 0) or None
            if duration is None:
                raise ConfigurationError(
                    "no duration: give 'duration' (or a duration axis) or a scenario with one"
                )
            controller = scenario.get("simulator", {}).get("active_controller", "pd")
            parameters = resolved_parameters(scenario, controller)
            sea = parameters["sea_state"]
            ignored = [n for n in SEA_STATE_OVERRIDDEN if n in values and sea["sea_state"] >= 0]
            if ignored and campaign.axes[ignored[0]].section == "sea_state":
                raise ConfigurationError(
                    f"axis '{ignored[0]}' has no effect while sea_state is {sea['sea_state']} "
                    "(set sea_state: -1 to give the height and period)"
                )
        except ConfigurationError as error:
            raise ConfigurationError(f"case {index} {values}: {error}") from None
        key = case_key(parameters, duration)
        name = f"case_{first.setdefault(key, index):04d}_{key}.mcap"  # a repeated case shares its file
        record = None if record_folder is None else str(record_folder / name)
        cases.append(Case(index, values, scenario, controller, duration, parameters, key, record))
    return cases


# --- one case -----------------------------------------------------------------------------


def run_series(result: RunResult, scenario: dict, urdf: str) -> RunSeries:
    """The RunSeries the analysis would load from this run's MCAP: tip, deck pose and joint
    states at the simulator's states, the applied effort over its steps."""
    t = result.t
    return RunSeries(
        path="",
        truncated=None,
        metadata={RECORD_NAME: {"parameters": yaml.safe_dump(scenario, sort_keys=True)}},
        counts={},
        tip_deck=Series(t, result.tip_deck),
        tip_world=Series(t, result.tip_world),
        deck_position=Series(t, result.deck_pose[:, :3]),
        deck_orientation=Series(t, result.deck_pose[:, 3:]),
        joint_effort=Series(t[: len(result.effort)], result.effort, list(result.joint_names)),
        joint_position=Series(t, result.q, list(result.joint_names)),
        robot_description=urdf,
    )


def _missing(value):
    return float("nan") if value is None else float(value)


def result_metrics(result: RunResult, scenario: dict, urdf: str) -> dict:
    """The metric columns of a run (recording_pkg.analysis.metrics on its series)."""
    series = run_series(result, scenario, urdf)
    row = {}
    tip = tip_error_metrics(series)
    for frame in ("deck", "world"):
        entry = tip.get(frame, {})
        for direction in ("horizontal", "vertical"):
            for stat in ("rms", "max"):
                row[f"tip_{frame}_{direction}_{stat}_m"] = _missing(entry.get(direction, {}).get(f"{stat}_m"))
        # |e|² = e_h² + e_v² at every sample, so the 3-D RMS follows from the two.
        row[f"tip_{frame}_rms_m"] = math.hypot(
            row[f"tip_{frame}_horizontal_rms_m"], row[f"tip_{frame}_vertical_rms_m"]
        )
    for joint, entry in torque_metrics(series.joint_effort, effort_limits(urdf)).items():
        row[f"torque_{joint}_rms_Nm"] = entry["rms_Nm"]
        row[f"torque_{joint}_peak_Nm"] = entry["peak_Nm"]
        row[f"torque_{joint}_peak_share_of_limit"] = _missing(entry.get("peak_share_of_limit"))
    row["effort_rms_Nm"] = _missing(effort_rms(series.joint_effort))
    row["steps"] = int(len(result.effort))
    row["saturated_steps"] = int(np.count_nonzero(result.saturated))
    row["watchdog_steps"] = int(np.count_nonzero(result.source == "watchdog"))
    motion = ship_motion_metrics(series)
    for dof in SHIP_DOFS:
        entry = motion.get(dof, {})
        for stat in ("std", "significant_double_amplitude", "peak_period_s"):
            row[f"ship_{dof}_{stat}"] = _missing(entry.get(stat))
    return row


def parameter_columns(case: Case) -> dict:
    """The row's parameter columns: the usual ones and every axis of the case."""
    sea = case.parameters["sea_state"]
    row = {"controller": case.controller, "duration": case.duration}
    row.update({name: sea[name] for name in PARAMETER_COLUMNS if name in sea})
    row["wave_heading_deg"] = math.degrees(sea["wave_heading"])
    for name, value in case.values.items():
        row.setdefault(name, value)
    return row


def failed_row(case: Case, error: str) -> dict:
    """The row of a case that gave no metrics: its parameters and `error` (one line)."""
    row = {
        "key": case.key,
        "case": case.index,
        "status": FAILED,
        "error": error.splitlines()[0] if error else "",
    }
    row.update(parameter_columns(case))
    row["code_version"] = code_version()
    return row


def run_case(case: Case) -> dict:
    """The result row of `case`: status ('ok', 'stopped' early by the simulator, 'failed'
    with its error), parameters and metrics. Never raises for a failing case."""
    row = {"key": case.key, "case": case.index, "status": OK, "error": ""}
    row.update(parameter_columns(case))
    try:
        graph = InProcessGraph(case.scenario)
        result = graph.run(case.duration, record=case.record, overwrite=True)
        row.update(result_metrics(result, case.scenario, graph.simulation.arm.urdf))
        if result.stopped:
            row["status"], row["error"] = STOPPED, result.stopped
    except Exception as error:  # recorded in the table; the campaign goes on
        return failed_row(case, f"{type(error).__name__}: {error}")
    row["code_version"] = code_version()
    return row
