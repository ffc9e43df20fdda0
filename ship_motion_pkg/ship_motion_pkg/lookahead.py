"""How far ahead of /clock sea_state publishes: the bounds on `lookahead` and the top-up rule.

In lockstep the simulator publishes the state and /clock t only once its deck buffer
covers its next step, to t + dt (an exact sample there, or samples on both sides).
sea_state tops up only on a /clock, so what it sends on /clock t must already cover the
step after, to t + 2 dt: without a top-up at least half the look-ahead plus a sample
is out (top_up_end), after one the look-ahead less up to a sample. Hence lookahead >=
4 dt and >= 2 dt + 1/publish_rate; shorter ones stop the lockstep for good.
"""

from shipsim_common.parameter_spec import ParameterError
from shipsim_common.stamps import NS_PER_S, seconds_to_ns


def check_lookahead(params, history_depth):
    """Refuse, with a ParameterError naming 'lookahead' and its bound, a look-ahead of the
    resolved sea_state parameters `params` (lookahead, publish_rate, dt [s, Hz, s]) that is
    shorter than max(4 dt, 2 dt + 1/publish_rate) (the lockstep would stop: module doc) or
    holds more samples than `history_depth`, the SHIP_MOTION QoS history a late joiner is
    re-sent."""
    period_ns = int(round(NS_PER_S / params["publish_rate"]))
    lookahead_ns = seconds_to_ns(params["lookahead"])
    dt_ns = seconds_to_ns(params["dt"])
    shortest_ns = max(4 * dt_ns, 2 * dt_ns + period_ns)
    if lookahead_ns < shortest_ns:
        raise ParameterError(
            "lookahead",
            (
                f"{params['lookahead']:g} s is shorter than max(4 dt, 2 dt + 1/publish_rate) = "
                f"{shortest_ns / NS_PER_S:g} s (dt {params['dt']:g} s, publish_rate {params['publish_rate']:g} Hz): "
                f"the simulator would wait forever for its next step's ship motion; allowed: lookahead >= "
                f"{shortest_ns / NS_PER_S:g} s"
            ),
        )
    ahead = lookahead_ns // period_ns + 1
    if ahead > history_depth:
        raise ParameterError(
            "lookahead",
            (
                f"{params['lookahead']:g} s at publish_rate {params['publish_rate']:g} Hz is {ahead} samples, "
                f"more than the {history_depth} the SHIP_MOTION QoS keeps; "
                f"allowed: lookahead <= {(history_depth - 1) / params['publish_rate']:g} s"
            ),
        )


def top_up_end(published_to_ns, clock_ns, lookahead_ns, period_ns):
    """The stamp [ns] to publish up to when /clock reads `clock_ns` and samples are out up
    to `published_to_ns`, or None while more than half the look-ahead (plus a sample) is left."""
    if published_to_ns - clock_ns < lookahead_ns // 2 + period_ns:
        return clock_ns + lookahead_ns
    return None
