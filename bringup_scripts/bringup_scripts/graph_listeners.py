"""Who must listen before a paused simulator resumes, so a run is whole from t = 0.

One rule for `bringup`, `demo`, `shipsim-ctl resume` (and so `ros2 launch`) and the tests:
each controller subscribes to /joint_states; a recorder subscribes to the timing, state
and pose topics and to every controller's torques (it finds topics by polling the graph,
so it can follow /joint_states well before a controller's torque topic). Seen in the
graph is not yet matched (DDS discovery between two processes can lag seconds behind
what a third one sees), so then the paused state must be seen to arrive: a recorder
that has written the repeated topics and every controller's torque (an answer, so the
controller has the state too), or, without one, a torque from each controller.
"""

from collections.abc import Callable, Iterable, Mapping

RECORDED_FROM_START = (
    "/clock",
    "/joint_states",
    "/arm/tip_pose",
    "/arm/tip_pose_world",
    "/arm/active_controller_state",
    "/robot_description",
)


def torque_topic(controller: str) -> str:
    return f"/controllers/{controller}/joint_torque"


def graph_listeners(
    controllers: Iterable[str], recorder: str | None = None, records: Callable[[str], bool] | None = None
) -> dict[str, set[str]]:
    """{topic: node names that must subscribe to it} before the simulator resumes;
    `records(topic)`: whether the recorder's selection takes it (default: every topic)."""
    controllers = list(controllers)
    wanted = {"/joint_states": set(controllers)}
    if recorder is not None:
        for topic in [*RECORDED_FROM_START, *map(torque_topic, controllers)]:
            if records is None or records(topic):
                wanted.setdefault(topic, set()).add(recorder)
    return {topic: nodes for topic, nodes in wanted.items() if nodes}


# Re-sent while the simulator is paused (the tip poses once someone subscribes).
REPEATED_WHILE_PAUSED = ("/clock", "/joint_states", "/arm/tip_pose", "/arm/tip_pose_world")


def recorded_first(controllers: Iterable[str], records: Callable[[str], bool] | None = None) -> list[str]:
    """The topics a recorder must have written before the simulator resumes (those its
    selection takes, `records`)."""
    topics = [*REPEATED_WHILE_PAUSED, *map(torque_topic, controllers)]
    return [topic for topic in topics if records is None or records(topic)]


def unwritten(counts: Mapping[str, int], topics: Iterable[str]) -> list[str]:
    """Those of `topics` with no message in `counts` ({topic: messages written})."""
    return [topic for topic in topics if counts.get(topic, 0) < 1]


def missing_subscribers(
    subscribers_of: Callable[[str], Iterable[str]], wanted: Mapping[str, Iterable[str]]
) -> dict[str, list[str]]:
    """{topic: sorted node names} of `wanted` that `subscribers_of(topic)` does not list."""
    missing = {}
    for topic, nodes in wanted.items():
        lacking = sorted(set(nodes) - set(subscribers_of(topic)))
        if lacking:
            missing[topic] = lacking
    return missing


def describe_missing(missing: Mapping[str, Iterable[str]]) -> str:
    """'/topic lacks a, b; /other lacks c' ('' when nothing is missing)."""
    return "; ".join(f"{topic} lacks {', '.join(nodes)}" for topic, nodes in missing.items())


def node_subscribers(node) -> Callable[[str], list[str]]:
    """`subscribers_of` for an rclpy node: the names of the nodes subscribed to a topic."""
    return lambda topic: [info.node_name for info in node.get_subscriptions_info_by_topic(topic)]
