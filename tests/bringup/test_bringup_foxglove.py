"""bringup_scripts/foxglove/shipsim.json: a Foxglove layout of the expected shape whose
every topic is in a recording made as the demo makes them (bringup with --record)."""

import json
import re

import pytest

from bringup_helpers import bringup_argv, recording_summary
from conftest import ROOT

LAYOUT = ROOT / "bringup_scripts" / "foxglove" / "shipsim.json"
SCRIPT_TOPICS = "/studio_script/"  # made in Foxglove by the layout's own user script


def layout():
    return json.loads(LAYOUT.read_text())


def panel_ids(node):
    if isinstance(node, str):
        return [node]
    return panel_ids(node["first"]) + panel_ids(node["second"])


def test_layout_is_a_foxglove_layout_with_the_panels_wanted():
    document = layout()
    assert set(document) >= {"configById", "layout", "globalVariables", "userNodes", "playbackConfig"}
    ids = panel_ids(document["layout"])
    assert sorted(ids) == sorted(document["configById"]), "layout and configById name different panels"
    kinds = sorted(i.split("!")[0] for i in ids)
    assert kinds == ["3D", "Plot", "Plot", "Plot", "RawMessages"]
    three_d = next(c for i, c in document["configById"].items() if i.startswith("3D!"))
    urdf = [layer for layer in three_d["layers"].values() if layer["layerId"] == "foxglove.Urdf"]
    assert urdf and urdf[0]["sourceType"] == "topic" and urdf[0]["topic"] == "/robot_description"
    assert {"/arm/markers", "/tf"} <= set(three_d["topics"])
    plots = " ".join(
        p["value"] for i, c in document["configById"].items() if i.startswith("Plot!") for p in c["paths"]
    )
    for wanted in ("tip_error", "/joint_states.effort", "/ship/odom"):
        assert wanted in plots, wanted
    raw = next(c for i, c in document["configById"].items() if i.startswith("RawMessages!"))
    assert raw["topicPath"] == "/arm/active_controller_state.data"
    script = next(iter(document["userNodes"].values()))["sourceCode"]
    assert 'export const output = "/studio_script/tip_error"' in script


def named_topics(document):
    """Every topic the layout reads (not the user script's own outputs)."""
    topics = set()
    for config in document["configById"].values():
        for path in config.get("paths", []):
            topics.add(re.match(r"(/[^.\[]+)", path["value"]).group(1))
        if "topicPath" in config:
            topics.add(re.match(r"(/[^.\[]+)", config["topicPath"]).group(1))
        topics |= set(config.get("topics", {}))
        topics |= {layer["topic"] for layer in config.get("layers", {}).values() if "topic" in layer}
    for node in document["userNodes"].values():
        topics |= set(
            re.findall(r'"(/[a-z_/]+)"', re.search(r"inputs = \[([^\]]*)\]", node["sourceCode"]).group(1))
        )
    return {t for t in topics if not t.startswith(SCRIPT_TOPICS)}


def test_installed_with_the_package():
    import sys
    from pathlib import Path

    assert (Path(sys.prefix) / "share" / "bringup_scripts" / "foxglove" / "shipsim.json").is_file()


@pytest.fixture(scope="module")
def demo_like_recording(tmp_path_factory):
    import subprocess

    folder = tmp_path_factory.mktemp("foxglove")
    recording = folder / "run.mcap"
    result = subprocess.run(
        bringup_argv(
            "sea_state_5_irregular",
            "--controllers",
            "pd",
            "--record",
            recording,
            "--duration",
            "2",
            "--log-dir",
            folder / "logs",
        ),
        capture_output=True,
        text=True,
        timeout=240,
        start_new_session=True,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-2000:]
    return recording


def test_every_topic_the_layout_names_is_recorded(demo_like_recording):
    counts = recording_summary(demo_like_recording)
    named = named_topics(layout())
    assert {
        "/robot_description",
        "/tf",
        "/arm/markers",
        "/joint_states",
        "/ship/odom",
        "/arm/tip_pose",
        "/arm/active_controller_state",
    } <= named
    missing = {t for t in named if counts.get(t, 0) == 0}
    assert not missing, f"named by the layout but not (or never) recorded: {sorted(missing)}"
