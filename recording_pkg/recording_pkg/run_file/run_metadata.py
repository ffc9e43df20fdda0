"""What a run file says about how it was made (an MCAP metadata record, strings only).

Keys: `parameters` (YAML of the parameters given: the recorder's own, or a scenario's
for the in-process runner), `params_files` (each --params-file of the command line,
verbatim, so the scenario and its seed are in the file), `seed` (when a parameter or
params file names one), `command_line`, `package_versions` (YAML), `git_commit` and
`git_dirty` (of the working tree the packages come from; "unknown" outside git),
`start_time_utc`. `scenario_sections` reads the parameters back from these entries.
"""

import datetime
import importlib.metadata
import os
import shlex
import subprocess
from pathlib import Path

import yaml

RECORD_NAME = "shipsim_run"
SHARED_SECTION = "/**"  # a parameter file's keys for every node
PACKAGES = (
    "shipsim_common",
    "ship_motion_pkg",
    "arm_dynamics_pkg",
    "controllers_pkg",
    "recording_pkg",
    "bringup_scripts",
    "rclpy",
    "mcap",
    "mcap-ros2-support",
    "numpy",
    "scipy",
    "pin",
)


def package_versions():
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def git_state(folder=None):
    """(commit, dirty) of the git work tree holding `folder` (this package by default)."""
    folder = folder or Path(__file__).resolve().parent
    try:
        commit = subprocess.run(
            ["git", "-C", str(folder), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        status = subprocess.run(
            ["git", "-C", str(folder), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout
        return commit, "true" if status.strip() else "false"
    except (OSError, subprocess.SubprocessError):
        return "unknown", "unknown"


def params_files(argv):
    """{path: text} of every `--params-file PATH` in `argv` (unreadable ones say so)."""
    found = {}
    for flag, value in zip(argv, argv[1:]):
        if flag == "--params-file":
            try:
                found[value] = Path(value).read_text()
            except OSError as error:
                found[value] = f"# unreadable: {error.strerror}"
    return found


def _find_seed(tree):
    if isinstance(tree, dict):
        for key, value in tree.items():
            if key == "seed" and not isinstance(value, (dict, list)):
                return value
            found = _find_seed(value)
            if found is not None:
                return found
    return None


def describe_run(parameters=None, argv=None):
    """The metadata entries {str: str} for a run made with `parameters` and command line `argv`."""
    argv = list(argv or [])
    files = params_files(argv)
    seed = _find_seed(parameters or {})
    for text in files.values():
        if seed is None:
            try:
                seed = _find_seed(yaml.safe_load(text))
            except yaml.YAMLError:
                pass
    commit, dirty = git_state()
    return {
        "parameters": yaml.safe_dump(parameters or {}, sort_keys=True),
        "params_files": yaml.safe_dump(files, sort_keys=True) if files else "",
        "seed": "" if seed is None else str(seed),
        "command_line": shlex.join(argv),
        "package_versions": yaml.safe_dump(package_versions(), sort_keys=True),
        "git_commit": commit,
        "git_dirty": dirty,
        "start_time_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "host": os.uname().nodename,
    }


def _yaml(text):
    try:
        return yaml.safe_load(text or "")
    except yaml.YAMLError:
        return None


def scenario_sections(entries):
    """{node name or '/**': {parameter: value}} of the run whose metadata `entries` (as
    describe_run wrote them) are given: the in-process runner's `parameters` (a
    scenario's sections), else the `params_files` (ROS parameter files, a later file
    overriding an earlier one); {} when neither holds any (a recorder started without
    --params-file: its own parameters say nothing of the other nodes)."""
    parameters = _yaml(entries.get("parameters"))
    if isinstance(parameters, dict) and parameters and all(isinstance(v, dict) for v in parameters.values()):
        return parameters
    files = _yaml(entries.get("params_files"))
    sections = {}
    for text in files.values() if isinstance(files, dict) else ():
        document = _yaml(text)
        for node, body in document.items() if isinstance(document, dict) else ():
            values = body.get("ros__parameters") if isinstance(body, dict) else None
            if isinstance(values, dict):
                name = node if node == SHARED_SECTION else str(node).lstrip("/")
                sections.setdefault(name, {}).update(values)
    return sections


def node_section(sections, node):
    """The parameters `node` was given in `sections`: the shared ones overlaid by its own."""
    return {**sections.get(SHARED_SECTION, {}), **sections.get(node, {})}
