"""`make demo`: the project's main job, run through the node graph (separate processes).

Each experiment starts sea_state, simulator, the controllers it uses and the recorder as
their own processes (logs in <output>/logs/<experiment>/), switches controllers by
publishing on /arm/active_controller at the scheduled sim times; once /clock reaches the
duration it waits for the simulator to stop by itself (it has then sent its last state
to every reader), stops the others, the recorder last, then analyses every recording
into metrics.json and report.md.
"""

import argparse
import os
import random
import sys
from dataclasses import dataclass, replace
from pathlib import Path

from shipsim_common.argument_types import positive_number
from bringup_scripts.experiments import EXPERIMENTS
from bringup_scripts.graph_bringup import GraphProcesses, wait_until_unchanged
from bringup_scripts.progress import Progress
from bringup_scripts.scenario import write_scenario_with
from bringup_scripts.supervisor import Supervisor


# [s] wall for the simulator to stop by itself at the duration: it publishes its last
# state and waits until its reliable readers acknowledged it (simulator_node._stop);
# an interrupt before that had lost the final state's /clock and tip poses.
SIMULATOR_EXIT_WAIT = 15.0


@dataclass
class Outcome:
    name: str
    recording: Path
    reached: float
    failure: str = ""


def run_experiment(experiment, output, wall_timeout, progress=None):
    """Run one experiment through the graph; return its Outcome. `progress(clock,
    duration)` is called as the clock advances (default: a progress line on a terminal)."""
    recording = output / f"{experiment.name}.mcap"
    graph = GraphProcesses(output / "logs" / experiment.name)
    scenario = _experiment_scenario(experiment, graph.log_dir)
    supervisor = Supervisor(experiment.schedule)
    failure = ""
    try:
        graph.start(
            "recording_pkg",
            "recorder",
            "recorder",
            scenario,
            arguments=["--output", str(recording), "--overwrite"],
        )
        supervisor.wait_for_node("/recorder", 30.0)
        graph.start("ship_motion_pkg", "sea_state", "sea_state", scenario)
        for controller in experiment.controllers:
            graph.start("controllers_pkg", controller, controller, scenario)
        graph.start("arm_dynamics_pkg", "simulator", "simulator", scenario)
        # The simulator waits paused until the recorder has written its state and every
        # controller's answer (resume_readiness), so the recording starts at t = 0 and no
        # controller misses a state.
        failure = supervisor.wait_until_ready(experiment.controllers, "recorder", 60.0)
        failure = failure or supervisor.trigger("/simulator/resume")
        failure = failure or supervisor.run_until(
            experiment.duration,
            wall_timeout,
            graph.dead,
            progress=progress or Progress(1, 1, experiment.name),
        )
        if not failure and graph.wait_for_exit("simulator", SIMULATOR_EXIT_WAIT) is None:
            failure = f"the simulator had not exited {SIMULATOR_EXIT_WAIT:g} s after reaching the duration"
    finally:
        reached = supervisor.clock
        supervisor.close()
        # The recorder last, once it has written what was sent: stopped with the rest, it
        # lost the states still queued for it (a busy recorder runs behind the clock).
        statuses = graph.stop(last=("recorder",), drained=lambda: wait_until_unchanged(recording))
    bad = {name: status for name, status in statuses.items() if status not in (0, -2)}
    if bad and not failure:
        failure = f"nodes exited with {bad}; logs in {graph.log_dir}"
    return Outcome(experiment.name, recording, reached, failure)


def _experiment_scenario(experiment, folder):
    """The scenario file the experiment's nodes read: its scenario with its overrides, the simulator
    starting paused on the first controller of the schedule and stopping at the
    experiment's duration (so every run records exactly that span of states).

    In the file (write_scenario_with), not as `-p active_controller:=rlc`, which a
    scenario's `pd` would override: the schedule's switch at t = 0 was then refused until
    rlc had answered a state (a race the demo once lost).
    """
    changes = {section: dict(values) for section, values in experiment.overrides.items()}
    changes.setdefault("simulator", {}).update(
        active_controller=experiment.first_controller, start_paused=True, duration=experiment.duration
    )
    return write_scenario_with(experiment.scenario, changes, folder / "scenario.yaml")


def _shortened(experiment, duration):
    """`experiment` lasting `duration` sim seconds, its switch times scaled alike."""
    scale = duration / experiment.duration
    return replace(
        experiment, duration=duration, schedule=tuple((t * scale, name) for t, name in experiment.schedule)
    )


def main(argv=None):
    names = [e.name for e in EXPERIMENTS]
    parser = argparse.ArgumentParser(
        prog="demo",
        description="Run the project's experiments through the node graph, record them to MCAP "
        "and write metrics.json and report.md.",
    )
    parser.add_argument("--output", default="runs/demo", help="output directory (default: runs/demo)")
    parser.add_argument(
        "--only",
        nargs="*",
        default=None,
        metavar="NAME",
        help=f"run only these experiments, at least one (of: {', '.join(names)})",
    )
    parser.add_argument(
        "--duration",
        type=positive_number("seconds"),
        default=None,
        help="sim seconds per experiment, switch times scaled alike (default: each experiment's own, "
        "the paper's 120 s)",
    )
    parser.add_argument(
        "--wall-timeout",
        type=positive_number("seconds"),
        default=600.0,
        help="give up an experiment after this many wall-clock seconds (default 600)",
    )
    args = parser.parse_args(argv)
    if args.only is not None and not args.only:
        parser.error(f"--only needs at least one experiment name, of: {', '.join(names)}")
    unknown = set(args.only or []) - set(names)
    if unknown:
        parser.error(f"unknown experiment(s) {', '.join(sorted(unknown))}; known: {', '.join(names)}")
    selected = [
        e if args.duration is None else _shortened(e, args.duration)
        for e in EXPERIMENTS
        if args.only is None or e.name in args.only
    ]
    output = Path(args.output)
    output.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(1, 100)))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    print(
        f"demo: {len(selected)} experiment(s), ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']}, output {output}/"
    )
    outcomes = []
    for k, experiment in enumerate(selected, 1):
        later = sum(e.duration for e in selected[k:])
        outcome = run_experiment(
            experiment,
            output,
            args.wall_timeout,
            Progress(k, len(selected), experiment.name, remaining_after=later),
        )
        if outcome.failure:
            print(f"demo: {experiment.name} failed: {outcome.failure}", file=sys.stderr)
            return 1
        outcomes.append(outcome)
    from recording_pkg.analysis.command import analyze

    report = analyze(
        [str(o.recording) for o in outcomes], str(output), [o.name for o in outcomes], screenshot=True
    )
    print("demo: recordings " + ", ".join(str(o.recording) for o in outcomes))
    print(f"demo: wrote {report} and {output / 'metrics.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
