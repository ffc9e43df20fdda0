"""Killing any node of the running graph (separate processes), and starting it again.

Each test runs the bringup's graph (calm sea, pd, a recorder where the test reads the
recording) node by node, kills one
node with SIGKILL mid-run, checks what the others do, starts it again, and ends with a
Ctrl-C of every node in an order of its own: each exits 0 with no traceback.
"""

import json
import os
import time

import numpy as np
import pytest
from conftest import wait_for
from fault_graph import FaultGraph, log_line_times

from recording_pkg.run_file.recovery import recover

pytestmark = [pytest.mark.graph, pytest.mark.flaky(reruns=int(os.environ.get("SHIPSIM_RERUNS", "2")))]

DT = 0.01  # the calm scenario's step
# [m] the tip, in `deck`, stays this close to where it was at the kill while the watchdog
# holds (policy hold: gravity compensation minus damping, calm sea); README "Faults".
HOLD_ENVELOPE = 0.05
# While the watchdog holds, lockstep waits one resend_period per step: a short one keeps
# the test short (the default 0.2 s gives 0.05x real time).
FAST_RESEND = "simulator.resend_period=0.02"


@pytest.fixture
def graph(tmp_path):
    made = []

    def make(**options):
        made.append(FaultGraph(tmp_path, **options))
        return made[-1]

    yield make
    for g in made:
        g.close()


def assert_clean_stop(g, order, killed=()):
    statuses = g.stop(order)
    assert all(status == 0 for status in statuses.values()), (statuses, g.logs())
    assert set(statuses) == set(g.current) - set(killed), statuses
    assert not g.unclean_logs(), g.unclean_logs()


def joint_state_stamps(path):
    """/joint_states header stamps [s] in the order written (log times are sim times, so
    a second run's interleave with the first's in log-time order)."""
    from mcap.reader import make_reader

    with open(path, "rb") as handle:
        return [
            message.publish_time * 1e-9
            for _, _, message in make_reader(handle).iter_messages(
                topics=["/joint_states"], log_time_order=False
            )
        ]


def first_run_is_contiguous(stamps):
    """The stamps up to the first jump back: every step from 0 on, none missing (re-sends repeat)."""
    first = []
    for t in stamps:
        if first and t < first[-1] - 1e-9:
            break
        first.append(t)
    steps = np.unique(np.round(np.array(first) / DT).astype(int))
    return steps[0] == 0 and np.array_equal(steps, np.arange(steps[-1] + 1)), first[-1]


def test_a_killed_controller_engages_the_watchdog_and_a_restarted_one_takes_over(graph, tmp_path):
    g = graph(sets=[FAST_RESEND])
    g.up()
    assert g.probe.wait_clock(1.0, 60), g.logs()
    with g.probe.lock:
        tip_at_kill = np.array(g.probe.tips[-1][1])
    killed_at, killed_monotonic = time.time(), time.monotonic()  # the logs' clock, the probe's
    g.kill("pd")
    # A loaded machine can start the run with a watchdog event of its own (the first answer
    # late): only what comes after the kill counts.
    assert wait_for(
        lambda: any(
            s[4].get("watchdog_active") == "True" for s in g.probe.simulator_statuses(since=killed_monotonic)
        ),
        30,
    ), g.logs()
    engaged = [t for t in log_line_times(g.log("simulator"), r"watchdog at t = ") if t >= killed_at]
    assert engaged, g.log("simulator")
    # Engaged within command_timeout (0.5 s wall) of the kill, plus a loaded machine's slack.
    assert engaged[0] - killed_at < 0.5 + 2.0, engaged[0] - killed_at
    t_kill = g.probe.clock
    assert g.probe.wait_clock(t_kill + 1.0, 60), g.logs()  # a second of sim time under the watchdog
    with g.probe.lock:
        held = [np.array(p) for t, p in g.probe.tips if t > t_kill]
    drift = max(np.linalg.norm(p - tip_at_kill) for p in held)
    assert drift < HOLD_ENVELOPE, drift

    lifts = g.log("simulator").count("watchdog lifted")
    g.start("pd", running=True)
    assert wait_for(lambda: g.log("simulator").count("watchdog lifted") > lifts, 60), g.logs()
    lifted = g.probe.clock
    assert g.probe.wait_clock(lifted + 1.0, 60), g.logs()
    assert "watchdog at" not in g.log("simulator").split("watchdog lifted")[-1]  # control resumed
    assert_clean_stop(g, ["simulator", "pd", "sea_state", "recorder"], killed=())

    from recording_pkg.analysis.command import analyze

    analyze([str(g.recording)], str(tmp_path / "analysis"))
    run = json.loads((tmp_path / "analysis" / "metrics.json").read_text())["runs"][0]
    gap = run["torque"]["command_gaps"]["pd"]
    assert gap["count"] > 50 and gap["at_s"] == pytest.approx(t_kill, abs=0.5), gap
    assert run["watchdog_events"], run["diagnostic_events"][:5]


def test_a_killed_sea_state_stalls_lockstep_until_it_is_started_again(graph):
    # A long command_timeout: a loaded machine's slow answer is not mistaken for the stall.
    g = graph(record=False, sets=["simulator.ship_motion_timeout=1.0", "simulator.command_timeout=3.0"])
    g.up()
    assert g.probe.wait_clock(1.0, 60), g.logs()
    said = g.log("simulator").count("for ship motion")  # the start may have waited too
    g.kill("sea_state")
    watchdogs = g.log("simulator").count("watchdog at")
    # The simulator runs on through the look-ahead it has (1 s), then waits.
    assert wait_for(lambda: g.log("simulator").count("for ship motion") > said, 60), g.logs()
    stalled = g.probe.clock
    time.sleep(2.0)
    assert g.probe.clock == stalled
    waiting = [s for s in g.probe.simulator_statuses() if "for ship motion" in s[3]]
    assert waiting and waiting[-1][2] == 1, waiting[-1:]  # WARN
    g.start("sea_state", running=True)
    assert g.probe.wait_clock(stalled + 1.0, 60), g.logs()
    assert "joining a run at /clock" in g.log("sea_state")
    assert g.log("simulator").count("watchdog at") == watchdogs  # waited, no watchdog
    assert_clean_stop(g, ["sea_state", "simulator", "pd"])


def test_a_killed_sea_state_in_real_time_is_held_then_stepping_stops(graph):
    # A hold longer than the diagnostics period (1 s), so a report falls within it.
    g = graph(real_time=True, record=False, sets=["simulator.ship_motion_hold=2.0"])
    g.up()
    assert g.probe.wait_clock(1.0, 60), g.logs()
    g.kill("sea_state")
    assert wait_for(lambda: "ship motion lost" in g.log("simulator"), 60), g.logs()
    log = g.log("simulator")
    assert "ship motion late" in log
    stopped = g.probe.clock
    time.sleep(1.5)
    assert g.probe.clock == stopped
    statuses = g.probe.simulator_statuses()
    assert any(s[4].get("ship_motion_gap") == "held" for s in statuses), statuses[-1:]
    assert statuses[-1][4].get("ship_motion_gap") == "lost" and statuses[-1][2] == 1, statuses[-1]
    g.start("sea_state", running=True)
    assert g.probe.wait_clock(stopped + 1.0, 60), g.logs()
    assert "ship motion back" in g.log("simulator")
    assert_clean_stop(g, ["pd", "simulator", "sea_state"])


def test_a_killed_simulator_leaves_the_others_running_and_a_new_one_is_followed(graph):
    g = graph(controllers=("pd", "ship_ff"))
    g.up()
    assert g.probe.wait_clock(1.0, 60), g.logs()
    g.kill("simulator")
    time.sleep(2.0)
    assert not g.dead() or g.dead() == ["simulator"], g.logs()
    with g.probe.lock:
        g.probe.clock = None
    g.start("simulator", running=True)
    # Lockstep steps only on the active controller's answers: the new run advancing, with
    # no watchdog, is pd following it from t = 0.
    assert g.probe.wait_clock(1.0, 60), g.logs()
    assert "watchdog at" not in g.log("simulator")
    assert_clean_stop(g, ["pd", "ship_ff", "sea_state", "simulator", "recorder"])
    contiguous, last = first_run_is_contiguous(joint_state_stamps(g.recording))
    assert contiguous and last >= 1.0, last


def test_a_killed_recorder_does_not_disturb_the_graph_and_its_file_recovers(graph, tmp_path):
    g = graph()
    g.up()
    assert g.probe.wait_clock(2.0, 60), g.logs()
    time.sleep(3.0)  # three chunk periods of wall time (lockstep may run far ahead of the wall)
    killed_at = time.monotonic()
    g.kill("recorder")
    at_kill = g.probe.clock
    assert g.probe.wait_clock(at_kill + 1.0, 60), g.logs()
    assert_clean_stop(g, ["simulator", "sea_state", "pd"], killed=("recorder",))
    assert not any(s[4].get("watchdog_events") not in (None, "0") for s in g.probe.simulator_statuses())
    fixed = tmp_path / "fixed.mcap"
    recover(g.recording, fixed)
    contiguous, last = first_run_is_contiguous(joint_state_stamps(fixed))
    # The recorder closes a chunk every second of wall time: what it had 2.5 s before the
    # kill (a period, its 0.1 s timer, a margin for the load) is in a closed chunk.
    with g.probe.lock:
        kept = max(t for wall, t in g.probe.clocks if wall <= killed_at - 2.5)
    assert contiguous and kept <= last <= at_kill + 0.5, (last, kept, at_kill)
