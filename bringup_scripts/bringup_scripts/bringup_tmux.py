"""`bringup SCENARIO --tmux` and `bringup --tmux-stop`: the graph in a tmux session.

One window per node, each running the command a user would type there (`ros2 run ...`
where `ros2` is on PATH, else `shipsim-run ...`) so it can be stopped with Ctrl-C and run
again with the up arrow; its output is also logged (tmux pipe-pane) to
<log dir>/<node>.log. A window `control` lists the swap, setpoint, wrench and pause
commands and has the swap typed out at the prompt. `--tmux-stop` sends Ctrl-C to the
simulator, then to the controllers and sea_state, and to the recorder once its file has
stopped growing, then ends the session.
"""

import os
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

from bringup_scripts.bringup_command import UsageError, write_params
from bringup_scripts.graph_bringup import wait_until_unchanged
from bringup_scripts.run_command import ament_environment

SHELLS = {"bash", "sh", "dash", "zsh", "fish", "ksh", "tcsh", "csh"}
# The environment a window's shell gets (the rest comes from the tmux server's own).
PASSED = ("PATH", "VIRTUAL_ENV", "PYTHONPATH", "PYTHONUNBUFFERED", "LD_LIBRARY_PATH")
PASSED_PREFIXES = ("ROS_", "RMW_", "AMENT_", "SHIPSIM_", "RCUTILS_", "FASTRTPS_", "FASTDDS_")


def tmux(socket, *args, check=True):
    argv = ["tmux", *(["-L", socket] if socket else []), *args]
    result = subprocess.run(argv, capture_output=True, text=True)
    if check and result.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)}: {result.stderr.strip()}")
    return result


def node_command(spec, params_file, runner):
    """The command line a user types to start `spec` (runner 'ros2 run' or 'shipsim-run')."""
    return " ".join([runner, spec.package, spec.executable, *map(shlex.quote, spec.argv(params_file))])


def control_commands(plan, runner, stop="bringup --tmux-stop"):
    """The lines the control window lists: (comment, command) pairs."""
    other = next(
        (name for name in ("ship_ff", "pd", "rlc") if name != plan.active and name in plan.controllers),
        plan.active,
    )
    ros2_swap = (
        "ros2 topic pub --times 4 -r 1 --qos-durability transient_local --qos-reliability reliable "
        f'/arm/active_controller std_msgs/msg/String "{{data: {other}}}"'
    )
    return [
        ("swap the active controller (the simulator confirms it)", f"shipsim-ctl switch {other}"),
        ("the same with the stock ros2 command", ros2_swap),
        ("tip target relative to the deck, in m", "shipsim-ctl setpoint --deck 0.8 0.0 2.7"),
        ("joint target in rad", "shipsim-ctl setpoint --joints 0.0 0.3 0.2"),
        ("push the tip down with 500 N for 2 s of sim time", "shipsim-ctl wrench 0 0 -500 --duration 2"),
        ("pause, step, resume", "shipsim-ctl pause; shipsim-ctl step 10; shipsim-ctl resume"),
        ("pause with ros2", "ros2 service call /simulator/pause std_srvs/srv/Trigger"),
        ("sim time, real-time factor, active controller, watchdog", "shipsim-ctl status"),
        ("stop every node (the recorder last) and end this session", stop),
    ], f"shipsim-ctl switch {other}"


def _stop_command(session, socket):
    """How a user ends the session: the bringup executable, as the windows run the nodes."""
    command = "ros2 run bringup_scripts bringup" if shutil.which("ros2") else "shipsim-bringup"
    return (
        command
        + " --tmux-stop"
        + ("" if session == "shipsim" else f" --session {session}")
        + (f" --socket {socket}" if socket else "")
    )


def _window_shell(log_dir):
    """The shell command of every window: bash reading the user's ~/.bashrc, then this
    environment (a login shell's /etc/profile would reset PATH); else tmux's default."""
    env = ament_environment(os.environ)
    env["PATH"] = os.pathsep.join([os.path.dirname(sys.executable), env.get("PATH", "")])
    env["PYTHONUNBUFFERED"] = "1"
    exports = [
        f"export {key}={shlex.quote(value)}"
        for key, value in sorted(env.items())
        if key in PASSED or key.startswith(PASSED_PREFIXES)
    ]
    bash = shutil.which("bash")
    if bash is None:
        return []
    rc = (log_dir / "shell.rc").resolve()
    rc.write_text(
        "# Each bringup tmux window's shell: your ~/.bashrc, then the graph's environment.\n"
        "[ -f ~/.bashrc ] && . ~/.bashrc\n" + "\n".join(exports) + "\n"
    )
    return [f"{shlex.quote(bash)} --rcfile {shlex.quote(str(rc))} -i"]


def tmux_start(plan, log_dir, session, paused=False, socket=None):
    if tmux(socket, "has-session", "-t", f"={session}", check=False).returncode == 0:
        raise UsageError(
            f"tmux session {session!r} exists: end it with {_stop_command(session, socket)}, "
            "or choose another --session"
        )
    log_dir.mkdir(parents=True, exist_ok=True)
    params = write_params(plan, (log_dir / "params.yaml").resolve(), start_paused=paused)
    runner = "ros2 run" if shutil.which("ros2") else "shipsim-run"
    shell = _window_shell(log_dir)
    cwd = os.getcwd()
    first = True
    for spec in plan.nodes:
        if first:
            tmux(
                socket,
                "new-session",
                "-d",
                "-s",
                session,
                "-n",
                spec.name,
                "-c",
                cwd,
                "-x",
                "220",
                "-y",
                "50",
                *shell,
            )
            first = False
        else:
            tmux(socket, "new-window", "-d", "-t", f"={session}:", "-n", spec.name, "-c", cwd, *shell)
        target = f"={session}:{spec.name}"
        log = (log_dir / f"{spec.name}.log").resolve()
        tmux(socket, "pipe-pane", "-t", target, f"cat >> {shlex.quote(str(log))}")
        _wait_for_prompt(socket, target)
        tmux(socket, "send-keys", "-t", target, node_command(spec, params, runner), "Enter")
        if spec.name == "recorder":
            time.sleep(1.0)  # the recorder listens before the others publish
    tmux(socket, "new-window", "-d", "-t", f"={session}:", "-n", "control", "-c", cwd, *shell)
    lines, ready = control_commands(plan, runner, _stop_command(session, socket))
    listing = (log_dir / "control.txt").resolve()
    listing.write_text("".join(f"# {comment}\n{command}\n" for comment, command in lines))
    target = f"={session}:control"
    _wait_for_prompt(socket, target)
    tmux(socket, "send-keys", "-t", target, f"cat {shlex.quote(str(listing))}", "Enter")
    deadline = time.monotonic() + 10.0  # the listing printed and the prompt back, then type
    while (
        "end this session" not in tmux(socket, "capture-pane", "-p", "-t", target, check=False).stdout
        and time.monotonic() < deadline
    ):
        time.sleep(0.1)
    time.sleep(0.2)
    tmux(socket, "send-keys", "-t", target, ready)  # typed out, not run
    tmux(
        socket,
        "set-option",
        "-t",
        f"={session}:",
        "@shipsim_record",
        str(plan.record.resolve()) if plan.record else "",
    )
    tmux(
        socket,
        "set-option",
        "-t",
        f"={session}:",
        "@shipsim_nodes",
        " ".join(spec.name for spec in plan.nodes),
    )
    tmux(socket, "select-window", "-t", target)
    attach = f"tmux {'-L ' + socket + ' ' if socket else ''}attach -t {session}"
    print(
        f"bringup: tmux session {session!r}: windows {', '.join(spec.name for spec in plan.nodes)}, control; "
        f"logs in {log_dir}/"
    )
    print(f"bringup: attach with `{attach}`; stop with `{_stop_command(session, socket)}`")
    if paused:
        print("bringup: the simulator starts paused: `shipsim-ctl resume` in the control window")
    return 0


def _wait_for_prompt(socket, target, timeout=10.0):
    """Keys sent before the shell has drawn its prompt are echoed ahead of it, garbled."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if tmux(socket, "capture-pane", "-p", "-t", target, check=False).stdout.strip():
            return
        time.sleep(0.1)


def _busy(socket, target):
    """True while the window's pane runs something other than its shell."""
    result = tmux(socket, "list-panes", "-t", target, "-F", "#{pane_current_command}", check=False)
    if result.returncode != 0:
        return False
    return any(command not in SHELLS for command in result.stdout.split())


def tmux_stop(session, socket=None, grace=15.0):
    if shutil.which("tmux") is None:
        raise UsageError("--tmux-stop needs tmux, which is not on PATH")
    if tmux(socket, "has-session", "-t", f"={session}", check=False).returncode != 0:
        raise UsageError(f"no tmux session {session!r} (bringup --tmux starts one)")
    option = tmux(
        socket, "show-options", "-v", "-t", f"={session}:", "@shipsim_nodes", check=False
    ).stdout.split()
    nodes = option or tmux(socket, "list-windows", "-t", f"={session}", "-F", "#{window_name}").stdout.split()
    record = tmux(
        socket, "show-options", "-v", "-t", f"={session}:", "@shipsim_record", check=False
    ).stdout.strip()
    groups = [
        [n for n in nodes if n == "simulator"],
        [n for n in nodes if n not in ("simulator", "recorder", "control")],
        [n for n in nodes if n == "recorder"],
    ]
    for group in groups:
        if not group:
            continue
        if group[0] == "recorder" and record:
            wait_until_unchanged(Path(record))
        print(f"bringup: stopping {', '.join(group)}")
        for name in group:
            tmux(socket, "send-keys", "-t", f"={session}:{name}", "C-c", check=False)
        deadline = time.monotonic() + grace
        while any(_busy(socket, f"={session}:{name}") for name in group) and time.monotonic() < deadline:
            time.sleep(0.2)
        left = [name for name in group if _busy(socket, f"={session}:{name}")]
        if left:
            print(f"bringup: {', '.join(left)} did not stop in {grace:g} s; ending the session kills them")
    tmux(socket, "kill-session", "-t", f"={session}", check=False)
    print(f"bringup: tmux session {session!r} ended" + (f"; recording {record}" if record else ""))
    return 0
