"""After the pip install into the venv: <venv>/lib/<pkg>/<exe> exists and starts its node,
and `shipsim-run` (the venv's `ros2 run`) passes --ros-args through untouched."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT, wait_for
from ros_graph import GraphProbe
from workspace_layout import NODE_ARGUMENTS, command_executables, node_executables

VENV = Path(sys.prefix)


def installed_env():
    """The environment of a user's shell after `source env.sh`: no source tree on the path."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PATH"] = os.pathsep.join([str(VENV / "bin"), env.get("PATH", "")])
    return env


def test_venv_is_an_ament_prefix_for_our_packages_and_messages():
    from ament_index_python.packages import get_package_prefix, get_package_share_directory

    assert Path(get_package_prefix("ship_motion_pkg")) == VENV
    assert (Path(get_package_share_directory("nav_msgs")) / "msg" / "Odometry.msg").is_file()


def test_env_sh_sets_ament_prefix_path_once():
    script = f"unset AMENT_PREFIX_PATH; source {ROOT}/env.sh; source {ROOT}/env.sh; echo $AMENT_PREFIX_PATH"
    out = subprocess.run(["bash", "-c", script], capture_output=True, text=True, check=True).stdout.strip()
    assert out == str(VENV)


@pytest.mark.parametrize("package, exe", node_executables())
def test_installed_node_executable_starts_the_node(spawn, tmp_path, package, exe):
    path = VENV / "lib" / package / exe
    assert path.is_file() and os.access(path, os.X_OK), path
    name = f"ws_{exe}"
    proc = spawn(
        [
            path,
            *NODE_ARGUMENTS.get(exe, []),
            "--ros-args",
            "-r",
            f"__node:={name}",
            "-r",
            "__ns:=/workspace_probe",
        ],
        name=exe,
        env=installed_env(),
        cwd=tmp_path,
    )
    with GraphProbe() as probe:
        up = probe.wait_for_node(f"/workspace_probe/{name}", 30.0, alive=lambda: proc.popen.poll() is None)
    assert up, f"{exe} did not come up:\n{proc.output()[-2000:]}"
    assert proc.stop() == 0, proc.output()[-2000:]


@pytest.mark.parametrize("package, exe", command_executables())
def test_installed_command_prints_help(package, exe):
    path = VENV / "lib" / package / exe
    result = subprocess.run(
        [str(path), "--help"], capture_output=True, text=True, env=installed_env(), timeout=60
    )
    assert result.returncode == 0 and "usage:" in result.stdout.lower(), result.stderr[-2000:]


def test_shipsim_run_passes_ros_args_remaps_and_params(spawn, tmp_path):
    params = tmp_path / "params.yaml"
    params.write_text("/**:\n  ros__parameters:\n    use_sim_time: true\n")
    proc = spawn(
        [
            VENV / "bin" / "shipsim-run",
            "controllers_pkg",
            "gravity_hold",
            "--ros-args",
            "-r",
            "__node:=held",
            "-r",
            "__ns:=/run_probe",
            "--params-file",
            params,
        ],
        name="shipsim_run",
        env=installed_env(),
    )
    with GraphProbe() as probe:
        assert probe.wait_for_node("/run_probe/held", 30.0, alive=lambda: proc.popen.poll() is None), (
            proc.output()
        )
        import rclpy
        from rclpy.parameter_client import AsyncParameterClient

        client = AsyncParameterClient(probe.node, "/run_probe/held")
        assert client.wait_for_services(10.0)
        future = client.get_parameters(["use_sim_time"])
        executor = rclpy.executors.SingleThreadedExecutor(context=probe.context)
        rclpy.spin_until_future_complete(probe.node, future, executor=executor, timeout_sec=10.0)
        assert future.result().values[0].bool_value is True
    assert proc.stop() == 0


@pytest.mark.parametrize(
    "args, message",
    [
        (["no_such_pkg", "sea_state"], "package 'no_such_pkg' not found"),
        (
            ["ship_motion_pkg", "no_such_exe"],
            "no executable 'no_such_exe' in package 'ship_motion_pkg' (it has: sea_stat",
        ),
    ],
)
def test_shipsim_run_names_what_is_missing(args, message):
    result = subprocess.run(
        [str(VENV / "bin" / "shipsim-run"), *args], capture_output=True, text=True, env=installed_env()
    )
    assert result.returncode == 2 and message in result.stderr


def test_wait_for_helper_times_out():
    assert wait_for(lambda: False, 0.1) is False
