"""recover: rewrite what a damaged run holds (every complete chunk) as a finalised run file.

Tools that seek to the summary (rosbags, ros2 bag, Foxglove) refuse a file without one,
such as a recording ended by SIGKILL or a full disk; `recover` copies its schemas,
channels (with their QoS metadata), messages and metadata records, read with the
library's records (reader), into a new file written by the library (writer).
"""

import argparse
import os
import sys

from recording_pkg.run_file import rosbag2_layout
from recording_pkg.run_file.message_types import DefinitionError
from recording_pkg.run_file.reader import RunFileError, iter_messages, open_run
from recording_pkg.run_file.writer import RunWriteError, RunWriter


def recover(path, output, overwrite=False, notes=None):
    """Write the readable content of `path` to `output`; return {topic: messages copied}.

    The reader's one line about what was cut or damaged, if any, is appended to `notes`.
    """
    if os.path.exists(output) and os.path.exists(path) and os.path.samefile(path, output):
        raise RunWriteError(f"{output} is the file being recovered; write the recovered run to another file")
    if os.path.exists(output) and not overwrite:
        raise RunWriteError(f"{output} exists; give --overwrite (overwrite=True from Python) to replace it")
    run = open_run(path)
    # Written beside the output and moved onto it only when complete: an interrupted
    # recovery leaves no file that looks finished.
    partial = f"{output}.partial"
    writer = None
    try:
        run.discover_channels()
        metadata = {
            name: entries
            for name, entries in run.metadata.items()
            if name != rosbag2_layout.ROSBAG2_METADATA_NAME
        }
        writer = RunWriter(partial, overwrite=True, metadata=metadata)
        for channel in run.channels.values():
            schema = run.schemas.get(channel.schema_id)
            if schema is None:
                continue
            writer.add_topic(
                channel.topic,
                schema.name,
                channel.metadata.get("offered_qos_profiles", ""),
                channel.metadata.get("topic_type_hash", ""),
                definition=schema.data.decode("utf-8"),
            )
        for channel, log_time, publish_time, data in iter_messages(run):
            if channel.schema_id in run.schemas:
                writer.write(channel.topic, data, log_time, publish_time)
        counts = {topic: count for topic, (_, count) in writer.topics().items()}
        writer.close()
        os.replace(partial, output)
        if notes is not None and run.truncated:
            notes.append(run.truncated)
        return counts
    except BaseException:
        if writer is not None:
            try:
                writer.close()
            except RunWriteError:
                pass
        if os.path.exists(partial):
            os.remove(partial)
        raise
    finally:
        run.close()


def parser():
    result = argparse.ArgumentParser(
        prog="recover",
        description="Rewrite a run file that was cut short (SIGKILL, full disk) or damaged into a complete MCAP "
        "file with a summary, keeping every complete chunk: schemas, channels with their QoS, "
        "messages and the run's metadata.",
        epilog="Example: recover runs/killed.mcap -o runs/killed_fixed.mcap",
    )
    result.add_argument("run", help="the damaged MCAP run file")
    result.add_argument("-o", "--output", required=True, help="the complete MCAP file to write")
    result.add_argument("--overwrite", action="store_true", help="replace --output if it exists")
    return result


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        notes = []
        counts = recover(args.run, args.output, args.overwrite, notes)
    except (RunFileError, RunWriteError, DefinitionError, ValueError) as error:
        print(f"recover: {error}", file=sys.stderr)
        return 2
    for note in notes:
        print(f"recover: {note}", file=sys.stderr)
    total = sum(counts.values())
    print(
        f"recover: wrote {args.output}: {total} messages on {len(counts)} topics"
        + "".join(f"\n  {topic}: {n}" for topic, n in sorted(counts.items()))
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
