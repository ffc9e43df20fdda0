"""A throwaway rclpy node in the test process for looking at the graph of spawned nodes."""

import time

import rclpy
from rclpy.node import Node


class GraphProbe:
    """Context manager: an initialised context with one node, shut down on exit."""

    def __init__(self, name="graph_probe"):
        self.name = name

    def __enter__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node(self.name, context=self.context)
        return self

    def __exit__(self, *exc):
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def wait_for_node(self, full_name, timeout, alive=lambda: True):
        """True once `full_name` (e.g. '/ns/name') is in the graph; False on timeout or death."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and alive():
            names = {f"{ns.rstrip('/')}/{n}" for n, ns in self.node.get_node_names_and_namespaces()}
            if full_name in names:
                return True
            time.sleep(0.1)
        return False
