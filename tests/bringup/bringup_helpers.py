"""What the bringup tests share: how to run `bringup` and `shipsim-ctl`, and how to read a recording."""

import re
import subprocess
import sys
from pathlib import Path

from conftest import python_module, wait_for


def bringup_argv(*args):
    return python_module("bringup_scripts.bringup_command", *map(str, args))


def ctl(*args, timeout=60, env=None):
    """Run shipsim-ctl; CompletedProcess (text)."""
    return subprocess.run(
        [sys.executable, "-m", "bringup_scripts.ctl_command", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def status_times(output):
    """Sim times of the bringup's status lines, in order."""
    return [float(t) for t in re.findall(r"\[bringup\] sim t = ([0-9.]+) s", output)]


def wait_for_sim_time(proc, seconds, timeout):
    """Wait until a status line of the bringup `proc` shows sim time >= seconds."""
    return (
        wait_for(
            lambda: proc.popen.poll() is not None or any(t >= seconds for t in status_times(proc.output())),
            timeout,
            interval=0.2,
        )
        and proc.popen.poll() is None
    )


def recording_summary(path):
    """{topic: message count} from the MCAP summary (which a finalised file has)."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None, f"{path} has no summary: not finalised"
        counts = {
            summary.channels[cid].topic: n for cid, n in summary.statistics.channel_message_counts.items()
        }
    return counts


def last_stamp(path, topic="/joint_states"):
    """The latest publish time (= header stamp) of `topic` in the recording, in s."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        return (
            max(message.publish_time for _, _, message in make_reader(f).iter_messages(topics=[topic])) * 1e-9
        )


def distinct_steps(path, topic, dt=0.01):
    """The sorted distinct publish times (= header stamps) of `topic`, in whole steps of
    `dt` (a paused simulator's re-sends repeat a stamp)."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        return sorted(
            {
                round(message.publish_time * 1e-9 / dt)
                for _, _, message in make_reader(f).iter_messages(topics=[topic])
            }
        )


def node_logs(log_dir):
    return {p.stem: p.read_text(errors="replace") for p in Path(log_dir).glob("*.log")}


KIT = Path(__file__).resolve().parents[2].parent / "shared" / "vendor" / "ros2-cli-kit"


def install_kit(tmp_path_factory):
    """Path of a `ros2` installed from the kit into a scratch folder; skips without the kit."""
    import pytest

    if not (KIT / "install.sh").is_file():
        pytest.skip(f"no ros2-cli-kit at {KIT} (the stock ros2 command, installed offline by its install.sh)")
    target = tmp_path_factory.mktemp("ros2_kit")
    result = subprocess.run(
        [str(KIT / "install.sh"), str(target), sys.executable], capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr[-2000:]
    return target / "bin" / "ros2"


def ros2_env():
    """A user's shell after `source env.sh`: the venv's bin first (ros2 run's launchers use python3)."""
    import os

    return {
        **os.environ,
        "PATH": os.pathsep.join([str(Path(sys.prefix) / "bin"), os.environ.get("PATH", "")]),
        "AMENT_PREFIX_PATH": os.environ.get("AMENT_PREFIX_PATH", sys.prefix),
    }
