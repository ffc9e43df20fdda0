"""`shipsim-ctl`: control a running graph from a terminal, without ros2cli.

Each subcommand does what one stock `ros2` line does (docs/running.md lists them side
by side), with the QoS the topics need:

  switch NAME                 /arm/active_controller (std_msgs/String, reliable, transient-local,
                              depth 1), then waits for the simulator's confirmation on
                              /arm/active_controller_state
  setpoint --deck X Y Z       /arm/setpoint (geometry_msgs/PointStamped, frame_id deck | world)
  setpoint --world X Y Z
  setpoint --joints Q1 Q2 ..  /arm/setpoint_joints (sensor_msgs/JointState, positions)
  wrench FX FY FZ [--torque TX TY TZ] [--frame world|deck] [--duration S]
                              /arm/tip_wrench (geometry_msgs/WrenchStamped) stamped with the
                              latest /clock (the simulator refuses later stamps); with
                              --duration a zero wrench S simulated seconds later
  pause | resume | reset      /simulator/<service> (std_srvs/Trigger)
  resume --after NODE .. [--recorder NODE]
                              first waits until those controllers answer the paused state
                              and the recorder has written it and their answers
  step N                      /simulator/step N times (paused only)
  status                      the simulator's /diagnostics and the nodes in the graph

Exit status 0 on success, 1 when the graph did not answer (no simulator, a refused
switch), 2 for bad input.
"""

import argparse
import sys
import time

from shipsim_common.argument_types import finite_number, positive_count, positive_number

USAGE_ERROR = 2
FAILED = 1
SETTLE = 1.0  # [s] wall the matched subscribers must stay the same before a volatile publish
NODES_WAIT = 5.0  # [s] wall `status` waits at most for the controllers the simulator hears


class Failure(Exception):
    pass


class Ctl:
    """A short-lived rclpy node in a context of its own."""

    def __init__(self, name="shipsim_ctl"):
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)

    def spin_until(self, predicate, timeout):
        deadline = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.05)
        return True

    def publish_to_subscribers(self, kind, topic, message, qos, timeout, who="a subscriber"):
        """Publish `message` once a subscriber matched; wait until the reliable readers have it."""
        from rclpy.duration import Duration

        publisher = self.node.create_publisher(kind, topic, qos)
        if not self.spin_until(lambda: publisher.get_subscription_count() > 0, timeout):
            raise Failure(
                f"no subscriber on {topic} in {timeout:g} s ({who}: is the graph running, "
                f"on ROS_DOMAIN_ID this shell has?)"
            )
        # Every subscriber matched, which a new participant learns over about a second (a
        # volatile topic's late match misses the message): the count steady for SETTLE s.
        seen = {"count": -1, "since": time.monotonic()}

        def settled():
            count = min(
                publisher.get_subscription_count(), len(self.node.get_subscriptions_info_by_topic(topic))
            )
            if count != seen["count"]:
                seen.update(count=count, since=time.monotonic())
            return time.monotonic() - seen["since"] >= SETTLE

        self.spin_until(settled, timeout)
        publisher.publish(message if not callable(message) else message())
        publisher.wait_for_all_acked(Duration(seconds=5.0))
        return publisher

    def latest_clock(self, timeout):
        from rosgraph_msgs.msg import Clock
        from shipsim_common import qos

        seen = []
        subscription = self.node.create_subscription(
            Clock, "/clock", lambda m: seen.append(m.clock), qos.CLOCK
        )
        try:
            if not self.spin_until(lambda: seen, timeout):
                raise Failure(
                    f"no /clock in {timeout:g} s: is the simulator running (and not paused before t = 0)?"
                )
            self.spin_until(lambda: False, 0.05)
            return seen[-1]
        finally:
            self.node.destroy_subscription(subscription)

    def trigger(self, service, timeout):
        from std_srvs.srv import Trigger

        client = self.node.create_client(Trigger, service)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                raise Failure(f"service {service} not available in {timeout:g} s: is the simulator running?")
            future = client.call_async(Trigger.Request())
            self.executor.spin_until_future_complete(future, timeout_sec=timeout)
            result = future.result()
            if result is None:
                raise Failure(f"{service}: no answer in {timeout:g} s")
            return result
        finally:
            self.node.destroy_client(client)


def switch(ctl, args):
    from shipsim_common import qos
    from std_msgs.msg import String

    confirmed = []
    ctl.node.create_subscription(
        String, "/arm/active_controller_state", lambda m: confirmed.append(m.data), qos.LATCHED
    )
    ctl.publish_to_subscribers(
        String, "/arm/active_controller", String(data=args.name), qos.LATCHED, args.timeout, "the simulator"
    )
    if not ctl.spin_until(lambda: confirmed and confirmed[-1] == args.name, args.timeout):
        now = confirmed[-1] if confirmed else "unknown"
        raise Failure(
            f"switch to {args.name} not confirmed in {args.timeout:g} s (active: {now}; the simulator's "
            "log says why: an unknown controller, or one that is not running; a paused lockstep "
            "simulator makes a switch at its next step)"
        )
    print(f"active controller: {args.name}")


def setpoint(ctl, args):
    from shipsim_common import qos

    if args.joints is not None:
        from sensor_msgs.msg import JointState

        message = JointState(position=[float(v) for v in args.joints])
        if args.names:
            if len(args.names) != len(args.joints):
                raise ValueError(f"--names has {len(args.names)} names for {len(args.joints)} positions")
            message.name = list(args.names)
        ctl.publish_to_subscribers(
            JointState, "/arm/setpoint_joints", message, qos.STATE, args.timeout, "a controller"
        )
        print(f"joint setpoint {list(message.position)} sent (each controller logs whether it holds it)")
        return
    from geometry_msgs.msg import PointStamped

    frame, values = ("deck", args.deck) if args.deck is not None else ("world", args.world)
    message = PointStamped()
    message.header.frame_id = frame
    message.point.x, message.point.y, message.point.z = (float(v) for v in values)
    ctl.publish_to_subscribers(
        PointStamped, "/arm/setpoint", message, qos.STATE, args.timeout, "a controller"
    )
    print(f"{frame} setpoint {[float(v) for v in values]} sent (each controller logs whether it holds it)")


def wrench(ctl, args):
    from geometry_msgs.msg import WrenchStamped
    from shipsim_common import qos

    def message(force, torque, stamp):
        m = WrenchStamped()
        m.header.frame_id = args.frame
        m.header.stamp = stamp
        m.wrench.force.x, m.wrench.force.y, m.wrench.force.z = (float(v) for v in force)
        m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z = (float(v) for v in torque)
        return m

    start = ctl.latest_clock(args.timeout)
    publisher = ctl.publish_to_subscribers(
        WrenchStamped,
        "/arm/tip_wrench",
        message(args.force, args.torque, start),
        qos.STATE,
        args.timeout,
        "the simulator",
    )
    t0 = start.sec + start.nanosec * 1e-9
    print(f"tip wrench force {args.force} N, torque {args.torque} N m ({args.frame}) from t = {t0:.3f} s")
    if args.duration is None:
        return
    from rclpy.duration import Duration
    from rosgraph_msgs.msg import Clock

    now = [start]
    ctl.node.create_subscription(Clock, "/clock", lambda m: now.append(m.clock), qos.CLOCK)
    end = t0 + args.duration
    if not ctl.spin_until(
        lambda: now[-1].sec + now[-1].nanosec * 1e-9 >= end, args.duration * 1000 + args.timeout
    ):
        raise Failure("the clock stopped before the wrench's end; it stays applied (send wrench 0 0 0)")
    publisher.publish(message((0, 0, 0), (0, 0, 0), now[-1]))
    publisher.wait_for_all_acked(Duration(seconds=5.0))
    t1 = now[-1].sec + now[-1].nanosec * 1e-9
    print(f"tip wrench removed at t = {t1:.3f} s")


def service(name):
    def call(ctl, args):
        result = ctl.trigger(f"/{args.simulator}/{name}", args.timeout)
        print(result.message)
        if not result.success:
            raise Failure(f"{name} refused: {result.message}")

    return call


def resume(ctl, args):
    """~/resume, with --after/--recorder: once those nodes have the paused state (a graph
    started paused, so that its controllers and recorder have every state from t = 0)."""
    from bringup_scripts.resume_readiness import ResumeReadiness

    if args.after or args.recorder:
        readiness = ResumeReadiness(ctl.node, args.after or (), args.recorder)
        done = ctl.spin_until(readiness.ready, args.timeout)
        readiness.close()
        if not done:
            raise Failure(f"after {args.timeout:g} s, {readiness.why_not}; not resumed")
    service("resume")(ctl, args)


def step(ctl, args):
    for _ in range(args.count):
        result = ctl.trigger(f"/{args.simulator}/step", args.timeout)
        if not result.success:
            raise Failure(f"step refused: {result.message}")
    print(result.message)


def status(ctl, args):
    from diagnostic_msgs.msg import DiagnosticArray
    from shipsim_common import qos
    from std_msgs.msg import String

    found, active = {}, []
    ctl.node.create_subscription(
        DiagnosticArray, "/diagnostics", lambda m: found.update({s.name: s for s in m.status}), qos.STATE
    )
    ctl.node.create_subscription(
        String, "/arm/active_controller_state", lambda m: active.append(m.data), qos.LATCHED
    )
    if not ctl.spin_until(lambda: "simulator" in found, args.timeout):
        raise Failure(f"no /diagnostics from the simulator in {args.timeout:g} s: is it running?")
    ctl.spin_until(lambda: active, 1.0)
    seen = {"nodes": None, "since": time.monotonic()}

    started = time.monotonic()

    def nodes_settled():
        # A new participant learns the graph over a second or, when an announcement was
        # missed, a few: settled once steady and holding the controllers the simulator hears
        # (a killed one it still counts until its lease ends: at most NODES_WAIT).
        names = sorted(
            f"{ns.rstrip('/')}/{n}"
            for n, ns in ctl.node.get_node_names_and_namespaces()
            if n != ctl.node.get_name()
        )
        if names != seen["nodes"]:
            seen.update(nodes=names, since=time.monotonic())
        heard = {kv.key: kv.value for kv in found["simulator"].values}.get("controllers_publishing", "")
        known = {name.rsplit("/", 1)[-1] for name in names}
        steady = time.monotonic() - seen["since"] >= SETTLE
        return steady and (set(heard.split()) <= known or time.monotonic() - started >= NODES_WAIT)

    ctl.spin_until(nodes_settled, args.timeout)
    nodes = seen["nodes"]
    values = {kv.key: kv.value for kv in found["simulator"].values}
    print(
        f"sim time: {values.get('t')} s ({values.get('mode')}, {values.get('real_time_factor')}x real time"
        f"{', paused' if values.get('paused') == 'True' else ''})"
    )
    print(f"active controller: {active[-1] if active else values.get('active_controller')}")
    print(
        f"watchdog: {values.get('watchdog_events')} event(s), {values.get('watchdog_steps')} step(s), "
        f"policy {values.get('watchdog_policy')}{', ACTIVE' if values.get('watchdog_active') == 'True' else ''}"
    )
    print(
        f"rejected commands: {values.get('rejected_commands')}, tip wrenches: {values.get('rejected_tip_wrenches')}"
    )
    print(f"simulator says: {found['simulator'].message}")
    print(f"nodes: {' '.join(nodes)}")


def build_parser():
    parser = argparse.ArgumentParser(
        prog="shipsim-ctl",
        description="Control a running simulator graph (started by bringup or by hand) "
        "from a terminal, without the ros2 command.",
        epilog="Examples: shipsim-ctl switch ship_ff; shipsim-ctl setpoint --deck 0.8 0.0 2.7; "
        "shipsim-ctl wrench 0 0 -500 --duration 2; shipsim-ctl pause; shipsim-ctl step 10; shipsim-ctl status",
    )
    parser.add_argument(
        "--timeout",
        type=positive_number("seconds"),
        default=10.0,
        help="wall seconds to wait for the graph (default 10)",
    )
    parser.add_argument(
        "--simulator", default="simulator", help="the simulator's node name (default simulator)"
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    p = commands.add_parser("switch", help="make NAME the active controller (confirmed by the simulator)")
    p.add_argument("name", metavar="NAME")
    p.set_defaults(run=switch)
    p = commands.add_parser("setpoint", help="a tip target in the deck or world frame, or joint positions")
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument(
        "--deck", nargs=3, type=finite_number, metavar=("X", "Y", "Z"), help="tip target in m, deck frame"
    )
    group.add_argument(
        "--world", nargs=3, type=finite_number, metavar=("X", "Y", "Z"), help="tip target in m, world frame"
    )
    group.add_argument(
        "--joints",
        nargs="+",
        type=finite_number,
        metavar="Q",
        help="joint positions in rad (m), in the arm's joint order",
    )
    p.add_argument(
        "--names", nargs="+", metavar="JOINT", help="with --joints: the joint names, in that order"
    )
    p.set_defaults(run=setpoint)
    p = commands.add_parser("wrench", help="an external force (and torque) on the tip")
    p.add_argument("force", nargs=3, type=finite_number, metavar=("FX", "FY", "FZ"), help="force in N")
    p.add_argument(
        "--torque",
        nargs=3,
        type=finite_number,
        default=[0.0, 0.0, 0.0],
        metavar=("TX", "TY", "TZ"),
        help="moment in N m (default 0 0 0)",
    )
    p.add_argument(
        "--frame", choices=("world", "deck"), default="world", help="frame of the vectors (default world)"
    )
    p.add_argument(
        "--duration",
        type=positive_number("seconds"),
        metavar="S",
        help="remove it after S simulated seconds (default: it stays until the next wrench)",
    )
    p.set_defaults(run=wrench)
    for name, text in (
        ("pause", "pause the simulator"),
        ("reset", "reset the arm to its initial joint state"),
    ):
        commands.add_parser(name, help=text).set_defaults(run=service(name))
    p = commands.add_parser("resume", help="resume the simulator")
    p.add_argument(
        "--after",
        nargs="+",
        metavar="NODE",
        help="first wait (up to --timeout) until these controllers subscribe to /joint_states and "
        "answer the paused state",
    )
    p.add_argument(
        "--recorder",
        metavar="NODE",
        help="also wait until this recorder node subscribes to what it must have from t = 0 and its "
        "~/status shows the paused state and each --after controller's answer written",
    )
    p.set_defaults(run=resume)
    p = commands.add_parser("step", help="N steps while paused")
    p.add_argument("count", type=positive_count, metavar="N")
    p.set_defaults(run=step)
    commands.add_parser(
        "status", help="sim time, real-time factor, active controller, watchdog, nodes"
    ).set_defaults(run=status)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    ctl = Ctl()
    try:
        args.run(ctl, args)
    except ValueError as error:
        print(f"shipsim-ctl: {error}", file=sys.stderr)
        return USAGE_ERROR
    except Failure as error:
        print(f"shipsim-ctl: {error}", file=sys.stderr)
        return FAILED
    except KeyboardInterrupt:
        return FAILED
    finally:
        ctl.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
