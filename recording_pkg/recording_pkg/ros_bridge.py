"""The rclpy side of the run format: message classes by type name, QoS to and from rosbag2 dicts."""

import importlib

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

from recording_pkg.run_file import rosbag2_layout
from recording_pkg.run_file.message_types import full_name

_POLICIES = {
    "history": HistoryPolicy,
    "reliability": ReliabilityPolicy,
    "durability": DurabilityPolicy,
    "liveliness": LivelinessPolicy,
}
_DURATIONS = ("deadline", "lifespan", "liveliness_lease_duration")


def message_class(type_name):
    """The Python message class of `pkg/msg/Type`, or None when its package is not installed."""
    package, _, name = full_name(type_name).split("/")
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError):
        return None


def offered_profile(qos):
    """A discovered publisher's QoSProfile as a `rosbag2_layout.qos_profile` dict."""
    values = {name: getattr(qos, name).name.lower() for name in _POLICIES}
    return rosbag2_layout.qos_profile(
        depth=qos.depth,
        avoid_ros_namespace_conventions=qos.avoid_ros_namespace_conventions,
        **{f"{name}_ns": getattr(qos, name).nanoseconds for name in _DURATIONS},
        **values,
    )


def qos_from_profile(profile):
    """rclpy QoSProfile of a dict with history/depth/reliability/durability (+ optional rest).

    'unknown' policies become the system default; durations that are 0 or infinite stay
    at rclpy's default (no deadline, lifespan or lease).
    """
    kwargs = {}
    for name, policy in _POLICIES.items():
        if name in profile:
            value = profile[name].upper()
            kwargs[name] = policy.SYSTEM_DEFAULT if value == "UNKNOWN" else policy[value]
    if kwargs.get("history") in (None, HistoryPolicy.SYSTEM_DEFAULT):
        kwargs["history"] = HistoryPolicy.KEEP_LAST
    kwargs["depth"] = max(1, int(profile.get("depth", 1)))
    for name in _DURATIONS:
        ns = profile.get(name + "_ns", 0)
        if 0 < ns < rosbag2_layout.INFINITE_NS:
            kwargs[name] = Duration(nanoseconds=ns)
    return QoSProfile(**kwargs)
