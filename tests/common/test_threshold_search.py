"""least_passing: the advice a refusal gives passes as printed and is tight."""

import pytest
from shipsim_common.threshold_search import least_passing


def test_the_least_passing_value_passes_as_printed_and_is_within_a_rounding_step():
    for threshold in (0.0123456, 3.14159, 271.828):

        def passes(x, t=threshold):
            return x >= t

        found = least_passing(passes, threshold / 37.0)
        printed = float(f"{found:.3g}")
        # rounded up to 3 significant digits after a 0.1 % search: at most one step of 1 % above
        assert passes(printed) and (printed - threshold) / threshold < 1e-2
        assert not passes(printed * (1 - 1e-2))  # a rounding step less fails: it is the least


def test_none_when_nothing_up_to_the_ceiling_passes():
    assert least_passing(lambda x: x > 50.0, 1.0, ceiling=20.0) is None
    assert least_passing(lambda x: x > 15.0, 1.0, ceiling=20.0) == pytest.approx(
        15.1, abs=1e-12
    )  # 15.0 fails
