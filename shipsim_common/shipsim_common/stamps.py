"""Sim time as integer nanoseconds, so lockstep stamps match exactly (no float drift)."""

import struct

from builtin_interfaces.msg import Time

NS_PER_S = 1_000_000_000
_STAMP_BYTES = {"<": struct.Struct("<iI"), ">": struct.Struct(">iI")}


def seconds_to_ns(seconds):
    return int(round(seconds * NS_PER_S))


def ns_to_time(ns):
    return Time(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)


def time_to_ns(stamp):
    return stamp.sec * NS_PER_S + stamp.nanosec


def header_stamp_ns(data):
    """The stamp [int ns] a serialized stamped message starts with (std_msgs/Header first,
    or rosgraph_msgs/Clock): the two words after the CDR encapsulation header. Read from
    the bytes because the recorder needs it for every message at the control rate."""
    if len(data) < 12:
        raise ValueError(f"{len(data)} bytes are too few for a stamped CDR message")
    sec, nanosec = _STAMP_BYTES["<" if data[1] & 1 else ">"].unpack_from(data, 4)
    return sec * NS_PER_S + nanosec
