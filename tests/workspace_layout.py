"""What the workspace declares: its packages and each package's executables (from setup.py)."""

import ast
from pathlib import Path

from conftest import PACKAGES, ROOT

# Executables that are commands (they print and exit) rather than long-running nodes.
# `replay` is a node but needs a recording to start; tests/test_replay*.py start it with one.
COMMANDS = {
    "sea_stats",
    "pd_design",
    "rlc_design",
    "analyze",
    "run_inprocess",
    "demo",
    "replay",
    "recover",
    "bringup",
    "ctl",
    "campaign",
}


# Arguments a node needs before --ros-args to start at all.
NODE_ARGUMENTS = {"recorder": ["-o", "workspace_probe.mcap"]}


def executables(package):
    """EXECUTABLES of `package`'s setup.py: {exe: 'module:function'}."""
    tree = ast.parse((ROOT / package / "setup.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", None) == "EXECUTABLES":
            return ast.literal_eval(node.value)
    return {}


def all_executables():
    return [(package, exe) for package in PACKAGES for exe in executables(package)]


def node_executables():
    return [(p, e) for p, e in all_executables() if e not in COMMANDS]


def command_executables():
    return [(p, e) for p, e in all_executables() if e in COMMANDS]


def package_dirs():
    return [Path(ROOT / p) for p in PACKAGES]
