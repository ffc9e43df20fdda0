"""CommandArbiter: the command it keeps is its own, whatever the caller does with its buffer."""

import numpy as np
import pytest

from arm_dynamics_pkg.command_arbiter import CommandArbiter

JOINTS = ["slew", "shoulder", "elbow"]


@pytest.mark.parametrize("names", [[], JOINTS, tuple(JOINTS), ["elbow", "slew", "shoulder"]])
def test_kept_command_does_not_follow_the_callers_buffer(names):
    # A controller may refill one array per state (the node refills one message): the
    # command in force must stay what was offered until a newer one is taken.
    arbiter = CommandArbiter(JOINTS, ["pd"], "pd", timeout_ns=50_000_000)
    by_joint = {"slew": 1.0, "shoulder": -2.0, "elbow": 3.0}
    buffer = np.array([by_joint[name] for name in (names or JOINTS)])
    assert arbiter.offer("pd", 0, names, buffer, 0) is None
    buffer[:] = np.nan
    assert np.array_equal(arbiter.command_for(0), [1.0, -2.0, 3.0])


def test_names_changed_in_place_between_offers_are_validated_again():
    # The runner hands the same list object every state: a name changed in it must be refused.
    arbiter = CommandArbiter(JOINTS, ["pd"], "pd", timeout_ns=50_000_000)
    names = list(JOINTS)
    assert arbiter.offer("pd", 0, names, [1.0, 2.0, 3.0], 0) is None
    names[2] = "wrist"
    reason = arbiter.offer("pd", 10, names, [4.0, 5.0, 6.0], 10)
    assert reason is not None and reason.startswith("unknown joint names: wrist")
    assert np.array_equal(arbiter.command_for(10), [1.0, 2.0, 3.0])
