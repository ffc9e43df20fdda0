"""How far ahead of /clock sea_state publishes: the bounds on `lookahead` and the top-up rule.

In lockstep the simulator at /clock t steps only once its deck buffer covers t + dt (an
exact sample there, or samples on both sides: one grid period past it), and publishes the
next /clock only after that step. sea_state tops up only on a /clock, so a look-ahead
that does not reach past t + dt stops both for good. Two steps plus one sample leave
the simulator a whole step of slack after each top-up, which is made once less than
half the look-ahead is left (docs/design.md, lockstep protocol).
"""
from shipsim_common.parameter_spec import ParameterError
from shipsim_common.stamps import NS_PER_S, seconds_to_ns


def check_lookahead(params, history_depth):
    """Refuse, with a ParameterError naming 'lookahead' and its bound, a look-ahead of the
    resolved sea_state parameters `params` (lookahead, publish_rate, dt [s, Hz, s]) that is
    shorter than 2·dt + 1/publish_rate (the lockstep would stop) or holds more samples
    than `history_depth`, the SHIP_MOTION QoS history a late joiner is re-sent."""
    period_ns = int(round(NS_PER_S / params["publish_rate"]))
    lookahead_ns = seconds_to_ns(params["lookahead"])
    shortest_ns = 2 * seconds_to_ns(params["dt"]) + period_ns
    if lookahead_ns < shortest_ns:
        raise ParameterError("lookahead", (
            f"{params['lookahead']:g} s is shorter than 2 dt + 1/publish_rate = {shortest_ns / NS_PER_S:g} s "
            f"(dt {params['dt']:g} s, publish_rate {params['publish_rate']:g} Hz): the simulator would wait "
            f"forever for its next step's ship motion; allowed: lookahead >= {shortest_ns / NS_PER_S:g} s"))
    ahead = lookahead_ns // period_ns + 1
    if ahead > history_depth:
        raise ParameterError("lookahead", (
            f"{params['lookahead']:g} s at publish_rate {params['publish_rate']:g} Hz is {ahead} samples, "
            f"more than the {history_depth} the SHIP_MOTION QoS keeps; "
            f"allowed: lookahead <= {(history_depth - 1) / params['publish_rate']:g} s"))


def top_up_end(published_to_ns, clock_ns, lookahead_ns, period_ns):
    """The stamp [ns] to publish up to when /clock reads `clock_ns` and samples are out up
    to `published_to_ns`, or None while more than half the look-ahead (plus a sample) is left."""
    if published_to_ns - clock_ns < lookahead_ns // 2 + period_ns:
        return clock_ns + lookahead_ns
    return None
