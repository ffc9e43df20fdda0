"""The stock Jazzy `ros2` command (ros2cli, from the offline kit next to the repository)
against this project: `ros2 pkg executables`, `ros2 run` + `ros2 node list`, the
documented swap command, `ros2 param`, `ros2 topic hz`, `ros2 service call`."""

import re
import shlex
import signal
import subprocess

import pytest

from bringup_helpers import bringup_argv, install_kit, ros2_env, wait_for_sim_time
from conftest import PACKAGES, ROOT, wait_for
from workspace_layout import NODE_ARGUMENTS, executables, node_executables


@pytest.fixture(scope="module")
def ros2(tmp_path_factory):
    return install_kit(tmp_path_factory)


def run(ros2, *args, timeout=60):
    return subprocess.run(
        [str(ros2), *map(str, args)], capture_output=True, text=True, timeout=timeout, env=ros2_env()
    )


@pytest.mark.parametrize("package", PACKAGES)
def test_ros2_pkg_executables_lists_every_executable(ros2, package):
    result = run(ros2, "pkg", "executables", package)
    assert result.returncode == 0, result.stderr
    listed = {line.split()[1] for line in result.stdout.splitlines() if line.startswith(package + " ")}
    assert set(executables(package)) <= listed, f"{package}: missing {set(executables(package)) - listed}"


def node_list(ros2):
    return set(run(ros2, "node", "list", "--no-daemon", "--spin-time", "5").stdout.split())


def test_every_node_starts_through_ros2_run_and_is_in_ros2_node_list(ros2, spawn, tmp_path):
    procs = {}
    for package, exe in node_executables():
        procs[exe] = spawn(
            [
                ros2,
                "run",
                package,
                exe,
                *NODE_ARGUMENTS.get(exe, []),
                "--ros-args",
                "-r",
                f"__node:=kit_{exe}",
                "-r",
                "__ns:=/kit_probe",
            ],
            name=exe,
            env=ros2_env(),
            cwd=tmp_path,
        )
    wanted = {f"/kit_probe/kit_{exe}" for exe in procs}
    seen = set()

    def all_seen():
        seen.update(node_list(ros2) & wanted)
        return seen == wanted or any(p.popen.poll() is not None for p in procs.values())

    wait_for(all_seen, 90, interval=0.5)
    dead = {exe: p.output()[-1500:] for exe, p in procs.items() if p.popen.poll() is not None}
    assert not dead, dead
    assert seen == wanted, f"not in ros2 node list: {wanted - seen}"
    for exe, proc in procs.items():
        assert proc.stop() == 0, (exe, proc.output()[-1500:])  # ros2 run passes SIGINT on


def documented_swap_command():
    """The `ros2 topic pub ... /arm/active_controller ...` line of README.md or docs/*.md."""
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for line in path.read_text().splitlines():
            if line.startswith("ros2 topic pub ") and " /arm/active_controller " in line:
                return line
    raise AssertionError("no `ros2 topic pub ... /arm/active_controller` line in README.md or docs/")


def test_stock_ros2_tools_on_a_running_graph(ros2, spawn, tmp_path):
    logs = tmp_path / "logs"
    graph = spawn(
        bringup_argv("calm", "--controllers", "pd", "ship_ff", "--status-period", 1, "--log-dir", logs),
        name="bringup",
        cwd=tmp_path,
    )
    assert wait_for_sim_time(graph, 0.5, 120), graph.output()[-3000:]

    # The documented swap, exactly as written (with the kit's ros2 for `ros2`).
    line = documented_swap_command()
    assert "ship_ff" in line
    swap = subprocess.run(
        [str(ros2), *shlex.split(line)[1:]], capture_output=True, text=True, timeout=60, env=ros2_env()
    )
    assert swap.returncode == 0, swap.stdout + swap.stderr
    assert wait_for(lambda: "switched from 'pd' to 'ship_ff'" in (logs / "simulator.log").read_text(), 20), (
        swap.stdout
    )
    echo = run(
        ros2,
        "topic",
        "echo",
        "--once",
        "--no-daemon",
        "--spin-time",
        "5",
        "--qos-durability",
        "transient_local",
        "--qos-reliability",
        "reliable",
        "/arm/active_controller_state",
    )
    assert "data: ship_ff" in echo.stdout, echo.stdout + echo.stderr

    got = run(ros2, "param", "get", "--no-daemon", "--spin-time", "5", "/simulator", "mode")
    assert got.returncode == 0 and "String value is: lockstep" in got.stdout, got.stdout + got.stderr
    got = run(ros2, "param", "get", "--no-daemon", "--spin-time", "5", "/sea_state", "sea_state")
    assert "Integer value is: 0" in got.stdout, got.stdout + got.stderr
    fixed = run(ros2, "param", "set", "--no-daemon", "--spin-time", "5", "/simulator", "marker_period", "0.5")
    assert "Setting parameter failed: parameters are fixed after start-up" in fixed.stdout + fixed.stderr, (
        fixed
    )
    bad = run(ros2, "param", "set", "--no-daemon", "--spin-time", "5", "/simulator", "marker_period", "-1.0")
    assert (
        "Setting parameter failed" in bad.stdout + bad.stderr and "marker_period" in bad.stdout + bad.stderr
    ), bad

    hz = spawn([ros2, "topic", "hz", "/joint_states", "--window", "50"], name="hz", env=ros2_env())
    assert wait_for(lambda: "average rate:" in hz.output(), 40, interval=0.5), hz.output()[-1500:]
    hz.stop(signal.SIGINT)
    rates = [float(r) for r in re.findall(r"average rate: ([0-9.]+)", hz.output())]
    assert rates and max(rates) > 10.0, hz.output()[
        -1500:
    ]  # lockstep at 100 Hz sim, faster than 0.1x real time

    paused = run(ros2, "service", "call", "/simulator/pause", "std_srvs/srv/Trigger")
    assert paused.returncode == 0 and "success=True" in paused.stdout and "paused at t =" in paused.stdout, (
        paused.stdout + paused.stderr
    )
    resumed = run(ros2, "service", "call", "/simulator/resume", "std_srvs/srv/Trigger")
    assert resumed.returncode == 0 and "success=True" in resumed.stdout, resumed.stdout + resumed.stderr
    assert graph.popen.poll() is None, graph.output()[-2000:]
    graph.stop(signal.SIGINT, timeout=60)
