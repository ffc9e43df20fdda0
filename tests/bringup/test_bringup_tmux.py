"""`bringup --tmux`: a window per node running the command a user would type, a control
window with the commands typed out, driven here with tmux send-keys and capture-pane;
`bringup --tmux-stop` stops the nodes (the recorder last) and ends the session."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from bringup_helpers import bringup_argv, recording_summary
from conftest import ROOT, wait_for

pytestmark = pytest.mark.skipif(shutil.which("tmux") is None, reason="tmux is not installed")
KIT = ROOT.parent / "shared" / "vendor" / "ros2-cli-kit"


@pytest.fixture
def socket():
    name = f"shipsim_test_{os.getpid()}"
    yield name
    subprocess.run(["tmux", "-L", name, "kill-server"], capture_output=True)


def tmux(socket, *args):
    return subprocess.run(["tmux", "-L", socket, *args], capture_output=True, text=True).stdout


def pane(socket, window):
    return tmux(socket, "capture-pane", "-p", "-J", "-S", "-200", "-t", f"=t:{window}")


def run(*args, env=None, cwd=None):
    return subprocess.run(bringup_argv(*args), capture_output=True, text=True, timeout=180, env=env, cwd=cwd)


@pytest.fixture
def with_ros2(tmp_path):
    """PATH with the kit's stock ros2 when the kit is there (the windows then use `ros2 run`)."""
    env = {**os.environ, "PATH": os.pathsep.join([str(Path(sys.prefix) / "bin"), os.environ["PATH"]])}
    if (KIT / "install.sh").is_file():
        target = tmp_path / "kit"
        subprocess.run(
            [str(KIT / "install.sh"), str(target), sys.executable], check=True, capture_output=True
        )
        env["PATH"] = os.pathsep.join([str(target / "bin"), env["PATH"]])
        return env, "ros2 run"
    return env, "shipsim-run"


# A graph of six processes driven by typed keys: on a loaded machine a swap can come
# before the new controller answers; a rerun (same assertions) separates that from a bug.
@pytest.mark.flaky(reruns=2)
def test_tmux_session_runs_the_graph_and_the_control_window_drives_it(socket, tmp_path, with_ros2):
    env, runner = with_ros2
    recording, logs = tmp_path / "run.mcap", tmp_path / "logs"
    started = run(
        "calm",
        "--controllers",
        "pd",
        "ship_ff",
        "--record",
        recording,
        "--tmux",
        "--socket",
        socket,
        "--session",
        "t",
        "--log-dir",
        logs,
        env=env,
        cwd=tmp_path,
    )
    assert started.returncode == 0, started.stdout + started.stderr
    windows = tmux(socket, "list-windows", "-t", "=t", "-F", "#{window_name}").split()
    assert windows == ["recorder", "sea_state", "pd", "ship_ff", "simulator", "control"]
    params = logs.resolve() / "params.yaml"
    command = f"{runner} arm_dynamics_pkg simulator --ros-args -r __node:=simulator --params-file {params}"
    assert wait_for(lambda: command in pane(socket, "simulator"), 20), pane(socket, "simulator")
    assert wait_for(lambda: "lockstep" in pane(socket, "simulator"), 90), pane(socket, "simulator")
    assert f"{runner} recording_pkg recorder --output {recording} --ros-args" in pane(socket, "recorder")

    control = pane(socket, "control")
    for typed in (
        "shipsim-ctl switch ship_ff",
        "shipsim-ctl setpoint --deck",
        "shipsim-ctl wrench 0 0 -500",
        "shipsim-ctl pause",
        "ros2 topic pub --times 4 -r 1 --qos-durability transient_local",
        f"--tmux-stop --session t --socket {socket}",
    ):
        assert typed in control, (typed, control)
    assert control.rstrip().endswith("shipsim-ctl switch ship_ff"), (
        control
    )  # typed out at the prompt, not run
    assert "active controller: ship_ff" not in control

    # a switch is refused until ship_ff answers states (it may start after the simulator)
    assert wait_for(lambda: "first /joint_states" in pane(socket, "ship_ff"), 90), pane(socket, "ship_ff")
    tmux(socket, "send-keys", "-t", "=t:control", "Enter")  # run the swap typed out
    assert wait_for(lambda: "active controller: ship_ff" in pane(socket, "control"), 60), pane(
        socket, "control"
    )
    tmux(socket, "send-keys", "-t", "=t:control", "shipsim-ctl pause", "Enter")
    assert wait_for(lambda: "paused at t =" in pane(socket, "control"), 60), pane(socket, "control")
    tmux(socket, "send-keys", "-t", "=t:control", "shipsim-ctl resume", "Enter")
    assert wait_for(lambda: "resumed at t =" in pane(socket, "control"), 60), pane(socket, "control")

    again = run(
        "calm", "--tmux", "--socket", socket, "--session", "t", "--log-dir", tmp_path / "again", env=env
    )
    assert again.returncode == 2 and "tmux session 't' exists" in again.stderr, again.stderr

    stopped = run("--tmux-stop", "--socket", socket, "--session", "t", env=env)
    assert stopped.returncode == 0, stopped.stdout + stopped.stderr
    order = [line for line in stopped.stdout.splitlines() if line.startswith("bringup: stopping")]
    assert order == [
        "bringup: stopping simulator",
        "bringup: stopping sea_state, pd, ship_ff",
        "bringup: stopping recorder",
    ], stopped.stdout
    assert "did not stop" not in stopped.stdout, stopped.stdout
    assert (
        subprocess.run(["tmux", "-L", socket, "has-session", "-t", "=t"], capture_output=True).returncode != 0
    )
    counts = recording_summary(recording)  # finalised by the recorder's Ctrl-C
    assert counts["/joint_states"] >= 100 and counts["/arm/active_controller_state"] >= 2, counts
    assert "switched from 'pd' to 'ship_ff'" in (logs / "simulator.log").read_text()


def test_tmux_stop_without_a_session_is_exit_2(socket):
    result = run("--tmux-stop", "--socket", socket, "--session", "none_here")
    assert result.returncode == 2 and "no tmux session 'none_here'" in result.stderr, result.stderr
