"""What the recorder says of itself on ~/status (diagnostic_msgs/DiagnosticArray, latched):
the file and the messages written per topic, so a tool can wait until the recorder has
what it must have (a paused graph resumed only once its first state is being recorded).
"""

from collections.abc import Iterable, Mapping

STATUS_TOPIC = "status"  # ~/status: /recorder/status for the node named recorder
COUNT_PREFIX = "messages "  # a value per recorded topic: key 'messages /joint_states'
FILE_KEY = "file"


def status_values(path: str, counts: Mapping[str, int]) -> list[tuple[str, str]]:
    """(key, value) pairs of the status: the file, then the count of each topic."""
    return [(FILE_KEY, path)] + [(COUNT_PREFIX + topic, str(n)) for topic, n in sorted(counts.items())]


def recorded_counts(values: Iterable[tuple[str, str]]) -> dict[str, int]:
    """{topic: messages written} read back from a status's (key, value) pairs."""
    counts = {}
    for key, value in values:
        if key.startswith(COUNT_PREFIX):
            try:
                counts[key[len(COUNT_PREFIX) :]] = int(value)
            except ValueError:
                continue  # not a count: another writer's key
    return counts
