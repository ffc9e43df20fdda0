"""Sim time as integer nanoseconds, so lockstep stamps match exactly (no float drift)."""

from builtin_interfaces.msg import Time

NS_PER_S = 1_000_000_000


def seconds_to_ns(seconds):
    return int(round(seconds * NS_PER_S))


def ns_to_time(ns):
    return Time(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)


def time_to_ns(stamp):
    return stamp.sec * NS_PER_S + stamp.nanosec
