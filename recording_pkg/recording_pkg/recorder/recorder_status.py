"""What the recorder says of itself on ~/status (diagnostic_msgs/DiagnosticArray, latched):
the file, its topic selection and the messages written per topic, so a tool can wait
until the recorder has what it must have (a paused graph resumed only once its first
state is being recorded).
"""

from collections.abc import Iterable, Mapping

from recording_pkg.recorder.settings import TopicSelection

STATUS_TOPIC = "status"  # ~/status: /recorder/status for the node named recorder
COUNT_PREFIX = "messages "  # a value per recorded topic: key 'messages /joint_states'
SELECTION_PREFIX = "select "  # 'select topics', 'select regex', 'select exclude'
SELECTION = ("topics", "regex", "exclude")
FILE_KEY = "file"


def status_values(
    path: str, counts: Mapping[str, int], selection: Mapping[str, str] | None = None
) -> list[tuple[str, str]]:
    """(key, value) pairs of the status: the file, the selection parameters (`topics`,
    `regex`, `exclude`), then the count of each topic."""
    chosen = [(SELECTION_PREFIX + name, str((selection or {}).get(name, ""))) for name in SELECTION]
    return [(FILE_KEY, path), *chosen] + [
        (COUNT_PREFIX + topic, str(n)) for topic, n in sorted(counts.items())
    ]


def recorded_selection(values: Iterable[tuple[str, str]]) -> TopicSelection:
    """The recorder's TopicSelection read back from a status's (key, value) pairs."""
    given = {key[len(SELECTION_PREFIX) :]: value for key, value in values if key.startswith(SELECTION_PREFIX)}
    return TopicSelection(*(given.get(name, "") for name in SELECTION))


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
