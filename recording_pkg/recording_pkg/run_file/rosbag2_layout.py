"""What rosbag2's MCAP storage puts around the messages, so its tools read our files.

- header profile `ros2`; schemas named `pkg/msg/Type`, encoding `ros2msg` (text from
  `message_types.schema_text`); channel message encoding `cdr`;
- channel metadata `offered_qos_profiles` (YAML list of the publishers' QoS, the
  rosbag2 version 9 spelling: policy names in lower case, durations as sec/nsec) and
  `topic_type_hash` (RIHS01);
- a metadata record `rosbag2` whose `serialized_metadata` is the bag's metadata.yaml
  content (version 9) for the one file.
"""

import yaml

PROFILE = "ros2"
SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"
ROSBAG2_METADATA_NAME = "rosbag2"
ROSBAG2_VERSION = 9
ROS_DISTRO = "jazzy"

# rmw enum values, for files that store QoS policies as numbers (rosbag2 before version 9).
_POLICY_NAMES = {
    "history": ["system_default", "keep_last", "keep_all", "unknown"],
    "reliability": ["system_default", "reliable", "best_effort", "unknown", "best_available"],
    "durability": ["system_default", "transient_local", "volatile", "unknown", "best_available"],
    "liveliness": [
        "system_default",
        "automatic",
        "manual_by_node",
        "manual_by_topic",
        "unknown",
        "best_available",
    ],
}
INFINITE_NS = 2**63 - 1  # RMW_DURATION_INFINITE
_DURATIONS = ("deadline", "lifespan", "liveliness_lease_duration")


def qos_profile(
    history="keep_last",
    depth=0,
    reliability="reliable",
    durability="volatile",
    deadline_ns=INFINITE_NS,
    lifespan_ns=INFINITE_NS,
    liveliness="automatic",
    liveliness_lease_duration_ns=INFINITE_NS,
    avoid_ros_namespace_conventions=False,
):
    """One offered QoS profile as rosbag2 writes it (policy names, durations as sec/nsec)."""

    def duration(ns):
        return {"sec": int(ns) // 1_000_000_000, "nsec": int(ns) % 1_000_000_000}

    for policy, value in (
        ("history", history),
        ("reliability", reliability),
        ("durability", durability),
        ("liveliness", liveliness),
    ):
        if value not in _POLICY_NAMES[policy]:
            raise ValueError(f"QoS {policy} {value!r} is not one of {', '.join(_POLICY_NAMES[policy])}")
    return {
        "history": history,
        "depth": int(depth),
        "reliability": reliability,
        "durability": durability,
        "deadline": duration(deadline_ns),
        "lifespan": duration(lifespan_ns),
        "liveliness": liveliness,
        "liveliness_lease_duration": duration(liveliness_lease_duration_ns),
        "avoid_ros_namespace_conventions": bool(avoid_ros_namespace_conventions),
    }


def qos_profiles_yaml(profiles):
    """The `offered_qos_profiles` value: a YAML list of `qos_profile` dicts ('' for none)."""
    if not profiles:
        return ""
    return yaml.safe_dump(list(profiles), default_flow_style=False, sort_keys=False).strip()


def parse_qos_profiles(text):
    """`offered_qos_profiles` YAML -> list of `qos_profile`-style dicts, durations in ns.

    Accepts the version 9 names and the older numeric enums; a malformed value raises
    ValueError naming it.
    """
    if not text or not text.strip():
        return []
    try:
        items = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise ValueError(f"offered_qos_profiles is not YAML: {error}") from None
    if not isinstance(items, list):
        raise ValueError("offered_qos_profiles is not a list")
    profiles = []
    for item in items:
        try:
            profile = {}
            for policy, names in _POLICY_NAMES.items():
                value = item[policy]
                profile[policy] = names[value] if isinstance(value, int) else str(value).lower()
            profile["depth"] = int(item.get("depth", 0))
            for name in _DURATIONS:
                value = item[name]
                profile[name + "_ns"] = int(value["sec"]) * 1_000_000_000 + int(value["nsec"])
            profile["avoid_ros_namespace_conventions"] = bool(
                item.get("avoid_ros_namespace_conventions", False)
            )
        except (KeyError, TypeError, IndexError, ValueError) as error:
            raise ValueError(f"offered_qos_profiles entry {item!r} is malformed ({error})") from None
        profiles.append(profile)
    return profiles


def channel_metadata(qos_yaml, type_hash):
    return {"offered_qos_profiles": qos_yaml or "", "topic_type_hash": type_hash or ""}


def rosbag2_metadata(file_name, topics, start_ns, end_ns, compression):
    """`serialized_metadata` text; `topics`: (name, type, qos_yaml, type_hash, count) tuples."""
    count = sum(t[4] for t in topics)
    duration = max(0, end_ns - start_ns) if count else 0
    start = start_ns if count else 0
    info = {
        "version": ROSBAG2_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": name,
                    "type": type_name,
                    "serialization_format": MESSAGE_ENCODING,
                    "offered_qos_profiles": yaml.safe_load(qos_yaml) if qos_yaml else [],
                    "type_description_hash": type_hash,
                },
                "message_count": n,
            }
            for name, type_name, qos_yaml, type_hash, n in topics
        ],
        # Chunk compression is MCAP's own, invisible to rosbag2 (its "storage" compression).
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [file_name],
        "files": [
            {
                "path": file_name,
                "starting_time": {"nanoseconds_since_epoch": start},
                "duration": {"nanoseconds": duration},
                "message_count": count,
            }
        ],
        "custom_data": {"chunk_compression": compression},
        "ros_distro": ROS_DISTRO,
    }
    return yaml.safe_dump(info, default_flow_style=False, sort_keys=False)
