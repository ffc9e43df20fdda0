"""Rewrite what a damaged run holds (every complete chunk) as a finalised run file.

Tools that seek to the summary (rosbags, ros2 bag, Foxglove) refuse a file without one,
such as a recording ended by SIGKILL or a full disk; `recover` copies its schemas,
channels (with their QoS metadata), messages and metadata records into a new file with
a summary, which they all read.
"""
from recording_pkg import mcap_layout
from recording_pkg.run_reader import iter_messages, open_run
from recording_pkg.run_writer import RunWriter


def recover(path, output, overwrite=False):
    """Write the readable content of `path` to `output`; return {topic: messages copied}."""
    run = open_run(path)
    run.discover_channels()
    metadata = {name: entries for name, entries in run.metadata.items() if name != mcap_layout.ROSBAG2_METADATA_NAME}
    with RunWriter(output, overwrite=overwrite, metadata=metadata) as writer:
        for channel in run.channels.values():
            schema = run.schemas.get(channel.schema_id)
            if schema is None:
                continue
            writer.add_topic(channel.topic, schema.name, channel.metadata.get("offered_qos_profiles", ""),
                             channel.metadata.get("topic_type_hash", ""), definition=schema.data.decode("utf-8"))
        for channel, log_time, publish_time, data in iter_messages(run):
            if channel.schema_id in run.schemas:
                writer.write(channel.topic, data, log_time, publish_time)
        return {topic: count for topic, (_, count) in writer.topics().items()}
