"""colcon build of the repository: every package is ament_python, every executable lands
in install/<pkg>/lib/<pkg>/<exe>, where a stock `ros2 run <pkg> <exe>` looks for it."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import PACKAGES, ROOT
from workspace_layout import all_executables

pytestmark = [pytest.mark.graph, pytest.mark.slow]  # a colcon build of the repository


@pytest.fixture(scope="module")
def colcon_install(tmp_path_factory):
    base = tmp_path_factory.mktemp("colcon")
    colcon = Path(sys.prefix) / "bin" / "colcon"
    result = subprocess.run(
        [
            str(colcon),
            "--log-base",
            str(base / "log"),
            "build",
            "--base-paths",
            str(ROOT),
            "--build-base",
            str(base / "build"),
            "--install-base",
            str(base / "install"),
        ],
        cwd=base,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return base


def test_colcon_identified_every_package_as_ament_python(colcon_install):
    # A package.xml that fails to parse makes colcon-ros fall back to plain Python silently.
    log = (colcon_install / "log" / "latest_build" / "logger_all.log").read_text()
    types = {
        name: kind
        for kind, name in re.findall(r"Package '[^']+' with type '([^']+)' and name '([^']+)'", log)
    }
    assert {p: types.get(p) for p in PACKAGES} == {p: "ros.ament_python" for p in PACKAGES}


@pytest.mark.parametrize("package, exe", all_executables())
def test_executable_installed_where_ros2_run_looks(colcon_install, package, exe):
    path = colcon_install / "install" / package / "lib" / package / exe
    assert path.is_file() and os.access(path, os.X_OK), path


@pytest.mark.parametrize("package", PACKAGES)
def test_ament_index_marker_and_manifest_installed(colcon_install, package):
    share = colcon_install / "install" / package / "share"
    assert (share / "ament_index" / "resource_index" / "packages" / package).is_file()
    assert (share / package / "package.xml").is_file()
