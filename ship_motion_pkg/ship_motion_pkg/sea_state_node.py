"""Node `sea_state`: deck motion on /ship/odom, /ship/accel, /ship/imu, /ship/wave_elevation.

Samples lie on the integer-nanosecond grid k·round(1e9/publish_rate) and are published
ahead of the simulator's /clock, up to `lookahead` seconds past the newest clock (from
t = 0 before any clock), with QoS SHIP_MOTION so a late joiner gets what is already out
(docs/design.md, lockstep protocol). The look-ahead is topped up once less than half of
it is left, so samples go out in batches; a look-ahead too short for the simulator's
next step is refused at start (lookahead.check_lookahead). Parameters are fixed after
start-up: a change out of range is refused with its allowed range, any other is refused
as fixed.

A /clock earlier than the one before (a new simulator, a replay looping) restarts the
samples at the new time, with one warning: a fresh GridSampler of the same parameters
gives the same deck motion bits (grid-aligned blocks), but the IMU noise stream restarts
at the first block asked for, so with imu_accel_noise or imu_gyro_noise set the /ship/imu
noise after a jump past the first block differs from the first pass (the warning says so).
A sea_state started into a run under way (its first /clock past its look-ahead) goes on
from that clock, as after a jump.
"""

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import AccelStamped, PointStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMessage
from sensor_msgs.msg import Imu
from shipsim_common import qos
from shipsim_common.node_main import EventsLoop, run_node
from shipsim_common.ros_parameters import declare_parameters
from shipsim_common.stamps import NS_PER_S, ns_to_time, seconds_to_ns, time_to_ns

from ship_motion_pkg.deck_motion import DeckMotionModel
from ship_motion_pkg.grid_sampling import BLOCK, GridSampler
from ship_motion_pkg.imu_model import ImuModel
from ship_motion_pkg.lookahead import check_lookahead, top_up_end
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS

DIAGNOSTICS_PERIOD = 1.0  # s, wall clock


class SeaStateNode(Node):
    """Publishes the deck motion of its parameters on the sample grid, ahead of /clock."""

    def __init__(self):
        super().__init__("sea_state")
        params = declare_parameters(self, SEA_STATE_PARAMETERS)
        check_lookahead(params, qos.SHIP_MOTION.depth)
        self.params = params
        self.period_ns = int(round(NS_PER_S / params["publish_rate"]))
        self.lookahead_ns = seconds_to_ns(params["lookahead"])
        self.sampler = GridSampler(
            DeckMotionModel.from_parameters(params), ImuModel.from_parameters(params), self.period_ns
        )
        self.description = (
            f"{params['motion_model']} sea_state={params['sea_state']} spectrum={params['spectrum']} "
            f"vessel={params['vessel']} heading={params['wave_heading']:g} "
            f"speed={params['ship_speed']:g}"
        )
        self.next_index = 0
        self.samples_published = 0  # every one out, those sent again after a /clock jump back included
        self.newest_clock_ns = None  # the latest /clock received (earlier ones restart the samples)
        self.odom = self.create_publisher(Odometry, "/ship/odom", qos.SHIP_MOTION)
        self.accel = self.create_publisher(AccelStamped, "/ship/accel", qos.SHIP_MOTION)
        self.imu_out = self.create_publisher(Imu, "/ship/imu", qos.SHIP_MOTION)
        self.wave = self.create_publisher(PointStamped, "/ship/wave_elevation", qos.SHIP_MOTION)
        self.diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_subscription(ClockMessage, "/clock", self.on_clock, qos.CLOCK)
        self.create_timer(DIAGNOSTICS_PERIOD, self.report, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.publish_until(self.lookahead_ns)

    def on_clock(self, message):
        now = time_to_ns(message.clock)
        if self.newest_clock_ns is not None and now < self.newest_clock_ns:
            self.restart_at(now)
        elif self.newest_clock_ns is None and now > self.next_index * self.period_ns:
            self.join_at(now)
        self.newest_clock_ns = now
        end = top_up_end((self.next_index - 1) * self.period_ns, now, self.lookahead_ns, self.period_ns)
        if end is not None:
            self.publish_until(end)

    def restart_at(self, clock_ns):
        """Samples from the grid point at or before `clock_ns` again, from a fresh sampler
        (GridSampler cannot go back)."""
        first = clock_ns // self.period_ns
        noisy = self.params["imu_accel_noise"] > 0.0 or self.params["imu_gyro_noise"] > 0.0
        noise = (
            " (the IMU noise stream restarts here: /ship/imu noise differs from the first pass)"
            if noisy and first >= BLOCK
            else ""
        )
        self.get_logger().warning(
            f"/clock went back from {self.newest_clock_ns / NS_PER_S:.6f} s to {clock_ns / NS_PER_S:.6f} s: "
            f"publishing the deck motion again from t = {first * self.period_ns / NS_PER_S:.6f} s{noise}"
        )
        self.sampler = GridSampler(self.sampler.model, ImuModel.from_parameters(self.params), self.period_ns)
        self.next_index = first

    def join_at(self, clock_ns):
        """A sea_state started into a run under way (restarted after a crash): its first
        /clock is past what it has published, so it goes on from the grid point at or
        before that clock instead of publishing the whole run since t = 0."""
        first = clock_ns // self.period_ns
        self.get_logger().info(
            f"joining a run at /clock = {clock_ns / NS_PER_S:.6f} s: publishing the deck motion "
            f"from t = {first * self.period_ns / NS_PER_S:.6f} s"
        )
        self.next_index = first

    def publish_until(self, end_ns):
        """Publish every grid sample not yet out with a stamp ≤ end_ns, in stamp order."""
        last = end_ns // self.period_ns
        if last < self.next_index:
            return
        # Serialized (deck_cdr): building the messages in Python costs more than the sample.
        for sample in self.sampler.samples(self.next_index, last):
            self.odom.publish(sample.odom)
            self.accel.publish(sample.accel)
            self.imu_out.publish(sample.imu)
            self.wave.publish(sample.wave_elevation)
        self.samples_published += last + 1 - self.next_index
        self.next_index = last + 1

    def report(self):
        status = DiagnosticStatus(
            level=DiagnosticStatus.OK,
            name="sea_state",
            hardware_id="sea_state",
            message="publishing deck motion ahead of /clock",
        )
        newest = "none" if self.newest_clock_ns is None else str(self.newest_clock_ns)
        status.values = [
            KeyValue(key=k, value=v)
            for k, v in [
                ("model", self.description),
                ("samples_published", str(self.samples_published)),
                ("newest_stamp_ns", str((self.next_index - 1) * self.period_ns)),
                ("newest_clock_ns", newest),
                ("period_ns", str(self.period_ns)),
                ("lookahead_ns", str(self.lookahead_ns)),
            ]
        ]
        array = DiagnosticArray(status=[status])
        array.header.stamp = ns_to_time(self.newest_clock_ns or 0)
        self.diagnostics.publish(array)


def main(args=None):
    return run_node(SeaStateNode, args, executor=EventsLoop(), parameters=SEA_STATE_PARAMETERS)


if __name__ == "__main__":
    raise SystemExit(main())
