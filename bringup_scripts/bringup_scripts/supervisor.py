"""The demo's own rclpy node: follows /clock, switches controllers on schedule, waits."""

import time

import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from std_srvs.srv import Trigger

from bringup_scripts.resume_readiness import ResumeReadiness
from shipsim_common import qos
from shipsim_common.stamps import NS_PER_S, time_to_ns


class Supervisor:
    """Owns a private rclpy context, so it can live inside any command."""

    def __init__(self, schedule):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node("demo_supervisor", context=self.context)
        self.clock = 0.0
        self.schedule = list(schedule)
        self.node.create_subscription(Clock, "/clock", self._on_clock, qos.CLOCK)
        self.selector = self.node.create_publisher(String, "/arm/active_controller", qos.LATCHED)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _on_clock(self, message):
        self.clock = time_to_ns(message.clock) / NS_PER_S

    def wait_for_node(self, full_name, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            names = {f"{ns.rstrip('/')}/{n}" for n, ns in self.node.get_node_names_and_namespaces()}
            if full_name in names:
                return True
            self.executor.spin_once(timeout_sec=0.1)
        return False

    def wait_until_ready(self, controllers, recorder, timeout):
        """Wait until the paused simulator may resume (resume_readiness): '' or, after
        `timeout` s, what is still missing."""
        readiness = ResumeReadiness(self.node, controllers, recorder)
        deadline = time.monotonic() + timeout
        try:
            while not readiness.ready() and time.monotonic() <= deadline:
                self.executor.spin_once(timeout_sec=0.1)
            return readiness.why_not
        finally:
            readiness.close()

    def trigger(self, service, timeout=10.0):
        """Call a std_srvs/Trigger service; return '' or why it failed."""
        client = self.node.create_client(Trigger, service)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                return f"service {service} not available"
            future = client.call_async(Trigger.Request())
            self.executor.spin_until_future_complete(future, timeout_sec=timeout)
            result = future.result()
            if result is None or not result.success:
                return f"{service} failed: {getattr(result, 'message', 'no answer')}"
            return ""
        finally:
            self.node.destroy_client(client)

    def run_until(self, duration, wall_timeout, dead, progress):
        """Spin until /clock ≥ duration; return '' or why it stopped early."""
        deadline = time.monotonic() + wall_timeout
        while self.clock < duration:
            while self.schedule and self.schedule[0][0] <= self.clock:
                self.selector.publish(String(data=self.schedule.pop(0)[1]))
            self.executor.spin_once(timeout_sec=0.05)
            progress(self.clock, duration)
            died = dead()
            if died:
                return "; ".join(f"{name} exited with {status}: {tail}" for name, status, tail in died)
            if time.monotonic() > deadline:
                return (
                    f"sim time reached only {self.clock:.2f} s of {duration} s in {wall_timeout} s wall time"
                )
        return ""

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
